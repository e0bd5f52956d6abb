// The end-of-transient tests on constructed series: a stationary window passes, walls that carry
// different stresses or a drifting gap, φ, slip or I each fail, and the reason names the test.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

#include "engine/statistics/block_average.hpp"
#include "engine/statistics/steady_state.hpp"

namespace granular::engine::statistics {
namespace {

// x_t = mean + drift·t/n + white noise of amplitude sigma.
std::vector<double> series(std::size_t n, double mean, double sigma, double drift,
                           std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(n);
  for (std::size_t t = 0; t < n; ++t)
    x[t] = mean + drift * static_cast<double>(t) / static_cast<double>(n) + sigma * noise(rng);
  return x;
}

// A window of 200 samples of a steady flow: μ 0.35 ± 0.05 at both walls, H 50 ± 0.05, φ 0.8,
// slips 0.02, I 0.1 ± 0.005.
struct Flow {
  std::vector<double> mu_top = series(200, 0.35, 0.05, 0, 1),
                      mu_bot = series(200, 0.35, 0.05, 0, 2);
  std::vector<double> H = series(200, 50, 0.05, 0, 3), phi = series(200, 0.8, 0.002, 0, 4);
  std::vector<double> slip_top = series(200, 0.02, 0.01, 0, 5),
                      slip_bottom = series(200, 0.02, 0.01, 0, 6);
  std::vector<double> I = series(200, 0.1, 0.005, 0, 7);
  std::vector<double> momentum = series(200, 5000, 1, 0, 8);
  TransientWindow window() const {
    return {mu_top, mu_bot, H, phi, slip_top, slip_bottom, I, momentum, 20, 40};
  }
};

TEST(SteadyState, StationaryFlowIsSteady) {
  const Flow flow;
  const SteadyVerdict v = check_steady_state(flow.window());
  EXPECT_TRUE(v.steady) << v.reason;
}

TEST(SteadyState, WallsCarryingDifferentStressesAreNotSteady) {
  Flow flow;
  // The unsettled run: μ_top 0.5, μ_bot 0.28 (an accelerating flow).
  flow.mu_top = series(200, 0.50, 0.05, 0, 1);
  flow.mu_bot = series(200, 0.28, 0.05, 0, 2);
  const SteadyVerdict v = check_steady_state(flow.window());
  EXPECT_FALSE(v.steady);
  EXPECT_NE(v.reason.find("walls disagree"), std::string::npos) << v.reason;
}

TEST(SteadyState, AnImbalanceWithinTheMomentumFluctuationsIsSteady) {
  // The walls differ by 0.2 (many block errors), but over T = 10 the grains' momentum wanders by
  // σ = 200: ΔP/(T P W) up to 2 sqrt(2) 200 / (10 · 40) = 1.4, so no acceleration is proven.
  Flow flow;
  flow.mu_top = series(200, 0.45, 0.01, 0, 1);
  flow.mu_bot = series(200, 0.25, 0.01, 0, 2);
  flow.momentum = series(200, 5000, 200, 0, 8);
  TransientWindow w = flow.window();
  w.duration = 10;
  EXPECT_TRUE(check_steady_state(w).steady);
  w.momentum =
      std::span<const double>(flow.H);  // σ 0.05: the same imbalance is now an acceleration
  EXPECT_FALSE(check_steady_state(w).steady);
  // A momentum that trends (the flow accelerating) widens nothing: its spread about the trend is
  // small.
  const std::vector<double> accelerating = series(200, 5000, 1, 800, 9);
  w.momentum = accelerating;
  EXPECT_FALSE(check_steady_state(w).steady);
}

TEST(SteadyState, ASmallSystematicWallDifferenceBelowTheToleranceIsSteady) {
  Flow flow;
  // 0.01 apart with errors of 0.0005: many σ but below kWallBalanceTolerance.
  flow.mu_top = series(200, 0.355, 0.005, 0, 1);
  flow.mu_bot = series(200, 0.345, 0.005, 0, 2);
  EXPECT_TRUE(check_steady_state(flow.window()).steady);
}

TEST(SteadyState, EachDriftIsCaughtAndNamed) {
  struct Case {
    const char* name;
    std::vector<double> Flow::*member;
    std::vector<double> drifting;
  };
  const Case cases[] = {
      {"H", &Flow::H, series(200, 50, 0.05, 0.5, 3)},  // the cell still dilating by 1 %
      {"phi", &Flow::phi, series(200, 0.8, 0.002, -0.01, 4)},
      {"slip_top", &Flow::slip_top, series(200, 0.02, 0.01, 0.1, 5)},
      {"slip_bottom", &Flow::slip_bottom, series(200, 0.02, 0.01, 0.1, 6)},
      {"I", &Flow::I, series(200, 0.1, 0.005, 0.01, 7)},
  };
  for (const Case& c : cases) {
    Flow flow;
    flow.*c.member = c.drifting;
    const SteadyVerdict v = check_steady_state(flow.window());
    EXPECT_FALSE(v.steady) << c.name;
    EXPECT_EQ(v.reason.rfind(std::string(c.name) + " drifts", 0), 0u) << c.name << ": " << v.reason;
  }
}

TEST(SteadyState, TooFewSamplesAreNeverSteady) {
  const Flow flow;
  auto first = [](const std::vector<double>& v) { return std::span<const double>(v).first(5); };
  const SteadyVerdict v = check_steady_state(
      {first(flow.mu_top), first(flow.mu_bot), first(flow.H), first(flow.phi), first(flow.slip_top),
       first(flow.slip_bottom), first(flow.I), first(flow.momentum), 0.5, 40});
  EXPECT_FALSE(v.steady);
  EXPECT_NE(v.reason.find("only 5 samples"), std::string::npos) << v.reason;
}

// The rate check corrects V only for an offset that is both beyond the 2 % tolerance and 3 of
// its errors: the paper scene at I = 0.003 (docs/results/steady_state.md, section 6) had a 2-strain
// window with a 9 % error of I, in which a 2 % test alone chases noise.
TEST(RateOffTarget, AnOffsetCountsOnlyBeyondTheToleranceAndThreeOfItsErrors) {
  const double target = 0.003;
  // 20 % low: off when the error is 5 % (4 sigma), not when it is 9 % (2.2 sigma)
  EXPECT_TRUE(rate_off_target({0.0024, 0.05 * 0.003}, target, 0.02, 3));
  EXPECT_FALSE(rate_off_target({0.0024, 0.09 * 0.003}, target, 0.02, 3));
  // 1.5 % off with a tiny error: within the tolerance
  EXPECT_FALSE(rate_off_target({0.003045, 1e-7}, target, 0.02, 3));
  EXPECT_TRUE(rate_off_target({0.00307, 1e-7}, target, 0.02, 3));  // 2.3 %
  // high as well as low; no error yet is never off
  EXPECT_TRUE(rate_off_target({0.0036, 0.0001}, target, 0.02, 3));
  EXPECT_FALSE(rate_off_target({0.0036, std::numeric_limits<double>::quiet_NaN()}, target, 0.02, 3));
}

// A series 20 % below the target whose noise gives a 200-sample (2-strain) window the 9 % error
// the paper scene's had at I = 0.003 (white noise of 1.27 I per sample standing for the run's
// correlated noise): the window cannot call it off; 2000 samples (20 strain) can.
TEST(RateOffTarget, AWindowTooShortToKnowIIsNotOffAndALongerOneIs) {
  const double target = 0.003;
  const auto short_window = series(200, 0.0024, 1.27 * target, 0, 7);
  const auto long_window = series(2000, 0.0024, 1.27 * target, 0, 7);
  const Estimate short_estimate = block_average(short_window), long_estimate = block_average(long_window);
  EXPECT_GT(short_estimate.error / target, 0.07) << short_estimate.error;
  EXPECT_FALSE(rate_off_target(short_estimate, target, 0.02, 3));
  EXPECT_TRUE(rate_off_target(long_estimate, target, 0.02, 3));
}

}  // namespace
}  // namespace granular::engine::statistics
