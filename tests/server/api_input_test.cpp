// Bounded and validated input over HTTP (issue 21): deep, duplicate-keyed, oversized, empty and
// form-typed bodies, campaign names, unknown keys and query values, and worker heartbeats that
// are not progress. Each is refused with a 4xx naming what is wrong, and the server keeps serving.
#include <iterator>
#include <string>

#include "api_server.hpp"
#include "sweeps/json_input.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

class ApiInput : public testing::ApiTest {
 protected:
  // A valid sweep of `bytes` bytes or more (its comment pads it).
  static std::string sweep_of_size(std::size_t bytes) {
    json sweep = json::parse(testing::kSweep);
    sweep["comment"] = std::string(bytes, 'x');
    return sweep.dump();
  }
};

TEST_F(ApiInput, ASeventyThousandLevelDeepBodyIs400AndTheServerStillAnswers) {
  const std::string deep = "{\"grid\":" + std::string(70000, '[') + std::string(70000, ']') + "}";
  json error = post("/api/campaigns", deep, 400);
  EXPECT_NE(error["error"].get<std::string>().find("nested deeper than 64 levels"),
            std::string::npos)
      << error;
  error = post("/api/work/lease", deep, 400);
  EXPECT_NE(error["error"].get<std::string>().find("nested deeper than 64 levels"),
            std::string::npos)
      << error;
  EXPECT_EQ(get("/api/health")["status"], "ok");
  post("/api/campaigns", testing::kSweep, 201);  // and still takes work
}

TEST_F(ApiInput, DuplicateKeysAre400WithTheirPath) {
  json error = post(
      "/api/campaigns",
      R"({"name": "dup", "grid": {"S": [1000], "I": [0.1], "mu_p": [0.4]}, "name": "other"})", 400);
  EXPECT_EQ(error["path"], "/name");
  EXPECT_NE(error["error"].get<std::string>().find("duplicate key"), std::string::npos) << error;
  post("/api/campaigns", testing::kSweep, 201);
  error = post("/api/campaigns/tiny/extend", R"({"max_strain": 5, "max_strain": 50})", 400);
  EXPECT_EQ(error["path"], "/max_strain");
}

TEST_F(ApiInput, NamesMustBePrintableAndShortAndANamelessSweepAsksForOne) {
  for (const std::string& name : {std::string("two\nlines"), std::string("red\x1b[31m"),
                                  std::string("nul\0x", 5), std::string(101, 'n')}) {
    json sweep = json::parse(testing::kSweep);
    sweep["name"] = name;
    json error = post("/api/campaigns", sweep.dump(), 400);
    EXPECT_EQ(error["path"], "/name") << error;
  }
  json sweep = json::parse(testing::kSweep);
  sweep.erase("name");
  json error = post("/api/campaigns", sweep.dump(), 400);
  EXPECT_EQ(error["path"], "/name");
  EXPECT_NE(error["error"].get<std::string>().find("is missing"), std::string::npos) << error;
  EXPECT_TRUE(get("/api/campaigns").empty());
}

TEST_F(ApiInput, AnEmptyBodyGetsAClearError) {
  for (const std::string& body : {std::string(), std::string(" \n")}) {
    json error = post("/api/campaigns", body, 400);
    EXPECT_EQ(error["error"].get<std::string>().rfind("empty body: expected a JSON sweep", 0), 0u)
        << error;
  }
  // without any Content-Type or Content-Length header at all
  auto result = client_->Post("/api/campaigns", headers_);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 400);
  EXPECT_NE(result->body.find("empty body"), std::string::npos) << result->body;
}

