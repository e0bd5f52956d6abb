// Block averaging against series whose error of the mean is known analytically.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/statistics/block_average.hpp"
#include "synthetic_series.hpp"

namespace granular::engine::statistics {
namespace {

using testing::ar1_series;

// Exact standard deviation of the mean of n samples of the stationary AR(1) process:
//   Var(x̄) = σ²/n [ (1+φ)/(1−φ) − 2φ(1−φⁿ)/(n(1−φ)²) ],  σ² = 1/(1−φ²)
double ar1_error_of_mean(double phi, std::size_t n) {
  const double nn = static_cast<double>(n);
  const double variance = 1.0 / (1.0 - phi * phi);
  const double factor =
      (1 + phi) / (1 - phi) - 2 * phi * (1 - std::pow(phi, nn)) / (nn * (1 - phi) * (1 - phi));
  return std::sqrt(variance / nn * factor);
}

double naive_error(const std::vector<double>& x) {
  return standard_deviation(x) / std::sqrt(static_cast<double>(x.size() - 1));
}

TEST(BlockAverage, WhiteNoiseGivesSigmaOverSqrtN) {
  const std::size_t n = 1 << 14;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto x = ar1_series(0.0, n, seed);
    const BlockAnalysis analysis = analyse_blocks(x);
    // σ/√n with σ = 1; the estimate of σ itself is good to 1/√(2n) ≈ 0.6 %
    EXPECT_NEAR(analysis.estimate.error, 1.0 / std::sqrt(static_cast<double>(n)),
                0.1 / std::sqrt(n))
        << seed;
    EXPECT_NEAR(analysis.independent_samples / static_cast<double>(n), 1.0, 0.25) << seed;
  }
}

TEST(BlockAverage, CorrelatedSeriesRecoverTheAnalyticErrorWhileTheNaiveOneIsFarTooSmall) {
  const double phi = 0.9;  // integrated correlation time (1+φ)/(2(1−φ)) = 9.5 samples
  const std::size_t n = 1 << 16;
  const double exact = ar1_error_of_mean(phi, n);
  double ratio_sum = 0;
  const int seeds = 8;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto x = ar1_series(phi, n, static_cast<std::uint64_t>(seed));
    const BlockAnalysis analysis = analyse_blocks(x);
    const double ratio = analysis.estimate.error / exact;
    EXPECT_GT(ratio, 0.75) << seed;
    EXPECT_LT(ratio, 1.3) << seed;
    ratio_sum += ratio;
    // Naive σ/√n ignores the correlation: too small by sqrt((1+φ)/(1−φ)) = 4.4
    EXPECT_LT(naive_error(x), 0.3 * exact) << seed;
    // n_eff ≈ n (1−φ)/(1+φ) = n/19
    EXPECT_NEAR(analysis.independent_samples * 19.0 / static_cast<double>(n), 1.0, 0.45) << seed;
    EXPECT_GT(analysis.level, 2u) << "blocks must be longer than the correlation time";
  }
  EXPECT_NEAR(ratio_sum / seeds, 1.0, 0.1);
}

TEST(BlockAverage, StrongerCorrelationNeedsCoarserBlocks) {
  const std::size_t n = 1 << 15;
  const BlockAnalysis weak = analyse_blocks(ar1_series(0.5, n, 3));
  const BlockAnalysis strong = analyse_blocks(ar1_series(0.98, n, 3));
  EXPECT_LT(weak.level, strong.level);
  EXPECT_NEAR(strong.estimate.error / ar1_error_of_mean(0.98, n), 1.0, 0.35);
}

TEST(BlockAverage, LevelsHalveTheBlockCountAndDropOddLeftovers) {
  std::vector<double> x(37);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i % 5);
  const auto levels = blocking_levels(x);
  ASSERT_EQ(levels.size(), 5u);  // 37, 18, 9, 4, 2 blocks
  EXPECT_EQ(levels[0].blocks, 37u);
  EXPECT_EQ(levels[1].blocks, 18u);
  EXPECT_EQ(levels[2].blocks, 9u);
  EXPECT_EQ(levels[4].blocks, 2u);
}

TEST(BlockAverage, TooFewSamplesGiveNaNErrorAndConstantSeriesZeroError) {
  const std::vector<double> one{0.7};
  EXPECT_DOUBLE_EQ(block_average(one).mean, 0.7);
  EXPECT_TRUE(std::isnan(block_average(one).error));
  EXPECT_TRUE(std::isnan(block_average(std::vector<double>{}).mean));
  const std::vector<double> constant(100, 0.45);
  const Estimate e = block_average(constant);
  EXPECT_NEAR(e.mean, 0.45, 1e-15);
  EXPECT_NEAR(e.error, 0.0, 1e-15);
}

TEST(BlockAverage, StandardDeviationIsThePopulationOne) {
  const std::vector<double> x{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(standard_deviation(x), std::sqrt(1.25));
}

TEST(BlockAverage, BlockMeansSpreadIsThePopulationSigmaOfWholeBlocks) {
  // Blocks of 2: (1, 3) (5, 7) (9, 11), the trailing 100 left out: means 2, 6, 10, σ = sqrt(32/3).
  const std::vector<double> x{1, 3, 5, 7, 9, 11, 100};
  EXPECT_NEAR(block_means_spread(x, 2, 3), std::sqrt(32.0 / 3.0), 1e-12);
  EXPECT_TRUE(std::isnan(block_means_spread(x, 2, 4)));
  EXPECT_TRUE(std::isnan(block_means_spread(x, 0, 1)));
}

}  // namespace
}  // namespace granular::engine::statistics
