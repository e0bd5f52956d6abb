// The stopping rule on constructed μ series.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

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

}  // namespace
}  // namespace granular::engine::statistics