TEST_F(ApiInput, TheContentTypeDoesNotChangeWhatIsAccepted) {
  // curl --data-binary sends application/x-www-form-urlencoded: httplib refused such a body
  // above 8 kB (413) while the same one as application/json was accepted.
  const std::string big = sweep_of_size(20000);
  auto as_form =
      client_->Post("/api/campaigns", headers_, big, "application/x-www-form-urlencoded");
  ASSERT_TRUE(as_form);
  EXPECT_EQ(as_form->status, 201) << as_form->body;
  auto as_multipart =
      client_->Post("/api/campaigns", headers_, big, "multipart/form-data; boundary=x");
  ASSERT_TRUE(as_multipart);
  EXPECT_EQ(as_multipart->status, 200) << as_multipart->body;  // the same campaign: resumed
  auto as_text = client_->Post("/api/campaigns", headers_, big, "text/plain");
  ASSERT_TRUE(as_text);
  EXPECT_EQ(as_text->status, 200) << as_text->body;
  auto broken_form =
      client_->Post("/api/campaigns", headers_, "{", "application/x-www-form-urlencoded");
  ASSERT_TRUE(broken_form);
  EXPECT_EQ(broken_form->status, 400) << broken_form->body;
}

TEST_F(ApiInput, ASweepAboveTheLimitIs413WithAJsonError) {
  // (This server takes 1 MiB bodies; `serve`'s 4 MiB sweep limit is HostileInput's, e2e.)
  auto result = client_->Post("/api/campaigns", headers_, sweep_of_size(sweeps::kMaxJsonBytes + 1),
                              "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 413) << result->body.substr(0, 200);
  EXPECT_FALSE(json::parse(result->body, nullptr, false).is_discarded())
      << result->body.substr(0, 200);
}

TEST_F(ApiInput, UnknownKeysAndQueryValuesAre400WithADidYouMean) {
  post("/api/campaigns", testing::kSweep, 201);
  json error = post("/api/campaigns/tiny/extend", R"({"maxstrain": 10})", 400);
  EXPECT_EQ(error["path"], "/maxstrain");
  EXPECT_NE(error["error"].get<std::string>().find("did you mean \"max_strain\"?"),
            std::string::npos)
      << error;
  EXPECT_EQ(get("/api/campaigns/tiny")["progress"]["pending"], 2);  // nothing extended or reopened

  error = get("/api/campaigns/tiny/runs?fields=run_id,nosuch", 400);
  EXPECT_EQ(error["path"], "fields");
  EXPECT_NE(error["error"].get<std::string>().find("\"nosuch\" is not known"), std::string::npos)
      << error;
  error = get("/api/campaigns/tiny/runs?fields=statsu", 400);
  EXPECT_NE(error["error"].get<std::string>().find("did you mean \"status\"?"), std::string::npos)
      << error;
  EXPECT_EQ(get("/api/campaigns/tiny/runs?fields=run_id,status,mu,mu_err,campaign_id").size(), 2u);
  // The dashboard builds its fields from the schema (web/views/campaign.js): every key the schema
  // names for a run (each parameter's key, each statistic and its error) is one /runs knows.
  std::string schema_fields = "run_id,status";
  const json schema = get("/api/schema");
  for (const json& parameter : schema.at("parameters")) schema_fields += "," + parameter.at("key").get<std::string>();
  for (const json& statistic : schema.at("statistics")) {
    schema_fields += "," + statistic.at("key").get<std::string>();
    if (statistic.at("reducer") == "mean_with_block_error") schema_fields += "," + statistic.at("key").get<std::string>() + "_err";
  }
  EXPECT_EQ(get("/api/campaigns/tiny/runs?fields=" + schema_fields).size(), 2u) << schema_fields;

  error = get("/api/campaigns/tiny/runs?format=xml", 400);
  EXPECT_EQ(error["path"], "format");
  EXPECT_NE(error["error"].get<std::string>().find("known: json, csv"), std::string::npos) << error;
  EXPECT_EQ(get("/api/campaigns/tiny/runs?format=json").size(), 2u);
  auto csv = client_->Get("/api/campaigns/tiny/runs?format=csv", headers_);
  ASSERT_TRUE(csv);
  EXPECT_EQ(csv->status, 200);
}

TEST_F(ApiInput, HeartbeatsThatAreNotProgressAre400AndNotStored) {
  post("/api/campaigns", testing::kSweep, 201);
  json lease = post("/api/work/lease", R"({"worker": "test"})", 200);
  const std::string path = "/api/work/" + lease["run_id"].get<std::string>() +
                           "/heartbeat?lease=" + lease["lease_id"].dump();
  const struct {
    const char* body;
    const char* path;
  } refused[] = {
      {R"({"strain": "x"})", "/strain"},  {R"({"strain": 1e308})", "/strain"},
      {R"({"strain": -0.1})", "/strain"}, {R"({"strain": 0.7})", "/strain"},  // max_strain is 0.6
      {R"({"mu_err": -1})", "/mu_err"},   {R"({"mu": [0.3]})", "/mu"},
      {R"({"stain": 0.1})", "/stain"},    {R"([0.1])", ""},
  };
  for (const auto& c : refused) {
    json error = post(path, c.body, 400);
    EXPECT_EQ(error["path"], c.path) << c.body << ": " << error;
  }
  json run = get("/api/runs/" + lease["run_id"].get<std::string>());
  EXPECT_EQ(run["strain"], 0);
  EXPECT_TRUE(run["mu"].is_null());
  EXPECT_EQ(post(path, R"({"strain": 0.25, "mu": 0.31, "mu_err": 0.01})", 200)["outcome"],
            "stored");
  EXPECT_EQ(post(path, R"({"strain": 0.3, "mu": null, "mu_err": null})", 200)["outcome"], "stored");
  EXPECT_EQ(post(path, "", 200)["outcome"], "stored");
  // a checkpoint's ?strain= is a number, the whole text of it
  const std::string checkpoint = "/api/work/" + lease["run_id"].get<std::string>() +
                                 "/checkpoint?lease=" + lease["lease_id"].dump();
  for (const char* strain : {"0.5abc", "nan", "inf", "x", ""}) {
    auto result = client_->Post((checkpoint + "&strain=" + strain).c_str(), headers_,
                                std::string("blob"), "application/octet-stream");
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 400) << strain << ": " << result->body;
    EXPECT_NE(result->body.find("must be a number"), std::string::npos) << result->body;
  }
}

