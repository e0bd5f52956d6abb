// The two power-law families recover known parameters from noisy synthetic data, within ~3
// standard errors, and the standard errors are honest: over 200 replicas the pulls
// (fit − truth)/error have a standard deviation near 1.
#include <gtest/gtest.h>

#include "analysis/power_laws.hpp"
#include "tests/analysis/synthetic_runs.hpp"

namespace granular::analysis {
namespace {

using testing::logspace;
using testing::expect_honest_pulls;

// μ(I) = μc + a·I^α for frictionless grains (paper: α ≈ 0.5), 1 % of μ as error.
std::vector<Observation> noisy_mu(std::mt19937_64& rng, double mu_c, double a, double alpha, int group = 0) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Observation> points;
  for (double I : logspace(1e-4, 1e-1, 10)) {
    const double mu = mu_c + a * std::pow(I, alpha);
    const double sigma = 0.01 * mu;
    points.push_back({I, mu + sigma * unit(rng), sigma, group});
  }
  return points;
}

TEST(AnalysisOffsetPowerLaw, RecoversMuOfIWithinThreeErrors) {
  std::mt19937_64 rng(12345);
  const OffsetPowerLawFit fit = fit_offset_power_law(noisy_mu(rng, 0.1, 0.5, 0.5));
  ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
  EXPECT_EQ(fit.fit.n_points, 10);
  EXPECT_EQ(fit.fit.dof, 7);
  EXPECT_NEAR(fit.offsets[0].value, 0.1, 3 * fit.offsets[0].error);
  EXPECT_NEAR(fit.amplitude.value, 0.5, 3 * fit.amplitude.error);
  EXPECT_NEAR(fit.exponent.value, 0.5, 3 * fit.exponent.error);
  EXPECT_GT(fit.exponent.error, 0);
  EXPECT_LT(fit.exponent.error, 0.2);
}

TEST(AnalysisPullsSlow, OffsetPowerLawErrorsAreHonestOverReplicas) {
  std::mt19937_64 rng(777);
  std::vector<double> pull_c, pull_a, pull_alpha;
  for (int replica = 0; replica < 200; ++replica) {
    const OffsetPowerLawFit fit = fit_offset_power_law(noisy_mu(rng, 0.28, 0.7, 1.0));
    ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
    pull_c.push_back((fit.offsets[0].value - 0.28) / fit.offsets[0].error);
    pull_a.push_back((fit.amplitude.value - 0.7) / fit.amplitude.error);
    pull_alpha.push_back((fit.exponent.value - 1.0) / fit.exponent.error);
  }
  expect_honest_pulls(pull_c, "mu_c");
  expect_honest_pulls(pull_a, "a");
  expect_honest_pulls(pull_alpha, "alpha");
}

TEST(AnalysisOffsetPowerLaw, CollapseFitsOneOffsetPerGroupAndSharedShape) {
  // μc(S) rises at small S (paper Fig. 1b) while a and α are shared: the collapse.
  std::mt19937_64 rng(4242);
  const std::vector<double> mu_c = {0.12, 0.105, 0.1};
  std::vector<Observation> points;
  for (int g = 0; g < 3; ++g) {
    for (const Observation& p : noisy_mu(rng, mu_c[g], 0.5, 0.5, g)) points.push_back(p);
  }
  const OffsetPowerLawFit fit = fit_offset_power_law(points, 3);
  ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
  ASSERT_EQ(fit.offsets.size(), 3u);
  for (int g = 0; g < 3; ++g) EXPECT_NEAR(fit.offsets[g].value, mu_c[g], 3 * fit.offsets[g].error);
  EXPECT_NEAR(fit.exponent.value, 0.5, 3 * fit.exponent.error);
  EXPECT_EQ(fit.fit.dof, 30 - 5);
  // A single-offset fit of the same data is a poor model: its χ²/dof is much larger.
  std::vector<Observation> merged = points;
  for (Observation& p : merged) p.group = 0;
  EXPECT_GT(fit_offset_power_law(merged).fit.chi2_per_dof, 5 * fit.fit.chi2_per_dof);
}

TEST(AnalysisOffsetPowerLaw, NegativeAmplitudeForPackingFraction) {
  // φ = φc − b·I^β (paper Fig. 2: β ≈ 0.6 frictionless), fitted as offset + amplitude·I^β.
  std::mt19937_64 rng(99);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Observation> points;
  for (double I : logspace(1e-4, 1e-1, 9)) {
    const double sigma = 5e-4;
    points.push_back({I, 0.84 - 0.3 * std::pow(I, 0.6) + sigma * unit(rng), sigma});
  }
  const OffsetPowerLawFit fit = fit_offset_power_law(points);
  ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
  EXPECT_NEAR(fit.offsets[0].value, 0.84, 3 * fit.offsets[0].error);
  EXPECT_NEAR(-fit.amplitude.value, 0.3, 3 * fit.amplitude.error);
  EXPECT_NEAR(fit.exponent.value, 0.6, 3 * fit.exponent.error);
}

TEST(AnalysisPullsSlow, PowerLawErrorsAreHonestOverReplicas) {
  // δE_k = c·I^p with the paper's p = 1 and 5 % errors.
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<double> pull_c, pull_p;
  for (int replica = 0; replica < 200; ++replica) {
    std::vector<Observation> points;
    for (double I : logspace(1e-5, 1e-1, 9)) {
      const double dEk = 0.8 * I;
      points.push_back({I, dEk * (1 + 0.05 * unit(rng)), 0.05 * dEk});
    }
    const PowerLawFit fit = fit_power_law(points);
    ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
    pull_c.push_back((fit.prefactor.value - 0.8) / fit.prefactor.error);
    pull_p.push_back((fit.exponent.value - 1.0) / fit.exponent.error);
  }
  expect_honest_pulls(pull_c, "prefactor of dEk(I)");
  expect_honest_pulls(pull_p, "exponent of dEk(I)");
}

TEST(AnalysisPullsSlow, UnderestimatedErrorsAreWidenedByReducedChiSquare) {
  // The runs claim errors 5x too small: χ²/dof ≈ 25, the covariance is scaled by it, and the
  // pulls of the exponent stay honest (Student-t with 10 dof: std ≈ 1.1).
  std::mt19937_64 rng(31);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<double> pulls;
  double mean_chi2_per_dof = 0;
  for (int replica = 0; replica < 200; ++replica) {
    std::vector<Observation> points;
    for (double I : logspace(1e-5, 1e-1, 12)) {
      const double dEk = 0.8 * I;
      points.push_back({I, dEk * (1 + 0.05 * unit(rng)), 0.01 * dEk});
    }
    const PowerLawFit fit = fit_power_law(points);
    ASSERT_FALSE(fit.fit.insufficient_data);
    EXPECT_DOUBLE_EQ(fit.fit.error_scale, std::max(1.0, fit.fit.chi2_per_dof));
    mean_chi2_per_dof += fit.fit.chi2_per_dof / 200;
    pulls.push_back((fit.exponent.value - 1.0) / fit.exponent.error);
  }
  EXPECT_NEAR(mean_chi2_per_dof, 25, 5);
  expect_honest_pulls(pulls, "exponent with errors 5x too small, rescaled");
}

}  // namespace
}  // namespace granular::analysis
