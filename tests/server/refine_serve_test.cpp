// `serve`'s refinement: local workers that run a campaign's grid, then (idle) its refinement
// round (server/campaign_refinement.hpp), behind the real API: the runs are added with their
// reasons, the campaign ends, and /api/campaigns/{id} reports "refine".
#include <chrono>
#include <map>
#include <thread>

#include "api_server.hpp"
#include "server/campaign_refinement.hpp"
#include "server/http/api_json.hpp"
#include "server/local_workers.hpp"

namespace granular::server {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// Two cheap grid runs; μc to 1e-6 cannot be met, so runs are added down to the bound I 0.02.
const char* kRefineSweep =
    R"({"name": "adaptive", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0},
  "refine": {"budget_core_hours": 1, "targets": [{"fit": "mu_c", "error": 1e-6}], "bounds": {"I": [0.02, 0.2]}}})";

class RefineServe : public testing::ApiTest {
 protected:
  void SetUp() override {
    start("", [this] {
      if (workers_) workers_->wake();
    });
    LocalWorkerOptions options;
    options.jobs = 2;
    options.idle_poll = 50ms;
    options.when_idle = [this] { return refinement::refine_idle_campaigns(*writer_, decided_); };
    workers_ = std::make_unique<LocalWorkers>(*writer_, options);
    workers_->start();
  }
  void TearDown() override {
    workers_->stop();
    workers_.reset();
    shutdown();
  }
  std::map<std::int64_t, std::int64_t> decided_;
  std::unique_ptr<LocalWorkers> workers_;
};

TEST_F(RefineServe, TheGridThenTheAddedRunsThenDoneWithRefineReported) {
  const json created = post("/api/campaigns", kRefineSweep, 201);
  const std::string path = "/api/campaigns/" + created["id"].dump();
  json campaign;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  do {
    std::this_thread::sleep_for(50ms);
    campaign = get(path);
  } while (!(campaign.value("status", "") == "done" && campaign["progress"]["total"] == 3) &&
           std::chrono::steady_clock::now() < deadline);
  ASSERT_EQ(campaign["status"], "done") << campaign.dump();
  ASSERT_EQ(campaign["progress"]["total"], 3) << campaign.dump();
  ASSERT_TRUE(campaign.contains("refine")) << campaign.dump();
  const json& refine = campaign["refine"];
  EXPECT_EQ(refine["budget_core_hours"], 1);
  EXPECT_GT(refine["spent_core_hours"].get<double>(), 0);
  EXPECT_LE(refine["committed_core_hours"].get<double>(), 1);
  ASSERT_EQ(refine["targets"].size(), 1u);
  EXPECT_EQ(refine["targets"][0]["fit"], "mu_c");
  EXPECT_EQ(refine["targets"][0]["met"], false);
  EXPECT_TRUE(refine["targets"][0]["precision_now"].is_null());  // an infinite error: no fit yet
  EXPECT_TRUE(refine["targets"][0].contains("error_now"));
  ASSERT_EQ(refine["targets"][0]["columns"].size(), 1u);
  EXPECT_EQ(refine["targets"][0]["columns"][0]["state"], "stalled");
  ASSERT_EQ(refine["added_runs"].size(), 1u);
  EXPECT_NE(refine["added_runs"][0]["why"].get<std::string>().find(
                "target mu_c; mu_p 0.4 S 1000; I 0.02"),
            std::string::npos);
  // The decision read back from the provenance note (the dashboard's grid marks the run by it).
  const json& decision = refine["added_runs"][0];
  EXPECT_EQ(decision["target"], "mu_c");
  EXPECT_EQ(decision["I"], 0.02);
  EXPECT_EQ(decision["I_low"], 0.05);  // a fit's lower-I step starts from its lowest run
  EXPECT_EQ(decision["I_high"], 0.05);
  EXPECT_GT(decision["predicted_core_hours"].get<double>(), 0);
  EXPECT_FALSE(decision["reason"].get<std::string>().empty());
  // /runs carries it on the added run only, also when asked for by ?fields=.
  for (const std::string& runs : {path + "/runs", path + "/runs?fields=run_id,refinement"}) {
    int marked = 0;
    for (const json& run : get(runs)) {
      if (!run.contains("refinement")) continue;
      ++marked;
      EXPECT_EQ(run["run_id"], decision["run_id"]) << runs;
      EXPECT_EQ(run["refinement"]["target"], "mu_c") << runs;
      EXPECT_EQ(run["refinement"]["predicted_core_hours"], decision["predicted_core_hours"])
          << runs;
    }
    EXPECT_EQ(marked, 1) << runs;
  }
  // Idle again: nothing more is added.
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(get(path)["progress"]["total"], 3);

  // Posted again with only its budget changed: resumed under the new one, and said so; with
  // anything else changed: the conflict, the budget kept.
  std::string raised = kRefineSweep;
  raised.replace(raised.find("\"budget_core_hours\": 1"), 22, "\"budget_core_hours\": 2");
  const json resumed = post("/api/campaigns", raised, 200);
  EXPECT_EQ(resumed["id"], created["id"]);
  EXPECT_EQ(resumed["budget_changed"], json({{"from", 1.0}, {"to", 2.0}})) << resumed.dump();
  EXPECT_EQ(get(path)["refine"]["budget_core_hours"], 2);
  EXPECT_FALSE(post("/api/campaigns", raised, 200).contains("budget_changed"));
  std::string other = raised;
  other.replace(other.find("1e-6"), 4, "2e-6");
  post("/api/campaigns", other, 409);
  EXPECT_EQ(get(path)["refine"]["budget_core_hours"], 2);
}

