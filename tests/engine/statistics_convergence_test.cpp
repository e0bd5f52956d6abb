// The stopping rule on constructed μ series.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/statistics/block_average.hpp"
#include "engine/statistics/convergence.hpp"

namespace granular::engine::statistics {
namespace {

// μ_t = mean + drift·t/n + AR(1) noise of amplitude sigma and coefficient phi.
std::vector<double> mu_series(std::size_t n, double mean, double sigma, double phi, double drift,
                              std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> mu(n);
  double value = 0;
  for (std::size_t t = 0; t < n; ++t) {
    value = phi * value + std::sqrt(1 - phi * phi) * noise(rng);
    mu[t] = mean + drift * static_cast<double>(t) / static_cast<double>(n) + sigma * value;
  }
  return mu;
}

ConvergenceParameters policy(double rel_tol) {
  ConvergenceParameters p;
  p.min_strain = 5;
  p.rel_tol = rel_tol;
  return p;
}

TEST(Convergence, StoppingStatisticsAreBitsOfTheRulesTableAndZeroIsAll) {
  EXPECT_EQ(kStoppingStatistics[0].name, "mu");  // μ first: its figures are the progress
  for (std::size_t k = 0; k < kStoppingStatistics.size(); ++k) EXPECT_TRUE(stops_on(0, k));
  EXPECT_TRUE(stops_on(1, 0));
  for (std::size_t k = 1; k < kStoppingStatistics.size(); ++k) EXPECT_FALSE(stops_on(1, k));
  EXPECT_TRUE(stops_on(4 | 64, 2));  // φ
  EXPECT_TRUE(stops_on(4 | 64, 6));  // δE_k
  EXPECT_FALSE(stops_on(4 | 64, 1));
}

TEST(Convergence, StationarySeriesConverges) {
  // 1000 samples, σ = 0.05, correlation time ~ 2 samples: error ≈ 0.05·√(3/1000) = 0.0027, 0.5 %
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto mu = mu_series(1000, 0.5, 0.05, 0.5, 0.0, seed);
    const ConvergenceVerdict v = check_convergence(mu, 10.0, policy(0.01));
    EXPECT_TRUE(v.converged) << v.reason;
    EXPECT_LT(v.relative_error, 0.01);
    EXPECT_GT(v.independent_samples, kMinIndependentSamples);
  }
}

TEST(Convergence, DriftingHalvesAreRefusedEvenWithASmallError) {
  // The mean creeps by 0.05 over the window: halves differ by 0.025, ~ 10 combined errors.
  const auto mu = mu_series(2000, 0.5, 0.02, 0.5, 0.05, 2);
  const ConvergenceVerdict v = check_convergence(mu, 20.0, policy(0.01));
  EXPECT_FALSE(v.converged);
  EXPECT_LT(v.relative_error, 0.01);
  EXPECT_NE(v.reason.find("halves disagree"), std::string::npos) << v.reason;
}

TEST(Convergence, TooShortAStrainIsRefused) {
  const auto mu = mu_series(1000, 0.5, 0.05, 0.5, 0.0, 3);
  const ConvergenceVerdict v = check_convergence(mu, 4.9, policy(0.01));
  EXPECT_FALSE(v.converged);
  EXPECT_NE(v.reason.find("min_strain"), std::string::npos) << v.reason;
  EXPECT_LT(v.relative_error, 0.01) << "the error is still reported for progress";
}

TEST(Convergence, ZeroToleranceNeverConverges) {
  const auto mu = mu_series(4000, 0.5, 0.01, 0.0, 0.0, 4);
  const ConvergenceVerdict v = check_convergence(mu, 100.0, policy(0.0));
  EXPECT_FALSE(v.converged);
  EXPECT_NE(v.reason.find("rel_tol 0"), std::string::npos) << v.reason;
}

TEST(Convergence, NoisySeriesAboveToleranceIsRefused) {
  const auto mu = mu_series(200, 0.5, 0.2, 0.5, 0.0, 5);  // error ≈ 0.2·√(3/200)/0.5 ≈ 5 %
  const ConvergenceVerdict v = check_convergence(mu, 10.0, policy(0.01));
  EXPECT_FALSE(v.converged);
  EXPECT_GT(v.relative_error, 0.01);
  EXPECT_NE(v.reason.find("rel_tol"), std::string::npos) << v.reason;
}

TEST(Convergence, FewIndependentSamplesAreRefusedEvenWhenTheErrorLooksSmall) {
  // Correlation time ~ 1000 samples in a window of 300: the series is worth a couple of samples.
  const auto mu = mu_series(300, 10.0, 0.05, 0.999, 0.0, 6);
  const ConvergenceVerdict v = check_convergence(mu, 10.0, policy(0.05));
  EXPECT_FALSE(v.converged);
  EXPECT_LT(v.independent_samples, kMinIndependentSamples);
  EXPECT_NE(v.reason.find("independent"), std::string::npos) << v.reason;
}

// The sign rule (sign_stop): a mean k errors from zero, for k across the clearance. With white
// noise of σ over n samples, e(x̄) ≈ σ/√n, so a mean of k σ/√n sits about k errors from 0.
TEST(Convergence, TheSignSettlesAtThreeErrorsFromZeroNotBefore) {
  const std::size_t n = 400;
  const double sigma = 0.02, error = sigma / std::sqrt(static_cast<double>(n));
  int settled_at_5 = 0, settled_at_1 = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto at_1 = mu_series(n, 1 * error, sigma, 0.0, 0.0, seed);
    const auto at_5 = mu_series(n, -5 * error, sigma, 0.0, 0.0, seed + 100);
    const ConvergenceVerdict one = check_sign("dZ_bulk", at_1, 10.0, policy(0.01));
    const ConvergenceVerdict five = check_sign("dZ_bulk", at_5, 10.0, policy(0.01));
    settled_at_1 += one.converged;
    settled_at_5 += five.converged;
    if (one.converged) {  // only a sampled mean that strayed past 3 errors
      EXPECT_NE(one.reason.find("sign settled"), std::string::npos) << one.reason;
    } else {
      EXPECT_NE(one.reason.find("sign unsettled"), std::string::npos) << one.reason;
    }
  }
  // A mean 1 error from 0 reads 3 errors off with probability 2.3 %; one 5 off reads below 3
  // with probability 2.3 %.
  EXPECT_LE(settled_at_1, 2);
  EXPECT_GE(settled_at_5, 18);
  // Exactly at the clearance: a series whose sampled mean is 2.9 and 3.1 errors off.
  std::vector<double> samples = mu_series(n, 0.0, sigma, 0.0, 0.0, 7);
  const Estimate base = block_average(samples);
  for (const double k : {2.9, 3.1}) {
    std::vector<double> shifted = samples;
    for (double& x : shifted) x += k * base.error - base.mean;
    EXPECT_EQ(check_sign("dZ_bulk", shifted, 10.0, policy(0.01)).converged, k > 3) << k;
  }
}

