// The campaign state table (store/transitions.hpp) over HTTP, against the real server and
// SQLite file: every refused edge is a 409 with the reason, every allowed one leaves no run
// pending in a campaign no one claims from; submitting one campaign leaves the others' ETag.
#include <gtest/gtest.h>
#include <httplib.h>

#include <nlohmann/json.hpp>
#include <string>

#include "api_server.hpp"
#include "engine/results.hpp"

namespace granular::server {
namespace {

using nlohmann::json;
using testing::ApiTest;
using testing::kSweep;

class ApiTransitions : public ApiTest {
 protected:
  // Both runs of "tiny" end unconverged (as a worker would report them): the campaign is done.
  void finish_all_unconverged() {
    writer_->with([](store::Store& s) {
      while (auto claimed = s.claim_next_run({"w", {}, {}})) {
        engine::RunResults results;
        results.status = engine::RunStatus::unconverged;
        results.strain = claimed->parameters.convergence.max_strain;
        s.finish_run(claimed->lease, results);
      }
    });
  }
  std::string refusal(const std::string& route, const std::string& body = "{}") {
    json answer = post("/api/campaigns/tiny/" + route, body, 409);
    return answer.value("error", "");
  }
  bool lease_available() {
    auto result = client_->Post("/api/work/lease", R"({"worker": "t"})", "application/json");
    return result && result->status == 200;
  }
};

// Issue 21 item 10: a finished campaign is not cancelled (nothing to cancel) and its extend
// reopens runs that are handed out; a cancelled campaign refuses extend and retry until resumed.
TEST_F(ApiTransitions, FinishedCancelledAndResumedCampaignsHaveNoDeadEnd) {
  post("/api/campaigns", kSweep, 201);
  EXPECT_EQ(get("/api/campaigns/tiny")["actions"]["cancel"], true);
  finish_all_unconverged();
  json done = get("/api/campaigns/tiny");
  EXPECT_EQ(done["status"], "done");
  EXPECT_EQ(done["progress"]["finished"], 2);
  EXPECT_EQ(done["progress"]["converged"], 0);
  EXPECT_TRUE(done["actions"]["cancel"].is_string());
  EXPECT_NE(refusal("cancel").find("nothing to cancel"), std::string::npos);
  EXPECT_EQ(post("/api/campaigns/tiny/extend", R"({"max_strain": 5})", 200)["reopened_runs"], 2);
  EXPECT_EQ(get("/api/campaigns/tiny")["status"], "active");
  EXPECT_TRUE(lease_available());  // the reopened runs are claimed, not stranded

  post("/api/campaigns/tiny/cancel", "{}", 200);
  EXPECT_NE(refusal("cancel").find("already cancelled"), std::string::npos);
  EXPECT_NE(refusal("extend", R"({"max_strain": 9})").find("resume it first"), std::string::npos);
  EXPECT_NE(refusal("retry").find("resume it first"), std::string::npos);
  json cancelled = get("/api/campaigns/tiny");
  EXPECT_EQ(cancelled["status"], "cancelled");
  EXPECT_EQ(cancelled["actions"]["resume"], true);
  EXPECT_TRUE(cancelled["actions"]["extend"].is_string());

  EXPECT_EQ(post("/api/campaigns/tiny/resume", "{}", 200)["status"], "active");
  EXPECT_EQ(get("/api/campaigns/tiny")["progress"]["cancelled"], 0);
  EXPECT_TRUE(lease_available());
  post("/api/campaigns/nope/resume", "{}", 404);
}

// Every (status, route) pair the table lists, by the answer's "actions" and the route's status.
TEST_F(ApiTransitions, EveryRouteAnswersAsTheActionsSay) {
  const char* routes[] = {"cancel", "extend", "retry", "resume"};
  for (const char* status : {"active", "done", "cancelled"}) {
    for (const char* route : routes) {
      SCOPED_TRACE(std::string(status) + " + " + route);
      shutdown();
      start("");
      post("/api/campaigns", kSweep, 201);
      if (std::string(status) != "active") finish_all_unconverged();
      if (std::string(status) == "cancelled") {
        post("/api/campaigns/tiny/extend", R"({"max_strain": 5})", 200);
        post("/api/campaigns/tiny/cancel", "{}", 200);
      }
      json before = get("/api/campaigns/tiny");
      ASSERT_EQ(before["status"], status);
      const bool allowed = before["actions"][route] == true;
      const std::string body = std::string(route) == "extend" ? R"({"max_strain": 50})" : "{}";
      json answer = post("/api/campaigns/tiny/" + std::string(route), body, allowed ? 200 : 409);
      if (!allowed) {
        EXPECT_EQ(answer["error"].get<std::string>().find(
                      route == std::string("retry") ? "retry_failed" : route),
                  0u)
            << answer.dump();
        EXPECT_EQ(get("/api/campaigns/tiny")["status"], status);
        continue;
      }
      json after = get("/api/campaigns/tiny");
      if (after["progress"]["pending"].get<int>() > 0) {
        EXPECT_EQ(after["status"], "active");
        EXPECT_TRUE(lease_available());
      }
    }
  }
}

// Issue 21 item 15: another campaign's submission changes neither this campaign's revision nor
// its updated time nor its ETag (the page's poll keeps getting 304).
TEST_F(ApiTransitions, SubmittingACampaignKeepsTheOthersETag) {
  post("/api/campaigns", kSweep, 201);
  auto first = client_->Get("/api/campaigns/tiny");
  ASSERT_TRUE(first);
  const std::string tag = first->get_header_value("ETag");
  const json before = json::parse(first->body);
  std::string other = kSweep;
  other.replace(other.find("\"tiny\""), 6, "\"other\"");
  other.replace(other.find("[1000]"), 6, "[2000]");
  post("/api/campaigns", other, 201);
  post("/api/campaigns", other, 200);
  auto again = client_->Get("/api/campaigns/tiny", {{"If-None-Match", tag}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  const json after = get("/api/campaigns/tiny");
  EXPECT_EQ(after["revision"], before["revision"]);
  EXPECT_EQ(after["updated"], before["updated"]);
}

}  // namespace
}  // namespace granular::server
