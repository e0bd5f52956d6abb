// Crossovers: the sign change of a monotone noisy g(I) is located by interpolation in ln I with an
// honest error, and the line I*(S) = K·S^−β is recovered with its exponent.
#include <gtest/gtest.h>

#include "sweeps/analysis/crossovers.hpp"
#include "tests/sweeps/analysis_synthetic.hpp"

namespace granular::analysis {
namespace {

using testing::logspace;
using testing::expect_honest_pulls;

// g = slope·ln(I/I*) + noise: linear in ln I, so interpolation between neighbours is unbiased
// and only the noise moves the crossing.
std::vector<CrossingSample> linear_in_log_I(double I_star, double slope, double noise, std::mt19937_64& rng,
                                            bool store_errors = true) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<CrossingSample> samples;
  for (double I : logspace(1e-7, 1e-1, 13)) {
    samples.push_back({I, slope * std::log(I / I_star) + noise * unit(rng), store_errors ? noise : 0.0});
  }
  return samples;
}

// The paper's isostatic line: I* ∝ S^−1.7.
double isostatic_I(double S) { return 0.5 * std::pow(S, -1.7); }
const std::vector<double> kS = {20, 50, 100, 200, 500, 1000};

TEST(AnalysisPullsSlow, CrossingErrorIsHonestOverReplicas) {
  std::mt19937_64 rng(8);
  std::vector<double> pulls;
  for (int replica = 0; replica < 200; ++replica) {
    const double I_star = 3e-4;
    const CrossingSearch search = locate_crossing(100, linear_in_log_I(I_star, 0.3, 0.05, rng));
    ASSERT_TRUE(search.found) << search.reason;
    EXPECT_FALSE(search.point.error_from_bracket);
    EXPECT_LE(search.point.I_below, search.point.I);
    EXPECT_GE(search.point.I_above, search.point.I);
    pulls.push_back((search.point.I - I_star) / search.point.I_error);
  }
  expect_honest_pulls(pulls, "I* at one S");
}

TEST(AnalysisPullsSlow, CrossingCommonOffsetErrorIsPropagated) {
  // μ − 2μc with a fitted μc whose error is shared by all runs of the S.
  std::mt19937_64 rng(21);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<double> pulls;
  const double mu_c = 0.1, sigma_mu_c = 0.004, sigma_mu = 0.001;
  for (int replica = 0; replica < 200; ++replica) {
    const double mu_c_fitted = mu_c + sigma_mu_c * unit(rng);
    std::vector<CrossingSample> g;
    for (double I : logspace(1e-4, 1.0, 13)) {
      const double mu = mu_c + 0.5 * std::sqrt(I) + sigma_mu * unit(rng);
      g.push_back({I, mu - 2 * mu_c_fitted, sigma_mu});
    }
    const CrossingSearch search = locate_crossing(100, g, 2 * sigma_mu_c);
    ASSERT_TRUE(search.found) << search.reason;
    // Truth of the interpolated crossing: 0.5·√I = μc, I* = 0.04, up to the interpolation bias of
    // a √I curve between runs 0.77 decades apart, below 2 % here.
    pulls.push_back((search.point.I - 0.04) / search.point.I_error);
  }
  expect_honest_pulls(pulls, "I* with a common offset error", 0.4);
}

TEST(AnalysisCrossover, WithoutStoredErrorsUsesTheBracket) {
  std::mt19937_64 rng(2);
  const CrossingSearch search = locate_crossing(100, linear_in_log_I(3e-4, 0.3, 0.0, rng, false));
  ASSERT_TRUE(search.found);
  EXPECT_TRUE(search.point.error_from_bracket);
  EXPECT_NEAR(search.point.I, 3e-4, 1e-9);
  // σ_lnI = ln(I_above/I_below)/√12
  EXPECT_NEAR(search.point.I_error / search.point.I,
              std::log(search.point.I_above / search.point.I_below) / std::sqrt(12.0), 1e-12);
}

TEST(AnalysisCrossover, NoSignChangeSaysWhere) {
  std::mt19937_64 rng(2);
  const CrossingSearch above = locate_crossing(100, linear_in_log_I(1e-9, 0.3, 0.0, rng));
  EXPECT_FALSE(above.found);
  EXPECT_NE(above.reason.find("above zero at every run"), std::string::npos) << above.reason;
  const CrossingSearch single = locate_crossing(100, {{1e-3, -1.0, 0.1}});
  EXPECT_FALSE(single.found);
  const CrossingSearch nan = locate_crossing(100, {{1e-3, std::nan(""), 0.1}, {1e-2, 1.0, 0.1}});
  EXPECT_FALSE(nan.found);
}

TEST(AnalysisPullsSlow, CrossoverLineExponentErrorIsHonest) {
  std::mt19937_64 rng(17);
  std::vector<double> pulls;
  for (int replica = 0; replica < 200; ++replica) {
    std::vector<CrossingSearch> searches;
    for (double S : kS) searches.push_back(locate_crossing(S, linear_in_log_I(isostatic_I(S), 0.3, 0.05, rng)));
    CrossoverLine line{"isostatic", "dZ = 0", "", {}, {}, {}, {}};
    fit_crossover_line(line, searches, kS);
    ASSERT_FALSE(line.fit.fit.insufficient_data) << line.fit.fit.reason;
    ASSERT_EQ(line.points.size(), kS.size());
    EXPECT_TRUE(line.missing.empty());
    pulls.push_back((line.beta.value - 1.7) / line.beta.error);
    if (replica == 0) {
      EXPECT_NEAR(line.beta.value, 1.7, 3 * line.beta.error);
      EXPECT_NEAR(line.fit.prefactor.value, 0.5, 3 * line.fit.prefactor.error);
    }
  }
  expect_honest_pulls(pulls, "beta of the line");
}

TEST(AnalysisCrossover, TwoCrossingsAreNotALine) {
  std::mt19937_64 rng(4);
  std::vector<CrossingSearch> searches;
  const std::vector<double> S = {100, 1000, 1e4};
  searches.push_back(locate_crossing(100, linear_in_log_I(isostatic_I(100), 0.3, 0.0, rng)));
  searches.push_back(locate_crossing(1000, linear_in_log_I(isostatic_I(1000), 0.3, 0.0, rng)));
  searches.push_back(locate_crossing(1e4, linear_in_log_I(1e-12, 0.3, 0.0, rng)));  // below the grid
  CrossoverLine line{"isostatic", "dZ = 0", "", {}, {}, {}, {}};
  fit_crossover_line(line, searches, S);
  EXPECT_EQ(line.points.size(), 2u);
  ASSERT_EQ(line.missing.size(), 1u);
  EXPECT_EQ(line.missing[0].S, 1e4);
  EXPECT_TRUE(line.fit.fit.insufficient_data);
  EXPECT_EQ(line.beta.value, 0);
  EXPECT_EQ(line.beta.error, 0);
}

}  // namespace
}  // namespace granular::analysis
