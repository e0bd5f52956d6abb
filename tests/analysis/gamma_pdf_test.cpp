// The appendix's fit f(x) = A·exp(−Bx²)/(1 + C·x^{a/b})^b, x = ln(|Γ̇ − γ̇|/γ̇), recovers the
// parameters of a synthetic histogram on logarithmic bins with 3 % noise per bin.
#include <gtest/gtest.h>

#include "engine/measure/local_shear_rate.hpp"
#include "analysis/gamma_pdf_fit.hpp"
#include "tests/analysis/synthetic_runs.hpp"

namespace granular::analysis {
namespace {

using testing::logspace;
using testing::expect_honest_pulls;

// Density of r = |Γ̇ − γ̇|/γ̇ on 40 log bins over r ∈ [1e-3, 1e3], each multiplied by (1 + noise·N(0,1)).
engine::GammaHistogram synthetic_histogram(const GammaPdfParameters& truth, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  engine::GammaHistogram h;
  h.edges = logspace(1e-3, 1e3, 41);
  for (std::size_t k = 0; k + 1 < h.edges.size(); ++k) {
    const double x = 0.5 * (std::log(h.edges[k]) + std::log(h.edges[k + 1]));
    h.density.push_back(gamma_pdf_model(truth, x) * std::exp(noise * unit(rng)));
  }
  return h;
}

const GammaPdfParameters kTailed{0.4, 0.05, 0.5, 3.0, 1.5};

TEST(AnalysisGammaPdf, RecoversTailedDistributionWithinThreeErrors) {
  std::mt19937_64 rng(5);
  const GammaPdfFit fit = fit_gamma_pdf(synthetic_histogram(kTailed, 0.03, rng));
  ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
  ASSERT_TRUE(fit.tail_constrained) << fit.note;
  EXPECT_EQ(fit.fit.n_points, 40);
  EXPECT_EQ(fit.fit.dof, 35);
  EXPECT_FALSE(fit.fit.weighted);
  // Residual scatter in ln f is the 3 % noise: χ²/dof is its variance.
  EXPECT_NEAR(std::sqrt(fit.fit.chi2_per_dof), 0.03, 0.01);
  EXPECT_NEAR(fit.A.value, kTailed.A, 3 * fit.A.error);
  EXPECT_NEAR(fit.B.value, kTailed.B, 3 * fit.B.error);
  EXPECT_NEAR(fit.C.value, kTailed.C, 3 * fit.C.error);
  EXPECT_NEAR(fit.a.value, kTailed.a, 3 * fit.a.error);
  EXPECT_NEAR(fit.b.value, kTailed.b, 3 * fit.b.error);
  const GammaPdfParameters fitted{fit.A.value, fit.B.value, fit.C.value, fit.a.value, fit.b.value};
  for (double x : {-5.0, -1.0, 0.0, 0.5, 2.0, 6.0}) {
    EXPECT_NEAR(std::log(gamma_pdf_model(fitted, x)), std::log(gamma_pdf_model(kTailed, x)), 0.05) << "x = " << x;
  }
}

TEST(AnalysisPullsSlow, GammaPdfAmplitudeAndWidthErrorsAreHonest) {
  std::mt19937_64 rng(11);
  std::vector<double> pull_A, pull_B;
  for (int replica = 0; replica < 60; ++replica) {
    const GammaPdfFit fit = fit_gamma_pdf(synthetic_histogram(kTailed, 0.03, rng));
    ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
    pull_A.push_back((fit.A.value - kTailed.A) / fit.A.error);
    pull_B.push_back((fit.B.value - kTailed.B) / fit.B.error);
  }
  expect_honest_pulls(pull_A, "A of the Gamma-dot p.d.f.");
  expect_honest_pulls(pull_B, "B of the Gamma-dot p.d.f.");
}

TEST(AnalysisGammaPdf, PureGaussianGivesItsWidth) {
  // Large I: a narrow Gaussian in x, no tail (C = 0).
  std::mt19937_64 rng(3);
  const GammaPdfParameters gaussian{0.8, 0.3, 0.0, 2.0, 1.0};
  const GammaPdfFit fit = fit_gamma_pdf(synthetic_histogram(gaussian, 0.03, rng));
  ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
  EXPECT_NEAR(fit.A.value, 0.8, 3 * fit.A.error);
  EXPECT_NEAR(fit.B.value, 0.3, std::max(3 * fit.B.error, 0.02));
  if (fit.tail_constrained) {
    EXPECT_LT(fit.C.value, 3 * fit.C.error + 0.05);
  }
}

TEST(AnalysisGammaPdf, EmptyOrDegenerateHistogramIsFlagged) {
  engine::GammaHistogram empty;
  EXPECT_TRUE(fit_gamma_pdf(empty).fit.insufficient_data);

  engine::GammaHistogram zeros{{0.1, 1.0, 10.0, 100.0}, {0.0, 0.0, 0.0}};
  const GammaPdfFit z = fit_gamma_pdf(zeros);
  EXPECT_TRUE(z.fit.insufficient_data);
  EXPECT_EQ(z.fit.n_excluded, 3);

  const double nan = std::nan("");
  engine::GammaHistogram broken{{0.0, nan, 1.0, 2.0}, {nan, 1.0, 2.0}};
  const GammaPdfFit b = fit_gamma_pdf(broken);
  EXPECT_TRUE(b.fit.insufficient_data);
  EXPECT_TRUE(std::isfinite(b.A.value) && std::isfinite(b.A.error));
}

// ---- Tail weight: "algebraic tails present" ----

// Γ̇/γ̇ sampled like a run: Gaussian 1 + σz, and with probability w an algebraic excursion
// 1 ± r₀/U (U uniform), whose |Γ̇ − γ̇|/γ̇ has the p.d.f. r₀/r² beyond r₀. Histogrammed by the
// engine's own accumulator.
engine::GammaHistogram sampled(double sigma, double w, int n, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> rates;
  for (int i = 0; i < n; ++i) {
    const double sign = uniform(rng) < 0.5 ? -1.0 : 1.0;
    rates.push_back(uniform(rng) < w ? 1 + sign * sigma / (1 - uniform(rng)) : 1 + sigma * unit(rng));
  }
  engine::measure::GammaAccumulator accumulator;
  engine::measure::accumulate(accumulator, rates, 1.0);
  return engine::measure::histogram(accumulator);
}

TEST(AnalysisTailWeight, GaussianHasAGaussiansWeight) {
  std::mt19937_64 rng(3);
  const TailWeight t = tail_weight(sampled(0.5, 0.0, 200000, rng));
  ASSERT_TRUE(t.measured) << t.reason;
  EXPECT_NEAR(t.sigma_core, 0.5, 0.02);
  // W/W_G ≈ 1: ln(W/W_G) − ln 2 ≈ −0.69, and the criterion says no tails.
  EXPECT_NEAR(t.log_excess, -std::log(2.0), 0.3);
  EXPECT_LT(t.log_excess, 0);
}

TEST(AnalysisTailWeight, AlgebraicTailsAreToldApartFromAGaussian) {
  std::mt19937_64 rng(4);
  const TailWeight gaussian = tail_weight(sampled(0.5, 0.0, 200000, rng));
  const TailWeight tailed = tail_weight(sampled(0.5, 0.03, 200000, rng));
  ASSERT_TRUE(tailed.measured) << tailed.reason;
  // 3 % of r₀/r² tails beyond r_t ≈ 3σ weigh 1 %, several times a Gaussian's ≈ 0.2 %.
  EXPECT_GT(tailed.log_excess, 0);
  ASSERT_TRUE(std::isfinite(tailed.log_excess_error));
  // A Gaussian's tail fills fewer than 3 bins beyond r_t, so its weight has no scatter error.
  EXPECT_TRUE(std::isnan(gaussian.log_excess_error));
  EXPECT_GT(tailed.log_excess - gaussian.log_excess, 3 * tailed.log_excess_error);
  EXPECT_NEAR(tailed.weight, 0.97 * std::erfc(tailed.threshold / (0.5 * std::sqrt(2.0))) + 0.03 * 0.5 / tailed.threshold,
              3 * tailed.weight_error + 1e-3);
}

TEST(AnalysisTailWeight, WeightOfAnExactTailAndItsErrorUnderNoise) {
  // The exact p.d.f. gives the weight of its tail; 5 % noise per bin moves it within its error.
  std::mt19937_64 rng(6);
  const TailWeight exact = tail_weight(testing::gaussian_with_tails<engine::GammaHistogram>(0.5, 0.03, 0.5, 0.0, rng));
  ASSERT_TRUE(exact.measured) << exact.reason;
  EXPECT_NEAR(exact.weight, 0.97 * std::erfc(exact.threshold / (0.5 * std::sqrt(2.0))) + 0.03 * 0.5 / exact.threshold,
              3e-4);
  const TailWeight noisy = tail_weight(testing::gaussian_with_tails<engine::GammaHistogram>(0.5, 0.03, 0.5, 0.05, rng));
  EXPECT_NEAR(noisy.weight, exact.weight, 3 * noisy.weight_error);
  EXPECT_GT(noisy.log_excess, 3 * noisy.log_excess_error);
}

TEST(AnalysisTailWeight, EmptyHistogramIsNotMeasured) {
  EXPECT_FALSE(tail_weight(engine::GammaHistogram{}).measured);
}

}  // namespace
}  // namespace granular::analysis
