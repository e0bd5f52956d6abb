// `granular run` with a "refine" section, end to end with the real binary on a tiny campaign:
// once the grid is done the planner adds runs, each with its reason in its provenance, until
// every target is met or stalled or the budget is spent; run again, it decides the same runs
// from the same store and adds none twice; killed with SIGKILL right after a decision, it resumes
// to the same runs and the same decisions as a campaign never interrupted.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "store/store.hpp"
#include "tests/e2e/process.hpp"

namespace {

namespace fs = std::filesystem;
using e2e_process::slurp;
using e2e_process::spawn;
using e2e_process::wait_for;

// Two cheap grid runs (60 grains, strain 0.6). μc to 1e-6 cannot be met: lower-I runs are added
// down to the bound I 0.02, then the target stalls; the isostatic line is bracketed within
// [0.02, 0.2] if it can be.
std::string sweep(const std::string& name, const std::string& budget) {
  return R"({"name": ")" + name + R"(", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0},
  "refine": {"budget_core_hours": )" +
         budget + R"(,
             "targets": [{"fit": "mu_c", "error": 1e-6}, {"line": "isostatic", "precision": 0.1}],
             "bounds": {"I": [0.02, 0.2]}}})";
}

class RefineCampaign : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("granular_refine_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  int run(const std::string& text) {
    std::ofstream(path("sweep.json")) << text;
    fs::remove(path("run.err"));
    return wait_for(spawn({"run", path("sweep.json"), "--db", path("g.db"), "--jobs", "2"},
                          path("run.out"), path("run.err")));
  }
  fs::path dir_;
};

TEST_F(RefineCampaign, AddsRunsWithTheirReasonsEndsAndAReplayAddsNothing) {
  ASSERT_EQ(run(sweep("adaptive", "1")), 0) << slurp(path("run.err"));
  const std::string log = slurp(path("run.err"));
  EXPECT_NE(log.find("refine: added run"), std::string::npos) << log;
  EXPECT_NE(log.find("target mu_c"), std::string::npos) << log;
  EXPECT_NE(log.find("refine: mu_c mu_p 0.4 S 1000: stalled"), std::string::npos) << log;

  std::size_t runs = 0, decisions = 0;
  {
    auto store = granular::store::Store::open_read_only(path("g.db"));
    const auto campaign = store.find_campaign("adaptive");
    ASSERT_TRUE(campaign);
    EXPECT_EQ(campaign->status, granular::store::CampaignStatus::done);
    runs = store.runs_of_campaign(campaign->id).size();
    const auto refinements = store.refinements_of_campaign(campaign->id);
    decisions = refinements.size();
    EXPECT_GT(runs, 2u);
    EXPECT_EQ(decisions, runs - 2);
    bool lowest = false;
    for (const auto& r : store.runs_of_campaign(campaign->id)) {
      lowest = lowest || r.parameters.point.inertial_number == 0.02;
      EXPECT_TRUE(r.state == granular::store::RunState::converged ||
                  r.state == granular::store::RunState::unconverged)
          << granular::store::to_string(r.state);
    }
    EXPECT_TRUE(lowest) << "mu_c's runs reach the lower bound";
    for (const auto& r : refinements) {
      EXPECT_NE(r.why.find("target "), std::string::npos);
      EXPECT_NE(r.why.find("bracket ["), std::string::npos);
      EXPECT_NE(r.why.find("core-hours"), std::string::npos);
    }
  }
  // The decisions log: export --decisions lists the added runs in the order decided, each with
  // its target, bracket, predicted cost and the run's state now.
  ASSERT_EQ(wait_for(spawn({"export", "--db", path("g.db"), "--campaign", "adaptive", "--decisions"},
                           path("decisions.json"), path("decisions.err"))),
            0)
      << slurp(path("decisions.err"));
  {
    const auto log_rows = nlohmann::json::parse(slurp(path("decisions.json")));
    auto store = granular::store::Store::open_read_only(path("g.db"));
    const auto refinements = store.refinements_of_campaign(store.find_campaign("adaptive")->id);
    ASSERT_EQ(log_rows.size(), refinements.size());
    for (std::size_t k = 0; k < refinements.size(); ++k) {
      EXPECT_EQ(log_rows[k]["run_id"], refinements[k].run_id);
      EXPECT_EQ(log_rows[k]["why"], refinements[k].why);
      EXPECT_TRUE(log_rows[k]["target"] == "mu_c" || log_rows[k]["target"] == "isostatic") << log_rows[k];
      EXPECT_GT(log_rows[k]["predicted_core_hours"].get<double>(), 0);
      EXPECT_TRUE(log_rows[k]["status"] == "converged" || log_rows[k]["status"] == "unconverged") << log_rows[k];
    }
  }
  // analyse prints the refinement's state beside the fits: the budget, each target per column,
  // the added runs (the shape of /api/campaigns/{id} refine).
  ASSERT_EQ(wait_for(spawn({"analyse", "--db", path("g.db"), "--campaign", "adaptive"}, path("analyse.json"),
                           path("analyse.err"))),
            0)
      << slurp(path("analyse.err"));
  {
    const auto refine = nlohmann::json::parse(slurp(path("analyse.json")))["refine"];
    ASSERT_TRUE(refine.is_object()) << refine;
    EXPECT_EQ(refine["budget_core_hours"], 1);
    EXPECT_GT(refine["spent_core_hours"].get<double>(), 0);
    EXPECT_EQ(refine["added_runs"].size(), decisions);
    ASSERT_EQ(refine["targets"].size(), 2u);
    EXPECT_EQ(refine["targets"][0]["fit"], "mu_c");
    EXPECT_FALSE(refine["targets"][0]["met"]);  // 1e-6 cannot be met
    EXPECT_EQ(refine["targets"][0]["columns"][0]["state"], "stalled");
    EXPECT_EQ(refine["targets"][1]["line"], "isostatic");
  }
  // The same file again: the same store state, the same decisions, nothing added.
  ASSERT_EQ(run(sweep("adaptive", "1")), 0) << slurp(path("run.err"));
  EXPECT_EQ(slurp(path("run.err")).find("refine: added run"), std::string::npos)
      << slurp(path("run.err"));
  auto store = granular::store::Store::open_read_only(path("g.db"));
  const auto campaign = store.find_campaign("adaptive");
  EXPECT_EQ(store.runs_of_campaign(campaign->id).size(), runs);
  EXPECT_EQ(store.refinements_of_campaign(campaign->id).size(), decisions);
}