TEST_F(ApiInput, AWorkerNameIsPrintableAsACampaignNameIs) {
  post("/api/campaigns", testing::kSweep, 201);
  json error = post("/api/work/lease", R"({"worker": "node\u001b[2J"})", 400);
  EXPECT_EQ(error["path"], "/worker");
  post("/api/work/lease", R"({"worker": "node-7"})", 200);
}

TEST_F(ApiInput, EveryJsonRouteRefusesKeysItDoesNotKnow) {
  post("/api/campaigns", testing::kSweep, 201);
  const struct {
    std::string path, body, key, hint;
  } cases[] = {
      {"/api/work/lease", R"({"wroker": "n"})", "/wroker", "worker"},
      {"/api/slurm/jobs", R"({"job_id": "12", "worker": 2})", "/worker", "workers"},
      {"/api/work/0123456789abcdef/fail?lease=1", R"({"mesage": "x"})", "/mesage", "message"},
      {"/api/work/0123456789abcdef/provenance?lease=1",
       R"({"note": "n", "host": "h", "code_version": "v", "compiler_flags": "f", "seed": 1, "sede": 2})",
       "/sede", "seed"},
  };
  for (const auto& c : cases) {
    json error = post(c.path, c.body, 400);
    EXPECT_EQ(error["path"], c.key) << c.path;
    EXPECT_NE(error["error"].get<std::string>().find("did you mean \"" + c.hint + "\"?"),
              std::string::npos)
        << c.path << ": " << error;
  }
}

}  // namespace
}  // namespace granular::server
