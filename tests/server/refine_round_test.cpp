// A campaign's refinement round through the real store (server/campaign_refinement.hpp) on
// synthetic results (no physics): the new S values a bent isostatic line asks for, the added
// runs stopping on what the line needs (grid runs' ids unchanged), a warm start recorded with
// its source, and the same store state deciding the same runs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "bench/synthetic_campaigns.hpp"
#include "engine/identity.hpp"
#include "server/campaign_refinement.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::refinement {
namespace {

namespace fs = std::filesystem;

// The line bends at S 100: I* ∝ S^−0.5 below, S^−1.5 above; δZ_bulk = ½ ln(I/I*).
double bent_I_star(double S) {
  return S <= 100 ? 0.1 / std::sqrt(S) : 0.01 * std::pow(S / 100, -1.5);
}

const char* kBentSweep =
    R"({"name": "bent", "grid": {"S": [30, 100, 1000], "I": [0.1, 0.0001], "mu_p": [0]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0},
  "refine": {"budget_core_hours": 100000, "targets": [{"line": "isostatic", "precision": 0.05}],
             "bounds": {"I": [1e-5, 0.3], "S": [10, 5000]}}})";

class RefineRound : public testing::Test {
 protected:
  void SetUp() override {
    path_ =
        (fs::temp_directory_path() / ("granular_refine_round_" + std::to_string(getpid()) + ".db"))
            .string();
    fs::remove(path_);
  }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_ + suffix);
  }
  // Finishes every ready run with synthetic results on the bent line, each with an end state
  // (a stand-in checkpoint) when `end_states`.
  void finish_all(store::Store& store, std::int64_t campaign, bool end_states = false) {
    store::ClaimRequest claim;
    claim.worker = "synthetic";
    claim.campaign = campaign;
    while (auto run = store.claim_next_run(claim)) {
      const auto& p = run->parameters.point;
      auto results = bench::synthetic_results(run->parameters, random_);
      results.status = engine::RunStatus::converged;
      results.I = {p.inertial_number, 1e-4 * p.inertial_number};
      results.dZ_bulk = {0.5 * std::log(p.inertial_number / bent_I_star(p.stiffness)), 0.005};
      if (end_states) {
        const std::vector<std::byte> state(16, std::byte{7});
        ASSERT_EQ(store.save_checkpoint(run->lease, results.strain, state),
                  store::WriteOutcome::stored);
      }
      ASSERT_EQ(store.finish_run(run->lease, results), store::WriteOutcome::stored);
    }
  }
  // Finishes every ready run unconverged at its max_strain (measuring from strain 0.1), its I on
  // target, with an end state; `fill(I, results)` sets what the test reads (and may change the
  // status and strain).
  template <class Fill>
  void finish_unconverged(store::Store& store, std::int64_t campaign, Fill fill) {
    store::ClaimRequest claim;
    claim.worker = "synthetic";
    claim.campaign = campaign;
    while (auto run = store.claim_next_run(claim)) {
      const double I = run->parameters.point.inertial_number;
      auto results = bench::synthetic_results(run->parameters, random_);
      results.status = engine::RunStatus::unconverged;
      results.strain = run->parameters.convergence.max_strain;
      results.measuring_start_strain = 0.1;
      results.I = {I, 1e-4 * I};
      fill(I, results);
      const std::vector<std::byte> state(16, std::byte{7});
      ASSERT_EQ(store.save_checkpoint(run->lease, results.strain, state),
                store::WriteOutcome::stored);
      ASSERT_EQ(store.finish_run(run->lease, results), store::WriteOutcome::stored);
    }
  }
  std::string path_;
  std::mt19937_64 random_{3};
};

