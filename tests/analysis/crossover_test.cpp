// Crossovers: the sign change of a monotone noisy g(I) is located by interpolation in ln I with an
// honest error, and the line I*(S) = K·S^−β is recovered with its exponent.
#include <gtest/gtest.h>

#include "analysis/crossovers.hpp"
#include "tests/analysis/synthetic_runs.hpp"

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

TEST(AnalysisPullsSlow, CrossingErrorCarriesTheRunsOwnIErrors) {
  // Each run measures its I with a 5 % error, and g at its true I with a small one: the error of
  // ln I at the two bracketing runs, not g's, sets where g = 0 lies. Without it in I_error the
  // pulls' spread would be about 3.
  std::mt19937_64 rng(34);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double I_star = 3e-4, slope = 0.3, sigma_g = 0.005, epsilon = 0.05;
  std::vector<double> pulls;
  for (int replica = 0; replica < 200; ++replica) {
    std::vector<CrossingSample> samples;
    for (double I : logspace(1e-7, 1e-1, 13)) {
      const double measured = I * std::exp(epsilon * unit(rng));
      samples.push_back({measured, slope * std::log(I / I_star) + sigma_g * unit(rng), sigma_g,
                         epsilon * measured});
    }
    const CrossingSearch search = locate_crossing(100, samples);
    ASSERT_TRUE(search.found) << search.reason;
    pulls.push_back(std::log(search.point.I / I_star) / (search.point.I_error / search.point.I));
  }
  expect_honest_pulls(pulls, "I* with the runs' I errors");
}

// The isostatic line's shape near its zero (docs/perf/campaign_cost.md):
// δZ_bulk = A((I/I*)^0.47 − 1), convex in ln I, so the chord between two runs a factor 10 apart (a
// run between them left out, as localized runs are) has its zero below I*.
std::vector<CrossingSample> isostatic_shape(double I_star, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<CrossingSample> samples;
  for (double I : logspace(1e-7, 1e-1, 7))
    samples.push_back({I, 0.3 * (std::pow(I / I_star, 0.47) - 1) + noise * unit(rng),
                       std::max(noise, 1e-9)});  // an error, so that it is propagated
  return samples;
}

TEST(AnalysisCrossover, AStraightGHasNoInterpolationError) {
  std::mt19937_64 rng(5);
  const CrossingSearch search = locate_crossing(100, linear_in_log_I(3e-4, 0.3, 0.0, rng));
  ASSERT_TRUE(search.found);
  EXPECT_NEAR(search.point.interpolation_error, 0, 1e-9);
}

TEST(AnalysisCrossover, ABendingGCarriesTheInterpolationsErrorWhichCoversTheChordsBias) {
  // Noise-free, so the chord's bias is the whole error: the interpolation's error must cover it,
  // and not by more than a factor 3 (1.5-2.3 on this shape at brackets a factor 10 wide).
  std::mt19937_64 rng(6);
  for (double I_star : {2e-4, 5e-4, 3e-3}) {
    const CrossingSearch search = locate_crossing(100, isostatic_shape(I_star, 0.0, rng));
    ASSERT_TRUE(search.found);
    const double bias = std::abs(std::log(search.point.I / I_star));
    EXPECT_GT(bias, 0.05) << I_star;  // the chord is off: what the term is for
    EXPECT_GE(search.point.interpolation_error, bias) << I_star;
    EXPECT_LE(search.point.interpolation_error, 3 * bias) << I_star;
    EXPECT_NEAR(search.point.I_error / search.point.I, search.point.interpolation_error, 1e-9);
  }
}

TEST(AnalysisCrossover, ARunJustBeyondTheBracketDoesNotSetTheInterpolationsError) {
  // g straight through the bracket [1e-3, 1e-2]; a run 10 % beyond it, off the line by its noise,
  // would bend a parabola through the three by a lot: it is too close to measure a bend (its
  // Lagrange weight there is 5), so no side qualifies. A run a factor 4 beyond does.
  const CrossingSearch near = locate_crossing(100, {{1e-3, -0.1, 0.01}, {1e-2, 0.1, 0.01},
                                                    {1.1e-2, 0.13, 0.01}});
  ASSERT_TRUE(near.found);
  EXPECT_EQ(near.point.interpolation_error, 0);
  const CrossingSearch far = locate_crossing(100, {{1e-3, -0.1, 0.01}, {1e-2, 0.1, 0.01},
                                                   {1.1e-2, 0.13, 0.01}, {4e-2, 0.3, 0.01}});
  ASSERT_TRUE(far.found);
  EXPECT_GT(far.point.interpolation_error, 0);
}