TEST(Convergence, TheSignWaitsForMinStrainIndependentSamplesAndAgreeingHalves) {
  const auto clear = mu_series(400, 0.05, 0.02, 0.0, 0.0, 8);  // 50 errors from 0
  EXPECT_TRUE(check_sign("dZ_bulk", clear, 10.0, policy(0.01)).converged);
  const ConvergenceVerdict short_strain = check_sign("dZ_bulk", clear, 4.9, policy(0.01));
  EXPECT_FALSE(short_strain.converged);
  EXPECT_NE(short_strain.reason.find("min_strain"), std::string::npos) << short_strain.reason;
  // rel_tol 0 runs to max_strain on the stopping rule; the sign rule does not read rel_tol.
  EXPECT_TRUE(check_sign("dZ_bulk", clear, 10.0, policy(0.0)).converged);
  const auto correlated = mu_series(300, 10.0, 0.05, 0.999, 0.0, 6);
  const ConvergenceVerdict few = check_sign("dZ_bulk", correlated, 10.0, policy(0.01));
  EXPECT_FALSE(few.converged);
  EXPECT_NE(few.reason.find("independent"), std::string::npos) << few.reason;
  const auto drifting = mu_series(2000, 0.5, 0.02, 0.5, 0.05, 2);
  const ConvergenceVerdict drift = check_sign("dZ_bulk", drifting, 20.0, policy(0.01));
  EXPECT_FALSE(drift.converged);
  EXPECT_NE(drift.reason.find("halves disagree"), std::string::npos) << drift.reason;
}

}  // namespace
}  // namespace granular::engine::statistics