TEST_F(RefineRound, ABentLineGetsNewSValuesAndAddedRunsStopOnWhatTheLineNeeds) {
  store::Store store = store::Store::open(path_);
  const sweeps::SweepSpec spec = sweeps::parse_sweep(kBentSweep);
  const auto created = sweeps::submit_campaign(store, spec);
  // Grid runs keep the ids they always had (every statistic: stopping_statistics 0).
  std::set<std::string> grid;
  for (const auto& p : spec.runs) {
    EXPECT_EQ(p.convergence.stopping_statistics, 0u);
    grid.insert(engine::run_identity(p));
  }
  std::set<std::string> stored;
  for (const auto& run : store.runs_of_campaign(created.id)) stored.insert(run.run_id);
  EXPECT_EQ(stored, grid);

  const std::uint64_t line_bits = sched::stopping_statistics_for("isostatic");
  std::vector<std::string> reasons;
  std::set<double> S_added;
  for (int round = 0; round < 30; ++round) {
    finish_all(store, created.id);
    // The same store state decides the same runs (assess writes nothing).
    const RoundResult first = assess(store, created.id, spec),
                      again = assess(store, created.id, spec);
    ASSERT_EQ(first.decision.runs.size(), again.decision.runs.size());
    for (std::size_t k = 0; k < first.decision.runs.size(); ++k)
      EXPECT_EQ(why_text(first.decision.runs[k]), why_text(again.decision.runs[k]));
    const RoundResult done = refine_round(store, created.id, spec);
    ASSERT_EQ(done.decision.runs.size(), first.decision.runs.size());
    ASSERT_EQ(done.added.run_ids.size(), first.decision.runs.size());
    for (std::size_t k = 0; k < done.added.run_ids.size(); ++k) {
      const analysis::Proposal& p = first.decision.runs[k];
      const auto run = store.find_run(done.added.run_ids[k]);
      ASSERT_TRUE(run);
      EXPECT_EQ(run->parameters.convergence.stopping_statistics, line_bits);
      EXPECT_EQ(done.added.run_ids[k], engine::run_identity(refined_parameters(spec, p)));
      EXPECT_NE(done.added.run_ids[k], engine::run_identity(spec.run_at(p.S, p.I, p.mu_p)));
      EXPECT_EQ(grid.count(done.added.run_ids[k]), 0u);
      reasons.push_back(p.reason);
      if (p.reason.rfind("new S", 0) == 0) S_added.insert(p.S);
    }
    // Decided again at once (a kill -9 after the commit): nothing twice.
    EXPECT_TRUE(refine_round(store, created.id, spec).added.run_ids.empty());
    if (done.finished()) {
      EXPECT_TRUE(done.decision.all_met());
      break;
    }
  }
  EXPECT_EQ(S_added.count(316), 1u) << "new S values: " << S_added.size();
  EXPECT_EQ(S_added.count(54.8), 1u);
  const auto records = store.refinements_of_campaign(created.id);
  ASSERT_EQ(records.size(), reasons.size());
  for (std::size_t k = 0; k < records.size(); ++k) {  // whole, however long (a new S's is)
    const auto decision = parse_why(records[k].why);
    ASSERT_TRUE(decision) << records[k].why;
    EXPECT_EQ(decision->reason, reasons[k]);
  }
  // The grid's runs are as they were.
  for (const std::string& id : grid)
    EXPECT_EQ(store.find_run(id)->parameters.convergence.stopping_statistics, 0u);
}

TEST_F(RefineRound, AWarmStartIsRecordedWithItsSourceAndOnlyWhenAsked) {
  const std::string cold_text =
      R"({"name": "warm", "grid": {"S": [100], "I": [0.3, 0.1], "mu_p": [0]},
    "system": {"grains": 60, "height": 8, "bulk_margin": 2},
    "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                    "rel_tol": 0},
    "refine": {"budget_core_hours": 1000, "targets": [{"line": "isostatic", "precision": 0.05}],
               "bounds": {"I": [1e-5, 0.3]}WARM}})";
  const auto sweep = [&](const std::string& warm) {
    std::string text = cold_text;
    text.replace(text.find("WARM"), 4, warm);
    return sweeps::parse_sweep(text);
  };
  store::Store store = store::Store::open(path_);
  const sweeps::SweepSpec cold = sweep(""), warm = sweep(R"(, "warm_start": true)");
  EXPECT_EQ(cold.definition.find("warm_start"), std::string::npos);
  const auto created = sweeps::submit_campaign(store, warm);
  finish_all(store, created.id, true);
  ASSERT_EQ(store.campaign_runs_with_checkpoint(created.id).size(), 2u);
  // The same state without the flag: a cold run.
  const RoundResult without = assess(store, created.id, cold);
  ASSERT_EQ(without.decision.runs.size(), 1u);
  EXPECT_TRUE(without.decision.runs[0].warm_start_from.empty());

  const RoundResult round = refine_round(store, created.id, warm);
  ASSERT_EQ(round.added.run_ids.size(), 1u);
  const analysis::Proposal& p = round.added_proposals.at(0);
  const std::string source = engine::run_identity(warm.runs[1]);  // I 0.1, nearest below
  ASSERT_EQ(warm.runs[1].point.inertial_number, 0.1);
  EXPECT_LT(p.I, 0.1);
  EXPECT_EQ(p.warm_start_from, source);
  EXPECT_EQ(round.added.run_ids[0],
            engine::warm_start_identity(refined_parameters(warm, p), source, 0.6));
  const auto run = store.find_run(round.added.run_ids[0]);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->warm_start_from, source);
  const auto records = store.refinements_of_campaign(created.id);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_NE(records[0].why.find("; warm start from run " + source + " (I 0.1)"), std::string::npos)
      << records[0].why;
  // It waits for its source's end state (this stand-in does not restore, so it stays waiting).
  store::ClaimRequest claim;
  claim.worker = "w";
  claim.campaign = created.id;
  EXPECT_FALSE(store.claim_next_run(claim).has_value());
  // Replayed: the same run, nothing twice.
  EXPECT_TRUE(refine_round(store, created.id, warm).added.run_ids.empty());
}

