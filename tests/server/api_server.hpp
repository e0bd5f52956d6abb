#pragma once
// A real HTTP API on loopback over a real SQLite file in the temporary folder, for the server's
// tests: post() and get() check the status and parse the JSON answer.
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "server/http/api.hpp"
#include "store/store.hpp"

namespace granular::server::testing {

using nlohmann::json;

// A tiny campaign: two cheap runs.
inline const char* kSweep = R"({"name": "tiny", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0}})";

class ApiTest : public ::testing::Test {
 protected:
  void SetUp() override { start(""); }
  void TearDown() override { shutdown(); }

  // `work_added`: what the service does when work is added (serve wakes its local workers);
  // `store_options`: the writer's (e.g. a short busy_timeout).
  void start(const std::string& token, std::function<void()> work_added = [] {},
             store::StoreOptions store_options = {}, std::function<void(ApiOptions&)> configure = {}) {
    db_path_ = (std::filesystem::temp_directory_path() / ("granular_api_" + std::to_string(getpid()) + ".db")).string();
    std::filesystem::remove(db_path_);
    writer_ = std::make_unique<store::SharedStore>(store::Store::open(db_path_, std::move(store_options)));
    ApiOptions options;
    options.db_path = db_path_;
    options.token = token;
    options.web_root = GRANULAR_SOURCE_DIR "/web";
    options.max_body_bytes = 1 << 20;
    if (configure) configure(options);
    api_ = std::make_unique<Api>(options, *writer_, std::move(work_added));
    http_ = std::make_unique<httplib::Server>();
    api_->mount(*http_);
    port_ = http_->bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { http_->listen_after_bind(); });
    while (!http_->is_running()) std::this_thread::yield();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
  }

  void shutdown() {
    http_->stop();
    thread_.join();
    client_.reset();
    api_.reset();
    writer_.reset();
    std::filesystem::remove(db_path_);
    std::filesystem::remove(db_path_ + "-wal");
    std::filesystem::remove(db_path_ + "-shm");
  }

  json post(const std::string& path, const std::string& body, int expected_status) {
    auto result = client_->Post(path.c_str(), headers_, body, "application/json");
    EXPECT_TRUE(result) << path;
    if (!result) return {};
    EXPECT_EQ(result->status, expected_status) << path << ": " << result->body;
    return result->body.empty() ? json() : json::parse(result->body);
  }
  json get(const std::string& path, int expected_status = 200) {
    auto result = client_->Get(path.c_str(), headers_);
    EXPECT_TRUE(result) << path;
    if (!result) return {};
    EXPECT_EQ(result->status, expected_status) << path << ": " << result->body;
    return json::parse(result->body, nullptr, false);
  }

  std::string db_path_;
  std::unique_ptr<store::SharedStore> writer_;
  std::unique_ptr<Api> api_;
  std::unique_ptr<httplib::Server> http_;
  std::unique_ptr<httplib::Client> client_;
  httplib::Headers headers_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace granular::server::testing
