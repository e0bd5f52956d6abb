// A fault of the database under a request (issue 21): the writer cannot get the write lock (it
// stays locked past busy_timeout), as with a full disk or a failed write (see
// tests/e2e/server_faults_test.cpp): the write answers 503 with the reason, reads still answer,
// and once the lock is free the same request succeeds. Needs no root, unlike the full disk.
#include <sqlite3.h>

#include "api_server.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

class ApiFaultsTest : public testing::ApiTest {
 protected:
  void SetUp() override {
    // The service's writer with a short busy_timeout (5 s by default).
    store::StoreOptions options;
    options.busy_timeout = std::chrono::milliseconds(200);
    start("", [] {}, options);
  }
};

TEST_F(ApiFaultsTest, ALockedDatabaseGives503WithTheReasonAndReadsStillAnswer) {
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(db_path_.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr),
            SQLITE_OK);  // holds the write lock

  auto refused = client_->Post("/api/campaigns", testing::kSweep, "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503) << refused->body;
  const json error = json::parse(refused->body);
  EXPECT_NE(error["error"].get<std::string>().find("database is locked"), std::string::npos)
      << refused->body;
  EXPECT_EQ(refused->get_header_value("Retry-After"), "30");
  EXPECT_EQ(get("/api/campaigns"), json::array());
  get("/api/health");

  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  post("/api/campaigns", testing::kSweep, 201);
  EXPECT_EQ(get("/api/campaigns").size(), 1u);
}

}  // namespace
}  // namespace granular::server