// A crossing whose error is its runs' noise, through the real store: δZ_bulk at zero within its
// noise at the lowest I and flat toward its neighbour (isostatic_stiff's μp 0.4, S 1000). The
// round takes the lowest run on to a larger max_strain (refine.max_strain by default 4× the
// sweep's 0.6): the run reopens, goes on from its checkpoint, and once it has ended quieter the
// column extends below it. Replayed, the round continues nothing twice.
TEST_F(RefineRound, ACrossingStalledOnItsNoiseContinuesItsNoisiestRunThenExtends) {
  const sweeps::SweepSpec spec = sweeps::parse_sweep(
      R"({"name": "noisy", "grid": {"S": [1000], "I": [0.001, 0.0001, 0.00005], "mu_p": [0.4]},
    "system": {"grains": 60, "height": 8, "bulk_margin": 2},
    "convergence": {"transient_strain": 0.1, "max_transient_strain": 0, "min_strain": 0.3,
                    "max_strain": 0.6, "rel_tol": 0},
    "refine": {"budget_core_hours": 100000, "targets": [{"line": "isostatic", "precision": 0.1}],
               "bounds": {"I": [1e-5, 0.3]}}})");
  ASSERT_TRUE(spec.refine);
  EXPECT_EQ(spec.refine->max_strain, 2.4);  // 4 x the sweep's max_strain
  EXPECT_EQ(spec.definition.find("max_strain\": 2.4"), std::string::npos);
  store::Store store = store::Store::open(path_);
  const auto created = sweeps::submit_campaign(store, spec);
  // δZ_bulk ± error by target I; the lowest run's error ÷ √factor once it has more strain.
  const auto finish = [&](double lowest_factor) {
    finish_unconverged(store, created.id, [&](double I, engine::RunResults& results) {
      results.dZ_bulk = I < 7e-5   ? engine::Estimate{0.0041, 0.0056 / std::sqrt(lowest_factor)}
                        : I < 5e-4 ? engine::Estimate{0.0025, 0.005}
                                   : engine::Estimate{0.095, 0.0046};
    });
  };
  finish(1);
  const std::string lowest = engine::run_identity(spec.run_at(1000, 0.00005, 0.4));

  const RoundResult round = refine_round(store, created.id, spec);
  ASSERT_EQ(round.decision.runs.size(), 1u);
  const analysis::Proposal& more = round.decision.runs[0];
  EXPECT_EQ(more.continues_run, lowest);
  ASSERT_EQ(round.added.run_ids, std::vector<std::string>{lowest});
  EXPECT_GT(more.max_strain, 0.6);
  EXPECT_LE(more.max_strain, 2.4);
  EXPECT_GT(more.predicted_core_hours, 0);
  const auto reopened = store.find_run(lowest);
  EXPECT_EQ(reopened->state, store::RunState::pending);
  EXPECT_EQ(reopened->parameters.convergence.max_strain, more.max_strain);
  const auto records = store.refinements_of_campaign(created.id);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_NE(records[0].why.find("goes on to max_strain"), std::string::npos) << records[0].why;
  EXPECT_NE(records[0].why.find("from its checkpoint at strain 0.6"), std::string::npos);
  const auto read_back = parse_why(records[0].why);  // the decisions log reads it as more strain
  ASSERT_TRUE(read_back);
  EXPECT_EQ(read_back->max_strain, more.max_strain);
  // Decided again at once (a kill -9 after the commit): the run is pending, the column waits.
  EXPECT_TRUE(refine_round(store, created.id, spec).added.run_ids.empty());

  // It goes on from its checkpoint and ends quieter: the column now extends below it.
  store::ClaimRequest claim;
  claim.worker = "synthetic";
  claim.campaign = created.id;
  {
    auto run = store.claim_next_run(claim);
    ASSERT_TRUE(run);
    EXPECT_EQ(run->lease.run_id, lowest);
    ASSERT_TRUE(run->checkpoint);
    EXPECT_EQ(run->checkpoint->strain, 0.6);
    store.release_run(run->lease);
  }
  finish((more.max_strain - 0.1) / 0.5);
  const RoundResult next = refine_round(store, created.id, spec);
  ASSERT_EQ(next.decision.runs.size(), 1u) << next.decision.columns.at(0).reason;
  EXPECT_TRUE(next.decision.runs[0].continues_run.empty());
  EXPECT_LT(next.decision.runs[0].I, 5e-5);
  EXPECT_EQ(store.refinements_of_campaign(created.id).size(), 2u);
}