// The isostatic line alone, its crossing (near I 1e-4 at S 1000) far below the bound 0.02: the
// extension down reaches the bound, where only δZ_bulk's sign decides. The run there asks for
// sign_stop, stops converged once the sign is 3 errors clear, well before the max_strain the
// other runs reach at their unreachable rel_tol, and the column stalls with no crossing within
// the bounds.
TEST_F(RefineCampaign, AnExtensionToTheIBoundStopsOnDZBulksSignAndTheColumnStalls) {
  const std::string text =
      R"({"name": "sign", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 1.5,
                  "rel_tol": 0.001},
  "measure": {"sample_strain": 0.002, "gamma_pdf": false},
  "refine": {"budget_core_hours": 1, "targets": [{"line": "isostatic", "precision": 0.1}],
             "bounds": {"I": [0.02, 0.2]}}})";
  ASSERT_EQ(run(text), 0) << slurp(path("run.err"));
  const std::string log = slurp(path("run.err"));
  EXPECT_NE(log.find("at the I bound, where g's sign decides"), std::string::npos) << log;
  EXPECT_NE(log.find("or once dZ_bulk's sign is 3 errors clear of 0 (sign_stop)"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("stalled (-): no crossing within the I bounds"), std::string::npos) << log;
  auto store = granular::store::Store::open_read_only(path("g.db"));
  const auto campaign = store.find_campaign("sign");
  ASSERT_TRUE(campaign);
  int at_bound = 0;
  for (const auto& r : store.runs_of_campaign(campaign->id)) {
    if (r.parameters.point.inertial_number != 0.02) {
      EXPECT_EQ(r.parameters.convergence.sign_stop, 0) << r.parameters.point.inertial_number;
      EXPECT_EQ(r.state, granular::store::RunState::unconverged) << r.message;
      continue;
    }
    ++at_bound;
    EXPECT_EQ(r.parameters.convergence.sign_stop, 1);
    EXPECT_EQ(r.state, granular::store::RunState::converged) << r.message;
    EXPECT_EQ(r.message.rfind("dZ_bulk's sign settled: ", 0), 0u) << r.message;
    EXPECT_LT(r.strain, 1.5);
  }
  EXPECT_EQ(at_bound, 1);
}

// The isostatic line at S 100, μp 0, to ±2 % on four grid runs of 60 grains and 0.6 strain
// around its I* (≈ 0.01): δZ_bulk's noise, not the runs' spacing, sets the error (g changes
// sign more than once, or sits at zero within its noise at an end). The planner then takes a
// grid run on to a larger max_strain, at most refine.max_strain's default 4 × 0.6: the same
// run id, reopened and run on, a decision of its own in the log and the store. (Which run, and
// what follows, depends on the trajectory, which differs between builds; the rule does not.)
// Run again: nothing is decided twice.
TEST_F(RefineCampaign, ACrossingStalledOnItsNoiseTakesARunOnToMoreStrain) {
  const std::string text =
      R"({"name": "noisy", "grid": {"S": [100], "I": [0.0095, 0.0102, 0.0109, 0.0116], "mu_p": [0]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0},
  "refine": {"budget_core_hours": 1, "targets": [{"line": "isostatic", "precision": 0.02}],
             "bounds": {"I": [0.001, 0.2]}}})";
  ASSERT_EQ(run(text), 0) << slurp(path("run.err"));
  const std::string log = slurp(path("run.err"));
  const std::size_t more = log.find("refine: more strain on run ");
  ASSERT_NE(more, std::string::npos) << log;
  const std::string continued = log.substr(more + 27, 16);
  EXPECT_NE(log.find("core-hours; more strain (max_strain ", more), std::string::npos) << log;

  auto store = granular::store::Store::open_read_only(path("g.db"));
  const auto campaign = store.find_campaign("noisy");
  ASSERT_TRUE(campaign);
  const auto run = store.find_run(continued);
  ASSERT_TRUE(run) << continued;
  const double max_strain = run->parameters.convergence.max_strain;
  EXPECT_GT(max_strain, 0.6);
  EXPECT_LE(max_strain, 2.4);
  EXPECT_GE(run->strain, max_strain - 1e-6);  // it ran on to its new max_strain
  const auto decisions = store.refinements_of_campaign(campaign->id);
  bool recorded = false;
  for (const auto& d : decisions)
    recorded = recorded || (d.run_id == continued &&
                            d.why.find("; more strain (max_strain ") != std::string::npos);
  EXPECT_TRUE(recorded);
  for (const auto& r : store.runs_of_campaign(campaign->id)) {
    EXPECT_LE(r.parameters.convergence.max_strain, 2.4);
    EXPECT_NE(r.state, granular::store::RunState::pending);
  }

  ASSERT_EQ(this->run(text), 0) << slurp(path("run.err"));
  const std::string again = slurp(path("run.err"));
  EXPECT_EQ(again.find("refine: more strain on run"), std::string::npos) << again;
  EXPECT_EQ(again.find("refine: added run"), std::string::npos) << again;
  EXPECT_EQ(store.refinements_of_campaign(campaign->id).size(), decisions.size());
}

