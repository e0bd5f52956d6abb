// Core-hours, ETA and the plain progress lines (sweeps/progress_report.hpp).
#include "sweeps/progress_report.hpp"

#include <gtest/gtest.h>

#include "sweeps/cost.hpp"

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
  EXPECT_EQ(summary_line(progress, {7200, 3600, 3600}, 1800.0),
            "2/3 finished (1 converged, 0 failed), 0 running, 1 pending; core-hours 1 spent, 1 "
            "left; ETA 30m00s");
}

}  // namespace
}  // namespace granular::sweeps