// A fit stalled at the lower I bound, through the real store: μc at S 100 (μ = 0.25 + 0.5 √I)
// with its run at the bound I 0.001 ended at its overlap bound, so no run there can tighten it
// (μc at μp 0.4, S 20 in isostatic_refine). The round takes the column's lowest run that ended at
// its max_strain (I 0.003) on to more strain; it reopens from its checkpoint, and once it has
// ended quieter μc's error is smaller. Replayed, the round continues nothing twice.
TEST_F(RefineRound, AFitStalledAtTheBoundTakesItsLowestRunThatCanGoOnToMoreStrain) {
  const sweeps::SweepSpec spec = sweeps::parse_sweep(
      R"({"name": "fit", "grid": {"S": [100], "I": [0.001, 0.003, 0.01, 0.03, 0.1], "mu_p": [0.4]},
    "system": {"grains": 60, "height": 8, "bulk_margin": 2},
    "convergence": {"transient_strain": 0.1, "max_transient_strain": 0, "min_strain": 0.3,
                    "max_strain": 0.6, "rel_tol": 0},
    "refine": {"budget_core_hours": 100000, "targets": [{"fit": "mu_c", "error": 0.003}],
               "bounds": {"I": [0.001, 0.3]}}})");
  ASSERT_TRUE(spec.refine);
  store::Store store = store::Store::open(path_);
  const auto created = sweeps::submit_campaign(store, spec);
  // μ ± error by target I; the run at 0.003 ÷ √factor once it has more strain.
  const auto finish = [&](double factor_at_0003) {
    finish_unconverged(store, created.id, [&](double I, engine::RunResults& results) {
      if (I < 0.002) {  // the run at the bound crossed its overlap bound
        results.status = engine::RunStatus::overlap_bound;
        results.strain = 0.5;
      }
      const double error = I > 0.002 && I < 0.005 ? 0.006 / std::sqrt(factor_at_0003) : 0.006;
      results.mu = {0.25 + 0.5 * std::sqrt(I), error};
    });
  };
  finish(1);
  const std::string next_lowest = engine::run_identity(spec.run_at(100, 0.003, 0.4));

  const RoundResult round = refine_round(store, created.id, spec);
  ASSERT_EQ(round.decision.runs.size(), 1u) << round.decision.columns.at(0).reason;
  const analysis::Proposal& more = round.decision.runs[0];
  EXPECT_EQ(more.target, "mu_c");
  EXPECT_EQ(more.continues_run, next_lowest);
  ASSERT_EQ(round.added.run_ids, std::vector<std::string>{next_lowest});
  EXPECT_GT(more.max_strain, 0.6);
  EXPECT_LE(more.max_strain, 2.4);
  const double error_before = round.decision.columns.at(0).now;
  EXPECT_GT(error_before, 0.003);
  const auto reopened = store.find_run(next_lowest);
  EXPECT_EQ(reopened->state, store::RunState::pending);
  EXPECT_EQ(reopened->parameters.convergence.max_strain, more.max_strain);
  const auto records = store.refinements_of_campaign(created.id);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_NE(records[0].why.find("so its run at I 0.003 goes on to max_strain"), std::string::npos)
      << records[0].why;
  EXPECT_NE(records[0].why.find("from its checkpoint at strain 0.6"), std::string::npos);
  // Decided again at once (a kill -9 after the commit): the run is pending, the column waits.
  EXPECT_TRUE(refine_round(store, created.id, spec).added.run_ids.empty());

  // It goes on and ends quieter: μc's error falls (here still above the target, with the run at
  // refine.max_strain, 4 × the sweep's: the column stalls and says so).
  finish((more.max_strain - 0.1) / 0.5);
  const RoundResult next = refine_round(store, created.id, spec);
  EXPECT_LT(next.decision.columns.at(0).now, error_before);
  if (more.max_strain == 2.4) {
    EXPECT_TRUE(next.decision.runs.empty());
    EXPECT_NE(next.decision.columns.at(0).reason.find("the refinement's most"), std::string::npos)
        << next.decision.columns.at(0).reason;
  }
}

}  // namespace
}  // namespace granular::refinement