// A remote worker's lease that finds nothing ready asks for a refinement round first
// (ApiOptions::when_idle): the worker protocol refines too.
class RefineLease : public testing::ApiTest {
 protected:
  void SetUp() override {
    start(
        "", [] {}, {},
        [this](ApiOptions& options) { options.when_idle = [this] { return (*refine_)(); }; });
    refine_ = std::make_unique<refinement::IdleRefinement>(*writer_);
  }
  std::unique_ptr<refinement::IdleRefinement> refine_;
};

TEST_F(RefineLease, ALeaseAfterTheGridGetsTheAddedRun) {
  post("/api/campaigns", kRefineSweep, 201);
  for (int k = 0; k < 2; ++k) {
    const json lease = post("/api/work/lease", R"({"worker": "t"})", 200);
    engine::RunResults results;
    results.status = engine::RunStatus::unconverged;
    results.strain = 0.6;
    writer_->with([&](store::Store& s) {
      return s.finish_run(
          {lease["run_id"].get<std::string>(), lease["lease_id"].get<std::int64_t>()}, results);
    });
  }
  const json added = post("/api/work/lease", R"({"worker": "t"})", 200);
  EXPECT_EQ(added["parameters"]["points"][0]["I"], 0.02) << added.dump();
  EXPECT_EQ(get("/api/campaigns/adaptive")["progress"]["total"], 3);
}

TEST(RefineWhy, TheProvenanceNoteReadsBackAsTheDecision) {
  analysis::Proposal p{"isostatic", 0.4, 1000, 0.00316, 0.001, 0.01, 0.0123,
                       "bisect the bracket [0.001, 0.01] (I* 0.003 +- 40 %)"};
  const auto back = refinement::parse_why(refinement::why_text(p));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->target, p.target);
  EXPECT_EQ(back->mu_p, p.mu_p);
  EXPECT_EQ(back->S, p.S);
  EXPECT_EQ(back->I, p.I);
  EXPECT_EQ(back->bracket_lo, p.bracket_lo);
  EXPECT_EQ(back->bracket_hi, p.bracket_hi);
  EXPECT_EQ(back->predicted_core_hours, p.predicted_core_hours);
  EXPECT_EQ(back->reason, p.reason);
  EXPECT_FALSE(refinement::parse_why("target isostatic; bracket [0.00316, 0.01]").has_value());
  const json unread = refinement_decision_json("hand-written note");
  EXPECT_EQ(unread, json({{"why", "hand-written note"}}));
  EXPECT_FALSE(refinement_decision_json(refinement::why_text(p)).contains("max_strain"));
  // More strain on a run: its decision carries the max_strain the run goes on to.
  analysis::Proposal longer = p;
  longer.reason = analysis::more_strain_prefix(59) + "g is at zero within its noise";
  EXPECT_EQ(refinement_decision_json(refinement::why_text(longer))["max_strain"], 59);
}

TEST_F(RefineServe, AFixedGridHasNoRefine) {
  const json created = post("/api/campaigns", testing::kSweep, 201);
  EXPECT_FALSE(get("/api/campaigns/" + created["id"].dump()).contains("refine"));
}

}  // namespace
}  // namespace granular::server
