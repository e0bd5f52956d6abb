// Core-hours (measured and by the model on the store's calibration), ETA and the plain progress
// lines (sweeps/progress_report.hpp).
#include "sweeps/progress_report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "sweeps/cost.hpp"
#include "sweeps/machine_calibration.hpp"
#include "sweeps/rate_probe.hpp"

namespace granular::sweeps {
namespace {

store::RunRecord record(double I, store::RunState state, double strain) {
  store::RunRecord run;
  run.run_id = "0123456789abcdef";
  run.parameters.point = {1000, I, 0.4};
  run.parameters.system.grains = 400;
  run.parameters.convergence.max_strain = 20;
  run.parameters.convergence.rel_tol = 0;  // runs to max_strain: the model's strain is 20
  run.parameters.convergence.max_transient_strain = 0;
  run.state = state;
  run.strain = strain;
  return run;
}

TEST(ProgressReport, CostSplitsTheModelByTheStrainReached) {
  const std::vector<store::RunRecord> runs = {record(0.01, store::RunState::converged, 20),
                                              record(0.1, store::RunState::running, 5),
                                              record(0.03, store::RunState::pending, 0)};
  std::vector<engine::RunParameters> parameters;
  for (const auto& run : runs) parameters.push_back(run.parameters);
  const CampaignEstimate model = estimate_campaign(parameters);
  const CostProgress cost = cost_progress(runs);
  EXPECT_NEAR(cost.total, model.core_seconds, 1e-9 * model.core_seconds);
  EXPECT_NEAR(cost.spent, model.runs[0].core_seconds + model.runs[1].core_seconds / 4,
              1e-9 * model.core_seconds);
  EXPECT_NEAR(cost.left, model.runs[1].core_seconds * 3 / 4 + model.runs[2].core_seconds,
              1e-9 * model.core_seconds);
}

// A pending run goes on from its checkpoint, or from the start without one: a run reopened for
// more strain after its checkpoint was lost (a plain archive) has all of it still to run, and
// what it ran before stays spent.
TEST(ProgressReport, APendingRunHasLeftWhatLiesBeyondItsCheckpointOrAllOfItWithoutOne) {
  std::vector<store::RunRecord> runs = {record(0.03, store::RunState::pending, 20),
                                        record(0.03, store::RunState::pending, 20)};
  runs[0].parameters.convergence.max_strain = runs[1].parameters.convergence.max_strain = 40;
  runs[0].checkpoint_strain = 20;  // reopened with its checkpoint: goes on from 20
  const CampaignEstimate model = estimate_campaign({runs[0].parameters});
  const double per_strain = model.runs[0].core_seconds / 40;
  const CostProgress with = cost_progress({runs[0]}), without = cost_progress({runs[1]});
  EXPECT_NEAR(with.spent, 20 * per_strain, 1e-9 * model.core_seconds);
  EXPECT_NEAR(with.left, 20 * per_strain, 1e-9 * model.core_seconds);
  EXPECT_NEAR(without.spent, 20 * per_strain, 1e-9 * model.core_seconds);
  EXPECT_NEAR(without.left, 40 * per_strain, 1e-9 * model.core_seconds);
}

TEST(ProgressReport, SpentIsTheMeasuredCpuTimeWhereRunsHaveItAndTheModelElsewhere) {
  std::vector<store::RunRecord> runs = {record(0.01, store::RunState::converged, 20),
                                        record(0.1, store::RunState::running, 5),
                                        record(0.03, store::RunState::converged, 20)};
  runs[0].cpu_seconds = 123.0;
  runs[1].cpu_seconds = 4.5;  // up to its latest checkpoint
  const CostProgress model = cost_progress(std::vector{runs[0], runs[1], runs[2]});
  std::vector<engine::RunParameters> parameters;
  for (const auto& run : runs) parameters.push_back(run.parameters);
  const CampaignEstimate estimate = estimate_campaign(parameters);
  EXPECT_EQ(model.measured_runs, 2);
  EXPECT_NEAR(model.spent_measured, 123.0 + 4.5 + estimate.runs[2].core_seconds,
              1e-9 * estimate.core_seconds);
  // The model's split is unchanged by what was measured.
  EXPECT_NEAR(model.spent,
              estimate.runs[0].core_seconds + estimate.runs[1].core_seconds / 4 +
                  estimate.runs[2].core_seconds,
              1e-9 * estimate.core_seconds);
}

// The live reports price what is left on the calibration `plan --db` chooses for the store: its
// stored probe of this machine when it has one (cached until a newer probe or run comes).
TEST(ProgressReport, CostIsPricedOnTheStoresCalibrationOfThisMachineWhenItHasOne) {
  const auto directory = std::filesystem::temp_directory_path() /
                         ("granular-progress-calibration-" + std::to_string(::getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  {
    store::Store store = store::Store::open((directory / "g.db").string());
    const MachineCalibration none = cached_store_calibration(store);
    EXPECT_EQ(none.origin.frictional, RateSource::compiled_in);
    EXPECT_EQ(none.constants.frictional_rate, measured_calibration().frictional_rate);
    // A probe at a tenth of the compiled-in frictional rate, at S 1000 and S 50.
    const double rate = measured_calibration().frictional_rate / 10;
    const store::RateProbeRecord probe{
        this_machine(),
        0,
        {store::RateMeasurement{0.4, 1000, 0.01, 500, rate, 1.0, 1.0},
         store::RateMeasurement{0.4, 50, 0.01, 500, rate, 1.0, 1.0}}};
    store.record_rate_probe(probe);
    const MachineCalibration stored = cached_store_calibration(store);
    EXPECT_EQ(stored.origin.frictional, RateSource::probe);
    EXPECT_NE(stored.origin.text().find("probe of "), std::string::npos) << stored.origin.text();
    EXPECT_DOUBLE_EQ(stored.constants.frictional_rate, rate);
    EXPECT_EQ(stored.constants.frictional_rate,
              store_calibration(store, ProbePolicy::stored_only).constants.frictional_rate);
    // What is left costs ten times the compiled-in model's (the frictional kernel's rate).
    const std::vector<store::RunRecord> runs = {record(0.1, store::RunState::pending, 0)};
    const CostProgress priced = cost_progress(runs, stored.constants),
                       compiled = cost_progress(runs);
    EXPECT_GT(priced.left, 5 * compiled.left);
  }
  std::filesystem::remove_all(directory);
}

TEST(ProgressReport, EtaAtThePaceSoFar) {
  EXPECT_FALSE(eta_seconds(10, 0, 100));
  EXPECT_DOUBLE_EQ(*eta_seconds(30, 10, 100), 300);
  EXPECT_DOUBLE_EQ(*eta_seconds(0, 0, 0), 0);
  EXPECT_EQ(duration_text(3725), "1h02m");
  EXPECT_EQ(duration_text(187), "3m07s");
  EXPECT_EQ(duration_text(std::nullopt), "?");
}

TEST(ProgressReport, LinesUseTheWordsOfTheProgressCounts) {
  auto run = record(0.01, store::RunState::converged, 12.5);
  run.statistics = engine::RunResults{};
  run.statistics->mu = {0.3812, 0.0021};
  run.started_ms = 0;
  run.finished_ms = 187'000;
  EXPECT_EQ(
      finished_run_line(run),
      "run 0123456789ab S=1000 I=0.01 mu_p=0.4 converged mu 0.3812 +- 0.0021 strain 12.5 in 3m07s");
  const auto progress = progress_of({run, record(0.1, store::RunState::unconverged, 20),
                                     record(0.1, store::RunState::pending, 0)});
  EXPECT_EQ(progress.finished(), 2);
  EXPECT_EQ(progress.converged, 1);
  EXPECT_EQ(summary_line(progress, {7200, 3600, 3600, 3600, 0}, 1800.0),
            "2/3 finished (1 converged, 0 failed), 0 running, 1 pending; core-hours 1 spent, 1 "
            "left; ETA 30m00s");
  // Measured CPU time where runs have it.
  EXPECT_EQ(summary_line(progress, {7200, 3600, 3600, 5400, 2}, 1800.0),
            "2/3 finished (1 converged, 0 failed), 0 running, 1 pending; core-hours 1.5 spent (CPU "
            "time of 2 "
            "runs), 1 left; ETA 30m00s");
  run.cpu_seconds = 181;
  EXPECT_EQ(finished_run_line(run),
            "run 0123456789ab S=1000 I=0.01 mu_p=0.4 converged mu 0.3812 +- 0.0021 strain 12.5 in "
            "3m07s (CPU "
            "3m01s)");
}

}  // namespace
}  // namespace granular::sweeps