TEST_F(RefineCampaign, ABudgetTheGridSpendsAddsNothing) {
  ASSERT_EQ(run(sweep("poor", "1e-9")), 0) << slurp(path("run.err"));
  const std::string log = slurp(path("run.err"));
  EXPECT_EQ(log.find("refine: added run"), std::string::npos) << log;
  EXPECT_NE(log.find("(budget spent)"), std::string::npos) << log;
  auto store = granular::store::Store::open_read_only(path("g.db"));
  EXPECT_EQ(store.runs_of_campaign(store.find_campaign("poor")->id).size(), 2u);
}

// Three rounds of 150-grain runs (about 2 s in all): μc's runs down to I 0.005 and the
// isostatic line's extension.
constexpr const char* kKilledSweep =
    R"({"name": "killed", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 150, "height": 12, "seed": 3},
  "convergence": {"transient_strain": 0.5, "min_strain": 0.5, "max_strain": 1.5, "rel_tol": 0.001},
  "refine": {"budget_core_hours": 1, "targets": [{"fit": "mu_c", "error": 1e-6}, {"line": "isostatic", "precision": 0.05}],
             "bounds": {"I": [0.005, 0.2]}}})";

class SlowRefineCampaign : public RefineCampaign {
 protected:
  pid_t start(const std::string& db) {
    std::ofstream(path("killed.json")) << kKilledSweep;
    return spawn({"run", path("killed.json"), "--db", path(db), "--jobs", "2",
                  "--checkpoint-seconds", "0.1"},
                 path(db + ".out"), path(db + ".err"));
  }
  // The campaign's runs (id, state) and its decisions (run, why), in the store's order.
  std::pair<std::set<std::string>, std::vector<std::string>> outcome(const std::string& db) {
    auto store = granular::store::Store::open_read_only(path(db));
    const auto campaign = store.find_campaign("killed");
    EXPECT_TRUE(campaign);
    std::set<std::string> runs;
    for (const auto& r : store.runs_of_campaign(campaign->id))
      runs.insert(r.run_id + " " + granular::store::to_string(r.state));
    std::vector<std::string> decisions;
    for (const auto& r : store.refinements_of_campaign(campaign->id))
      decisions.push_back(r.run_id + ": " + r.why);
    EXPECT_EQ(campaign->status, granular::store::CampaignStatus::done);
    return {runs, decisions};
  }
};

TEST_F(SlowRefineCampaign, KilledAfterEachDecisionResumesToTheSameDecisionsAndRuns) {
  ASSERT_EQ(wait_for(start("reference.db")), 0) << slurp(path("reference.db.err"));
  const auto reference = outcome("reference.db");
  ASSERT_GE(reference.second.size(), 2u) << "at least two rounds to interrupt";
  // Killed with SIGKILL as soon as the n-th decision is logged (its transaction committed, its
  // runs not finished), then run again; once more for the next decision.
  for (std::size_t n = 1; n <= 2; ++n) {
    const pid_t pid = start("killed.db");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    std::size_t logged = 0;
    while (std::chrono::steady_clock::now() < deadline && waitpid(pid, nullptr, WNOHANG) == 0) {
      const std::string log = slurp(path("killed.db.err"));
      logged = 0;
      for (auto at = log.find("refine: added run"); at != std::string::npos;
           at = log.find("refine: added run", at + 1))
        ++logged;
      if (logged >= n) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  ASSERT_EQ(wait_for(start("killed.db")), 0) << slurp(path("killed.db.err"));
  const auto resumed = outcome("killed.db");
  EXPECT_EQ(resumed.first, reference.first);
  EXPECT_EQ(resumed.second, reference.second);
}

}  // namespace
