// Where a run's steady part begins and its physical test (engine/statistics/steady_state.hpp), on
// synthetic series whose transient, error and drift are known: the truncation cuts a decaying
// transient off so that the remaining mean is honest within its own error, the latest statistic
// decides, the caps hold; the physical test passes a steady flow at its stated false-alarm rate
// and fails walls that carry different stresses or a gap that compacts, each by an effect that
// matters.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/statistics/block_average.hpp"
#include "engine/statistics/steady_state.hpp"
#include "synthetic_series.hpp"

namespace granular::engine::statistics {
namespace {

using testing::ar1_series;
using testing::with_transient;

std::vector<double> scaled(std::vector<double> x, double mean, double sigma) {
  for (double& v : x) v = mean + sigma * v;
  return x;
}

std::vector<double> with_drift(std::vector<double> x, double total) {
  for (std::size_t t = 0; t < x.size(); ++t) x[t] += total * static_cast<double>(t) / static_cast<double>(x.size() - 1);
  return x;
}

// AR(1) with φ = 0.9 (statistical inefficiency 19, spread 2.3 × the noise): 1000 samples of a
// steady flow's walls (error of the imbalance ≈ 0.0009) and gap (δH ≈ 0.046).
struct Flow {
  std::uint64_t seed = 1;
  std::size_t n = 1000;
  std::vector<double> mu_top = scaled(ar1_series(0.9, n, 10 * seed + 1), 0.35, 0.002);
  std::vector<double> mu_bot = scaled(ar1_series(0.9, n, 10 * seed + 2), 0.35, 0.002);
  std::vector<double> H = scaled(ar1_series(0.9, n, 10 * seed + 3), 50, 0.02);
  std::vector<double> momentum = scaled(ar1_series(0.9, n, 10 * seed + 4), 0, 1);
  SteadyWindow window() const { return {mu_top, mu_bot, H, momentum, 100, 40, 0.001}; }
};

TEST(SteadyStart, CutsADecayingTransientSoThatTheMeanIsHonestWithinItsError) {
  // AR(1) with φ = 0.8 has variance 1/(1 − φ²) and statistical inefficiency g = (1 + φ)/(1 − φ),
  // so the mean of m samples has the known error sqrt(g / ((1 − φ²) m)). Over 100 records the
  // truncated mean falls within 2 known errors of the true mean 0 about 95 % of the time, and its
  // block error (what the run reports) is that known error within 25 % on average; without the
  // cut, the transient's bias of about 4.7 known errors leaves no record honest.
  const double phi = 0.8, g = (1 + phi) / (1 - phi), variance = 1 / (1 - phi * phi);
  const auto known_error = [&](std::size_t m) { return std::sqrt(g * variance / static_cast<double>(m)); };
  int honest = 0, honest_uncut = 0;
  double error_ratio_sum = 0;
  const int records = 100;
  for (int seed = 1; seed <= records; ++seed) {
    const std::vector<double> x = with_transient(ar1_series(phi, 4000, seed), 10.0, 150);
    const std::vector<std::span<const double>> series = {x};
    const SteadyStart start = steady_start(series, x.size());
    EXPECT_GT(start.start, 150u) << "seed " << seed;
    const std::size_t kept = x.size() - start.start;
    const Estimate cut = block_average(std::span<const double>(x).subspan(start.start));
    if (std::abs(cut.mean) < 2 * known_error(kept)) ++honest;
    if (std::abs(block_average(x).mean) < 2 * known_error(x.size())) ++honest_uncut;
    error_ratio_sum += cut.error / known_error(kept);
  }
  EXPECT_GE(honest, 88) << honest;
  EXPECT_EQ(honest_uncut, 0) << honest_uncut;
  EXPECT_NEAR(error_ratio_sum / records, 1.0, 0.25);
}

TEST(SteadyStart, AStationaryRecordKeepsMostOfItself) {
  int early = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    const std::vector<double> x = ar1_series(0.8, 4000, seed);
    const std::vector<std::span<const double>> series = {x};
    if (steady_start(series, x.size()).start < 800) ++early;
  }
  EXPECT_GE(early, 17);
}

TEST(SteadyStart, TheLatestStatisticDecides) {
  const std::vector<double> fast = with_transient(ar1_series(0.5, 4000, 1), 10.0, 20);
  const std::vector<double> slow = with_transient(ar1_series(0.5, 4000, 2), 10.0, 200);
  const std::vector<std::span<const double>> series = {fast, slow};
  const SteadyStart start = steady_start(series, 4000);
  EXPECT_EQ(start.deciding, 1u);
  EXPECT_GT(start.start, 400u);  // two decay times of the slow one
  EXPECT_EQ(start.capped, SteadyStart::Cap::none);
}

TEST(SteadyStart, IsCappedAtTheLatestAllowedAndAtHalfTheRecord) {
  const std::vector<double> slow = with_transient(ar1_series(0.5, 4000, 2), 10.0, 200);
  const std::vector<std::span<const double>> series = {slow};
  const SteadyStart capped = steady_start(series, 100);
  EXPECT_EQ(capped.start, 100u);
  EXPECT_EQ(capped.capped, SteadyStart::Cap::latest);
  // A transient over 3/4 of the record: the steady part keeps half.
  const std::vector<double> late = with_transient(ar1_series(0.5, 4000, 3), 10.0, 1500);
  const std::vector<std::span<const double>> late_series = {late};
  const SteadyStart half = steady_start(late_series, 4000);
  EXPECT_EQ(half.start, 2000u);
  EXPECT_EQ(half.capped, SteadyStart::Cap::half);
}

TEST(SteadyStart, TooShortARecordStartsAtZero) {
  const std::vector<double> x = {5, 4, 3, 2, 1, 1, 1, 1, 1, 1};
  const std::vector<std::span<const double>> series = {x};
  EXPECT_EQ(steady_start(series, 10).start, 0u);
}

TEST(SteadyWindow, ASteadyFlowPassesAtTheStatedFalseAlarmRate) {
  int alarms = 0;
  const int flows = 200;
  for (int seed = 1; seed <= flows; ++seed) {
    Flow flow{static_cast<std::uint64_t>(seed)};
    const SteadyVerdict v = check_steady_window(flow.window());
    if (!v.steady) ++alarms;
  }
  // kSteadyFalseAlarm = 5 %: 10 of 200 expected; allow the binomial spread (and the estimators').
  EXPECT_LE(alarms, 25) << alarms << " false alarms in " << flows;
  const SteadyVerdict v = check_steady_window(Flow{2}.window());
  ASSERT_TRUE(v.steady) << v.reason;
  EXPECT_NE(v.reason.find("walls agree"), std::string::npos) << v.reason;
}

TEST(SteadyWindow, WallsThatCarryDifferentStressesFail) {
  Flow flow;
  for (double& v : flow.mu_top) v += 0.02;
  const SteadyVerdict v = check_steady_window(flow.window());
  EXPECT_FALSE(v.steady);
  EXPECT_NE(v.reason.find("walls disagree"), std::string::npos) << v.reason;
}

TEST(SteadyWindow, AnImbalanceBelowTheEffectThatMattersPasses) {
  // 0.005 apart: about 5 standard errors after 1000 samples, but below an effect of 0.01 in μ.
  Flow flow;
  for (double& v : flow.mu_top) v += 0.005;
  SteadyWindow w = flow.window();
  EXPECT_FALSE(check_steady_window(w).steady);
  w.wall_effect = 0.01;
  EXPECT_TRUE(check_steady_window(w).steady) << check_steady_window(w).reason;
}

TEST(SteadyWindow, AnImbalanceTheMomentumFluctuationExplainsPasses) {
  // A short window (T = 1) of a flow whose momentum wanders by 1 in units of P W = 40: the walls
  // may differ by up to z sqrt(2) σ(P_x) / (T P W) ≈ 0.08 without any acceleration.
  Flow flow;
  for (double& v : flow.mu_top) v += 0.05;
  SteadyWindow w = flow.window();
  w.duration = 1;
  EXPECT_TRUE(check_steady_window(w).steady) << check_steady_window(w).reason;
}

TEST(SteadyWindow, AGapThatCompactsByMoreThanHalfItsSpreadFails) {
  // (an effect of 0.01 in μ takes the walls out of this test)
  Flow flow;
  flow.H = with_drift(flow.H, -0.15);  // 3 δH over the window
  SteadyWindow w = flow.window();
  w.wall_effect = 0.01;
  const SteadyVerdict v = check_steady_window(w);
  EXPECT_FALSE(v.steady);
  EXPECT_NE(v.reason.find("H drifts"), std::string::npos) << v.reason;
  // A drift well within δH is no compaction that matters.
  Flow small;
  small.H = with_drift(small.H, -0.005);
  SteadyWindow within = small.window();
  within.wall_effect = 0.01;
  EXPECT_TRUE(check_steady_window(within).steady) << check_steady_window(within).reason;
}

TEST(SteadyWindow, TooFewSamplesAreNeverSteady) {
  const std::vector<double> x = {1, 1, 1};
  EXPECT_FALSE(check_steady_window({x, x, x, x, 1, 1, 0}).steady);
}

}  // namespace
}  // namespace granular::engine::statistics