namespace granular::refinement {
namespace {

// A refined campaign whose budget is spent, given again with only refine.budget_core_hours
// raised, resumes under the new budget: the store keeps the new definition and the next round
// adds runs. Any other change is still a conflict, a budget lowered is taken as given.
TEST_F(RefineRound, ACampaignResumedWithOnlyItsBudgetChangedGoesOnUnderTheNewBudget) {
  const auto with_budget = [](const std::string& budget, const std::string& precision = "0.05") {
    std::string text = kBentSweep;
    text.replace(text.find("100000"), 6, budget);
    text.replace(text.find("0.05"), 4, precision);
    return sweeps::parse_sweep(text);
  };
  store::Store store = store::Store::open(path_);
  const sweeps::SweepSpec tight = with_budget("1e-6");
  const auto created = sweeps::submit_campaign(store, tight);
  EXPECT_FALSE(created.budget_changed);
  finish_all(store, created.id);
  EXPECT_TRUE(refine_round(store, created.id, tight).added.run_ids.empty());  // the budget is spent

  const sweeps::SweepSpec raised = with_budget("100000");
  const auto resumed = sweeps::submit_campaign(store, raised);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(resumed.id, created.id);
  ASSERT_TRUE(resumed.budget_changed);
  EXPECT_EQ(resumed.budget_changed->from, 1e-6);
  EXPECT_EQ(resumed.budget_changed->to, 100000);
  EXPECT_EQ(sweeps::describe(*resumed.budget_changed),
            "refine budget changed from 1e-06 to 100000 core-hours");
  EXPECT_EQ(store.find_campaign(created.id)->definition, raised.definition);
  EXPECT_FALSE(refine_round(store, created.id, raised).added.run_ids.empty());
  // Given again as it now is: no change.
  EXPECT_FALSE(sweeps::submit_campaign(store, raised).budget_changed);

  // The budget and anything else: the store's conflict, the stored definition kept.
  EXPECT_THROW(sweeps::submit_campaign(store, with_budget("200000", "0.06")), store::ConflictError);
  EXPECT_THROW(sweeps::submit_campaign(store, with_budget("100000", "0.06")), store::ConflictError);
  EXPECT_EQ(store.find_campaign(created.id)->definition, raised.definition);
  // Lowered: taken as given (the refinement stops sooner).
  const auto lowered = sweeps::submit_campaign(store, with_budget("5"));
  ASSERT_TRUE(lowered.budget_changed);
  EXPECT_EQ(lowered.budget_changed->to, 5);

  // budget_change itself: only between two refined definitions that differ in nothing else.
  EXPECT_FALSE(
      sweeps::budget_change(raised.definition, raised.definition + " "));  // the same budget
  EXPECT_TRUE(sweeps::budget_change(raised.definition, with_budget("7").definition));
  const sweeps::SweepSpec plain = sweeps::parse_sweep(
      R"({"name": "bent", "grid": {"S": [30], "I": [0.1], "mu_p": [0]},
          "system": {"grains": 60, "height": 8, "bulk_margin": 2}})");
  EXPECT_FALSE(sweeps::budget_change(plain.definition, raised.definition));
  EXPECT_FALSE(sweeps::budget_change("not json", raised.definition));
}

}  // namespace
}  // namespace granular::refinement
