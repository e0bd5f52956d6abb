// The run objects of /runs and /api/runs/{id} (server/http/api_json.cpp).
#include "server/http/api_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <vector>

#include "engine/statistics/block_average.hpp"

#include "server/results_json.hpp"
#include "store/store.hpp"

namespace granular::server {
namespace {

// max_transient_strain 0 turns the truncation off; a run says so by name, finished or not
// (issue 21: the demo ran with it off and nothing on the run page said so).
TEST(ApiJson, EveryRunSaysWhetherItsSteadyStateTestWasOn) {
  store::RunRecord run;
  run.run_id = "1";
  run.parameters.convergence.transient_strain = 1;
  run.parameters.convergence.max_transient_strain = 0;
  EXPECT_EQ(run_json(run).at("steady_test"), false);  // pending: no statistics yet
  engine::RunResults measured;
  measured.status = engine::RunStatus::unconverged;
  measured.strain = 6;
  measured.measuring_start_strain = 1;
  run.state = store::RunState::unconverged;
  run.statistics = measured;
  EXPECT_EQ(run_json(run).at("steady_test"), false);
  run.parameters.convergence.max_transient_strain = 25;
  EXPECT_EQ(run_json(run).at("steady_test"), true);
}

// The run page draws the running mean of μ the server sends (issue 23: no statistics in the
// dashboard): each point is block_average of the μ samples from the steady start up to it.
TEST(ApiJson, RunningMeanIsTheEnginesBlockAverageOfEachPrefix) {
  store::RunRecord run;
  run.run_id = "1";
  run.parameters.convergence.transient_strain = 1;
  engine::RunResults measured;
  measured.status = engine::RunStatus::converged;
  measured.measuring_start_strain = 1.5;
  run.state = store::RunState::converged;
  run.statistics = measured;
  std::vector<engine::Sample> series;
  std::vector<double> steady;  // μ of the samples at strain ≥ 1.5
  for (int k = 0; k < 1000; ++k) {
    engine::Sample s;
    s.strain = 0.01 * k;
    s.mu = 0.3 + 0.02 * std::sin(0.37 * k) + 0.01 * std::cos(1.3 * k * k);
    if (s.strain >= 1.5) steady.push_back(s.mu);
    series.push_back(s);
  }
  const auto out = run_with_series_json(run, series);
  const auto& running = out.at("mu_running");
  ASSERT_EQ(running.at("strain").size(), running.at("mean").size());
  ASSERT_EQ(running.at("strain").size(), running.at("error").size());
  EXPECT_LE(running.at("strain").size(), 121u);
  EXPECT_GE(running.at("strain").size(), 100u);
  EXPECT_DOUBLE_EQ(running.at("from_strain").get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(running.at("strain").back().get<double>(), series.back().strain);  // ends at the whole series
  for (std::size_t i = 0; i < running.at("strain").size(); ++i) {
    const double strain = running.at("strain")[i].get<double>();
    // The prefix: every steady sample up to this strain.
    std::size_t end = 0;
    while (end < steady.size() && series[series.size() - steady.size() + end].strain <= strain) ++end;
    ASSERT_GE(end, kRunningMeanMinSamples);
    const engine::Estimate expected = engine::statistics::block_average(std::span<const double>(steady.data(), end));
    EXPECT_EQ(running.at("mean")[i].get<double>(), expected.mean) << i;
    EXPECT_EQ(running.at("error")[i].get<double>(), expected.error) << i;
  }
  // The series' keys are unchanged beside it.
  EXPECT_EQ(out.at("series").at("mu").size(), series.size());
}

}  // namespace
}  // namespace granular::server