TEST(AnalysisPullsSlow, ABendingGsCrossingIsCoveredByItsError) {
  // With noise as well, the located I* lies within 2 of its errors of the truth in at least 90 %
  // of replicas (a Gaussian's 2σ: 95 %); with the error of g and of I alone, in few of them.
  std::mt19937_64 rng(41);
  int covered = 0, covered_without = 0;
  const int replicas = 200;
  for (int replica = 0; replica < replicas; ++replica) {
    const CrossingSearch search = locate_crossing(100, isostatic_shape(3e-4, 0.005, rng));
    ASSERT_TRUE(search.found) << search.reason;
    const double miss = std::abs(std::log(search.point.I / 3e-4));
    const double sigma = search.point.I_error / search.point.I;
    const double interpolation = search.point.interpolation_error;
    covered += miss <= 2 * sigma;
    covered_without += miss <= 2 * std::sqrt(sigma * sigma - interpolation * interpolation);
  }
  std::cout << "within 2 errors: " << covered << " of " << replicas << " (" << covered_without
            << " without the interpolation's)\n";
  EXPECT_GE(covered, 0.9 * replicas);
  EXPECT_LT(covered_without, 0.5 * replicas);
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
    CrossoverLine line = named_line("isostatic", "dZ = 0", "");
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
  CrossoverLine line = named_line("isostatic", "dZ = 0", "");
  fit_crossover_line(line, searches, S);
  EXPECT_EQ(line.points.size(), 2u);
  ASSERT_EQ(line.missing.size(), 1u);
  EXPECT_EQ(line.missing[0].S, 1e4);
  EXPECT_TRUE(line.fit.fit.insufficient_data);
  EXPECT_EQ(line.beta.value, 0);
  EXPECT_EQ(line.beta.error, 0);
}

// ---- Contours over the whole (S, I) grid ----

using testing::grid_of;

const std::vector<double> kGridS = {10, 20, 50, 100, 200, 500, 1000};
const std::vector<double> kGridI = logspace(1e-7, 1e-1, 13);

// g linear in (ln S, ln I) vanishing on I = 0.5·S^−1.7: every edge interpolation is exact.
double steep_g(double S, double I) { return 0.3 * (std::log(I) - std::log(isostatic_I(S))); }

TEST(AnalysisContour, SteepLineIsAFunctionOfSWithItsExponent) {
  std::mt19937_64 rng(1);
  CrossoverLine line = named_line("isostatic", "dZ = 0", "");
  locate_contour(line, grid_of<GridSample>(kGridS, kGridI, steep_g, 0.0, rng));
  EXPECT_EQ(line.shape, "function of S") << line.not_found_reason;
  ASSERT_FALSE(line.fit.fit.insufficient_data) << line.fit.fit.reason;
  EXPECT_NEAR(line.beta.value, 1.7, 1e-9);
  EXPECT_TRUE(line.missing.empty());
  int along_S = 0;
  for (const CrossingPoint& p : line.points) {
    // Every point, along I or along S, lies on the line.
    EXPECT_NEAR(std::log(p.I), std::log(isostatic_I(p.S)), 1e-9) << p.S;
    along_S += p.along_S;
  }
  // The line falls 1.7 decades per decade of S, 3.4 rows of the grid: it passes between columns
  // across rows as well as crossing each column.
  EXPECT_GT(along_S, 0);
  EXPECT_EQ(line.points.size() - along_S, kGridS.size());
}

