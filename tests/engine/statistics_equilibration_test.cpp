// The truncation of the transient (engine/statistics/equilibration.hpp) on synthetic series whose
// transient and error of the mean are known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/statistics/block_average.hpp"
#include "engine/statistics/equilibration.hpp"
#include "synthetic_series.hpp"

namespace granular::engine::statistics {
namespace {

using testing::ar1_series;
using testing::with_transient;

double mean_from(const std::vector<double>& x, std::size_t start) {
  double sum = 0;
  for (std::size_t t = start; t < x.size(); ++t) sum += x[t];
  return sum / static_cast<double>(x.size() - start);
}

TEST(StatisticalInefficiency, WhiteNoiseIsOne) {
  double sum = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed)
    sum += statistical_inefficiency(ar1_series(0.0, 5000, seed));
  EXPECT_NEAR(sum / 20, 1.0, 0.1);
}

TEST(StatisticalInefficiency, Ar1GivesOnePlusPhiOverOneMinusPhi) {
  for (double phi : {0.5, 0.9}) {
    const double exact = (1 + phi) / (1 - phi);
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed)
      sum += statistical_inefficiency(ar1_series(phi, 20000, seed));
    EXPECT_NEAR(sum / 20 / exact, 1.0, 0.08) << "phi " << phi << ": exact g " << exact;
  }
}

TEST(StatisticalInefficiency, FewOrConstantSamplesGiveOne) {
  EXPECT_EQ(statistical_inefficiency(std::vector<double>{1.0, 2.0, 3.0}), 1.0);
  EXPECT_EQ(statistical_inefficiency(std::vector<double>(100, 4.2)), 1.0);
}

// The error of the mean from n_eff is honest: over many realizations, (x̄ − 0)/σ(x̄) has unit
// spread. A naive σ/√n would give a spread of √g = 3 at φ 0.8.
TEST(EffectiveEstimate, PullsOfACorrelatedSeriesHaveUnitSpread) {
  const int realizations = 300;
  double sum_squares = 0;
  for (int r = 0; r < realizations; ++r) {
    const EffectiveEstimate e =
        effective_estimate(ar1_series(0.8, 2000, 1000 + static_cast<std::uint64_t>(r)));
    const double pull = e.estimate.mean / e.estimate.error;
    sum_squares += pull * pull;
  }
  const double spread = std::sqrt(sum_squares / realizations);
  EXPECT_GT(spread, 0.85);
  EXPECT_LT(spread, 1.15);
}

// The same pulls with the block-averaged error (block_average.hpp): the two estimators the
// results carry agree on what they promise.
TEST(EffectiveEstimate, AgreesWithBlockAveragingOnALongSeries) {
  const std::vector<double> x = ar1_series(0.9, 1 << 16, 7);
  const double by_blocks = block_average(x).error;
  const double by_neff = effective_estimate(x).estimate.error;
  EXPECT_NEAR(by_neff / by_blocks, 1.0, 0.2);
}

// A transient of 10 stationary deviations decaying over τ = 200 samples in a series of 5000:
// the steady part found starts after the transient has decayed (its residual bias is below the
// error of the mean), and keeps most of the record.
TEST(DetectEquilibration, StartsWhereTheTransientNoLongerBiasesTheMean) {
  const double decay = 200;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const std::vector<double> x = with_transient(ar1_series(0.8, 5000, seed), 10.0 / 0.6, decay);
    const Equilibration found = detect_equilibration(x);
    const EffectiveEstimate steady =
        effective_estimate(std::span<const double>(x).subspan(found.start));
    EXPECT_GT(found.start, 2 * decay) << "seed " << seed;
    EXPECT_LT(found.start, 2500u) << "seed " << seed;
    EXPECT_LT(std::abs(mean_from(x, found.start)), 3 * steady.estimate.error) << "seed " << seed;
    EXPECT_NEAR(found.independent_samples,
                static_cast<double>(x.size() - found.start) / found.inefficiency, 1e-9);
  }
}

// Without a transient, nothing much is thrown away.
TEST(DetectEquilibration, AStationarySeriesKeepsMostOfItsRecord) {
  int early = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed)
    if (detect_equilibration(ar1_series(0.8, 5000, seed)).start < 1000) ++early;
  EXPECT_GE(early, 17);
}

TEST(DetectEquilibration, TooShortASeriesStartsAtZero) {
  EXPECT_EQ(detect_equilibration(std::vector<double>{5, 4, 3}).start, 0u);
}

TEST(MserStart, StartsAfterTheTransient) {
  const double decay = 200;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const std::vector<double> x = with_transient(ar1_series(0.8, 5000, seed), 10.0 / 0.6, decay);
    const std::size_t start = mser_start(x);
    EXPECT_GT(start, 2 * decay) << "seed " << seed;
    EXPECT_LE(start, 2500u) << "seed " << seed;
    EXPECT_EQ(start % 5, 0u);
  }
}

}  // namespace
}  // namespace granular::engine::statistics