TEST(AnalysisContour, ACrossingAlongICarriesItsRunsOwnIErrors) {
  // g exact at both runs, each I measured to 5 %: g = 0 halfway in ln I, so
  // σ_lnI* = √(0.5²·0.05² + 0.5²·0.05²).
  CrossoverLine line;
  locate_contour(line, {{100, 1e-3, 0.1, 1e-9, 0, 5e-5}, {100, 1e-2, -0.1, 1e-9, 0, 5e-4}});
  ASSERT_EQ(line.points.size(), 1u);
  const CrossingPoint& p = line.points[0];
  EXPECT_FALSE(p.along_S);
  EXPECT_NEAR(p.I, std::sqrt(1e-3 * 1e-2), 1e-12);
  EXPECT_NEAR(p.I_error / p.I, std::hypot(0.5 * 0.05, 0.5 * 0.05), 1e-6);
}

TEST(AnalysisContour, ACrossingAlongIOfABendingGCarriesTheInterpolationsError) {
  // The contour's along-I point and locate_crossing give the same crossing and the same error.
  std::mt19937_64 rng(7);
  const std::vector<CrossingSample> column = isostatic_shape(5e-4, 0.0, rng);
  std::vector<GridSample> grid;
  for (const CrossingSample& s : column) grid.push_back({100, s.I, s.g, 1e-9, 0, 0});
  CrossoverLine line;
  locate_contour(line, grid);
  ASSERT_EQ(line.points.size(), 1u);
  const CrossingSearch search = locate_crossing(100, column);
  EXPECT_NEAR(line.points[0].I, search.point.I, 1e-12);
  EXPECT_GT(line.points[0].interpolation_error, 0.05);
  EXPECT_NEAR(line.points[0].interpolation_error, search.point.interpolation_error, 1e-9);
  EXPECT_NEAR(line.points[0].I_error / line.points[0].I, search.point.I_error / search.point.I,
              1e-6);
}

TEST(AnalysisContour, FlatLineHasZeroExponent) {
  std::mt19937_64 rng(1);
  CrossoverLine line = named_line("gamma_tails", "", "");
  locate_contour(line, grid_of<GridSample>(kGridS, kGridI, [](double, double I) { return std::log(I / 2e-3); }, 0.0, rng));
  EXPECT_EQ(line.shape, "function of S");
  EXPECT_NEAR(line.beta.value, 0, 1e-9);
  for (const CrossingPoint& p : line.points) EXPECT_FALSE(p.along_S);  // it never passes between columns
}

// δE_p = δE_g in the paper: vertical at S = 30.
double vertical_g(double S, double) { return std::log(S / 30); }

TEST(AnalysisContour, VerticalLineIsFoundBetweenColumnsWithItsS) {
  std::mt19937_64 rng(1);
  CrossoverLine line = named_line("potential_geometric", "", "");
  locate_contour(line, grid_of<GridSample>(kGridS, kGridI, vertical_g, 0.0, rng));
  EXPECT_EQ(line.shape, "vertical");
  EXPECT_TRUE(line.fit.fit.insufficient_data);
  EXPECT_EQ(line.beta.value, 0);
  EXPECT_FALSE(line.not_found_reason.empty());
  EXPECT_EQ(line.missing.size(), kGridS.size());  // no S is crossed
  ASSERT_EQ(line.points.size(), kGridI.size());   // one passage per row, between S = 20 and 50
  for (const CrossingPoint& p : line.points) {
    EXPECT_TRUE(p.along_S);
    EXPECT_NEAR(p.S, 30, 1e-9);
    EXPECT_EQ(p.S_below, 20);
    EXPECT_EQ(p.S_above, 50);
    EXPECT_TRUE(p.error_from_bracket);
    // σ_lnS = ln(50/20)/√12 without stored errors
    EXPECT_NEAR(p.S_error / p.S, std::log(2.5) / std::sqrt(12.0), 1e-12);
  }
  EXPECT_EQ(line.S_star_points, int(kGridI.size()));
  EXPECT_NEAR(line.S_star.value, 30, 1e-9);
  EXPECT_NEAR(line.S_star_I_min, kGridI.front(), 1e-15);
}

TEST(AnalysisContour, VerticalLineSErrorIsHonestOverReplicas) {
  std::mt19937_64 rng(5);
  std::vector<double> point_pulls, star_pulls;
  for (int replica = 0; replica < 200; ++replica) {
    CrossoverLine line = named_line("potential_geometric", "", "");
    // Few rows, so that the noise rarely makes a spurious crossing along I.
    locate_contour(line, grid_of<GridSample>(kGridS, logspace(1e-4, 1e-1, 4), vertical_g, 0.05, rng));
    ASSERT_EQ(line.shape, "vertical") << line.not_found_reason;
    for (const CrossingPoint& p : line.points) point_pulls.push_back((std::log(p.S) - std::log(30.0)) / (p.S_error / p.S));
    star_pulls.push_back((std::log(line.S_star.value) - std::log(30.0)) / (line.S_star.error / line.S_star.value));
  }
  testing::expect_honest_pulls(point_pulls, "S* of each along-S point");
  // The mean's error is widened by √(χ²/dof) when larger than 1, so its pulls are at most 1.
  const testing::PullSummary star = testing::summarise(star_pulls);
  EXPECT_LT(std::abs(star.mean), 0.3);
  EXPECT_GT(star.std, 0.5);
  EXPECT_LT(star.std, 1.2);
}

// Vertical at S = 30 for I < 3·10⁻³, then I = 10⁻⁴·S: the shape of the paper's δE_p = δE_g line.
double bent_g(double S, double I) { return std::log(S / 30) - std::max(0.0, std::log(I / 3e-3)); }

TEST(AnalysisContour, BentLineGivesItsVerticalPartAndItsSlope) {
  std::mt19937_64 rng(1);
  CrossoverLine line = named_line("potential_geometric", "", "");
  const std::vector<double> S = {10, 20, 50, 100, 200, 500};
  locate_contour(line, grid_of<GridSample>(S, logspace(1e-4, 1e-1, 10), bent_g, 0.0, rng));
  EXPECT_EQ(line.shape, "function of S") << line.not_found_reason;
  ASSERT_FALSE(line.fit.fit.insufficient_data) << line.fit.fit.reason;
  EXPECT_NEAR(line.beta.value, -1, 1e-9);  // I ∝ S above the bend
  EXPECT_NEAR(line.fit.prefactor.value, 1e-4, 1e-12);
  ASSERT_GE(line.S_star_points, 2);
  EXPECT_NEAR(line.S_star.value, 30, 1e-9);
  EXPECT_LT(line.S_star_I_max, 3e-3);
}

TEST(AnalysisContour, LineFoldedInIIsNotAFunctionOfS) {
  std::mt19937_64 rng(1);
  CrossoverLine line = named_line("mu_doubling", "", "");
  locate_contour(line, grid_of<GridSample>(kGridS, kGridI,
                                           [](double, double I) { return std::pow(std::log(I / 1e-4), 2) - 4; }, 0.0, rng));
  EXPECT_EQ(line.shape, "not a function of S");
  EXPECT_TRUE(line.fit.fit.insufficient_data);
  EXPECT_NE(line.not_found_reason.find("more than once"), std::string::npos) << line.not_found_reason;
  EXPECT_EQ(line.points.size(), 2 * kGridS.size());
}

TEST(AnalysisContour, LineOutsideTheGridIsNotFoundWithAReason) {
  std::mt19937_64 rng(1);
  CrossoverLine line = named_line("isostatic", "", "");
  locate_contour(line, grid_of<GridSample>(kGridS, kGridI, [](double, double) { return 1.0; }, 0.0, rng));
  EXPECT_EQ(line.shape, "not found");
  EXPECT_TRUE(line.points.empty());
  EXPECT_NE(line.not_found_reason.find("above zero at every run"), std::string::npos) << line.not_found_reason;
  EXPECT_EQ(line.missing.size(), kGridS.size());
}

TEST(AnalysisPullsSlow, ContourExponentErrorIsHonest) {
  std::mt19937_64 rng(17);
  std::vector<double> pulls;
  for (int replica = 0; replica < 200; ++replica) {
    CrossoverLine line = named_line("isostatic", "", "");
    locate_contour(line, grid_of<GridSample>(kS, kGridI, steep_g, 0.05, rng));
    if (line.shape != "function of S") continue;  // noise may fold the line at one S
    ASSERT_FALSE(line.fit.fit.insufficient_data) << line.fit.fit.reason;
    pulls.push_back((line.beta.value - 1.7) / line.beta.error);
  }
  EXPECT_GT(pulls.size(), 150u);
  expect_honest_pulls(pulls, "beta of the contour");
}

}  // namespace
}  // namespace granular::analysis
