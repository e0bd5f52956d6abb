// The paper's coarse-grained local shear rate Γ̇ and its histogram.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/measure/local_shear_rate.hpp"

namespace granular::engine::measure {
namespace {

struct Grains {
  std::vector<double> x, y, vx, vy, omega, radius, mass;
  GrainsView view() const { return GrainsView{x, y, vx, vy, omega, radius, mass}; }
};

// Random grains in a periodic-in-x box, W × H.
Grains random_grains(int n, double W, double H, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Grains g;
  for (int k = 0; k < n; ++k) {
    g.x.push_back(W * unit(rng)), g.y.push_back(H * unit(rng));
    g.vx.push_back(0), g.vy.push_back(0), g.omega.push_back(0), g.radius.push_back(0.5),
        g.mass.push_back(1);
  }
  return g;
}

// Every pair closer than the cutoff, once, with the minimum periodic image in x.
std::vector<NeighbourPair> pairs_within(const Grains& g, double W, double cutoff) {
  std::vector<NeighbourPair> pairs;
  const int n = static_cast<int>(g.x.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      double dx = g.x[j] - g.x[i];
      dx -= W * std::round(dx / W);
      const double dy = g.y[j] - g.y[i];
      if (dx * dx + dy * dy < cutoff * cutoff) pairs.push_back(NeighbourPair{i, j, dx, dy});
    }
  return pairs;
}

TEST(LocalShearRate, AffineShearGivesTheImposedRateAtEveryGrain) {
  const double W = 20, H = 20, gamma_dot = 0.037, kappa = 1.0;
  Grains g = random_grains(400, W, H, 11);
  for (std::size_t i = 0; i < g.x.size(); ++i) g.vx[i] = 0.2 + gamma_dot * g.y[i];  // u = U + γ̇ y
  const auto pairs = pairs_within(g, W, coarse_graining_cutoff(kappa));
  std::vector<double> rates;
  local_shear_rates(g.view(), pairs, kappa, rates);
  ASSERT_EQ(rates.size(), g.x.size());
  for (double rate : rates) EXPECT_NEAR(rate, gamma_dot, 1e-12 * gamma_dot);
}

TEST(LocalShearRate, MatchesTheRatioOfGaussianSumsOnAHandCase) {
  // Grain 0 at the origin; 1 above it, 2 beside it (dy = 0: no weight in either sum), 3 below
  // and to the side, 4 beyond the 3κ cutoff (ignored).
  Grains g;
  const double xs[] = {0, 0, 1, 0.5, 0}, ys[] = {0, 1, 0, -2, 3.5}, us[] = {0, 1, 7, -3, 100};
  for (int k = 0; k < 5; ++k) {
    g.x.push_back(xs[k]), g.y.push_back(ys[k]), g.vx.push_back(us[k]);
    g.vy.push_back(0), g.omega.push_back(0), g.radius.push_back(0.5), g.mass.push_back(1);
  }
  std::vector<NeighbourPair> pairs;
  for (int j = 1; j < 5; ++j) pairs.push_back(NeighbourPair{0, j, xs[j], ys[j]});
  std::vector<double> rates;
  local_shear_rates(g.view(), pairs, 1.0, rates);
  const double w1 = std::exp(-0.5), w3 = std::exp(-(0.25 + 4) / 2);
  // Γ̇_0 = Σ (u0 − uj)(y0 − yj) w / Σ (y0 − yj)² w
  const double expected = ((0 - 1) * (0 - 1) * w1 + (0 + 3) * (0 + 2) * w3) / (1 * w1 + 4 * w3);
  EXPECT_NEAR(rates[0], expected, 1e-14);
  // Grain 1 only sees grain 0: (1 − 0)(1 − 0)/1 = 1
  EXPECT_NEAR(rates[1], 1.0, 1e-14);
  // Grain 2 sees only grain 0 at its own height: no defined rate
  EXPECT_TRUE(std::isnan(rates[2]));
}

TEST(LocalShearRate, WiderWidthsFromAWiderSearchEqualTheirOwnSearchAndSmoothTheField) {
  // The sampler takes κ = 1.5 d and 2 d from one pair list cut at 3 × 2 d: each width ignores
  // the pairs beyond its own 3κ, so κ = 1.5 d from that list is its own search's, bit for bit.
  const double W = 24, H = 20;
  Grains g = random_grains(500, W, H, 5);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> agitation(0.0, 0.05);
  for (std::size_t i = 0; i < g.x.size(); ++i) g.vx[i] = 0.01 * g.y[i] + agitation(rng);
  const auto wide = pairs_within(g, W, coarse_graining_cutoff(2.0));
  std::vector<double> from_wide, own, narrow, widest;
  local_shear_rates(g.view(), wide, 1.5, from_wide);
  local_shear_rates(g.view(), pairs_within(g, W, coarse_graining_cutoff(1.5)), 1.5, own);
  for (std::size_t i = 0; i < own.size(); ++i) EXPECT_EQ(from_wide[i], own[i]) << i;
  // A wider Gaussian averages the agitation over more grains: a smaller spread of Γ̇.
  local_shear_rates(g.view(), wide, 1.0, narrow);
  local_shear_rates(g.view(), wide, 2.0, widest);
  auto spread = [](const std::vector<double>& rates) {
    double sum = 0, squares = 0;
    for (double r : rates) sum += r, squares += r * r;
    const double mean = sum / rates.size();
    return std::sqrt(squares / rates.size() - mean * mean);
  };
  EXPECT_GT(spread(narrow), spread(own));
  EXPECT_GT(spread(own), spread(widest));
  // and an affine field is still γ̇ everywhere at κ = 2 d
  for (std::size_t i = 0; i < g.x.size(); ++i) g.vx[i] = 0.01 * g.y[i];
  local_shear_rates(g.view(), wide, 2.0, widest);
  for (double rate : widest) EXPECT_NEAR(rate, 0.01, 1e-13);
}

TEST(LocalShearRate, IsBlindToAUniformTranslation) {
  const double W = 15, kappa = 1.0;
  Grains g = random_grains(200, W, 15, 5);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& u : g.vx) u = noise(rng);
  const auto pairs = pairs_within(g, W, coarse_graining_cutoff(kappa));
  std::vector<double> before, after;
  local_shear_rates(g.view(), pairs, kappa, before);
  for (auto& u : g.vx) u += 3.0;
  local_shear_rates(g.view(), pairs, kappa, after);
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_NEAR(before[i], after[i], 1e-9);
}

TEST(GammaHistogram, IsTheDensityOfTheRelativeDeviationOnLogBins) {
  GammaAccumulator acc;
  const double gamma_dot = 0.01;
  // x = |Γ̇ − γ̇|/γ̇ = 0.5 (twice, from both sides), 20, 0 (below range), 1e4 (above), NaN (skipped)
  const std::vector<double> rates{1.5 * gamma_dot, 0.5 * gamma_dot, 21 * gamma_dot,
                                  gamma_dot,       1e4 * gamma_dot, std::nan("")};
  accumulate(acc, rates, gamma_dot);
  const GammaHistogram h = histogram(acc);
  ASSERT_EQ(h.edges.size(), 61u);  // 1e-3 … 1e3, 10 bins per decade
  ASSERT_EQ(h.density.size(), 60u);
  EXPECT_NEAR(h.edges.front(), 1e-3, 1e-15);
  EXPECT_NEAR(h.edges.back(), 1e3, 1e-9);
  double integral = 0;
  for (std::size_t k = 0; k < h.density.size(); ++k) {
    const double width = h.edges[k + 1] - h.edges[k];
    integral += h.density[k] * width;
    const bool holds_half = h.edges[k] <= 0.5 && 0.5 < h.edges[k + 1];
    const bool holds_twenty = h.edges[k] <= 20 && 20 < h.edges[k + 1];
    const double expected = (holds_half ? 2.0 : holds_twenty ? 1.0 : 0.0) / (5.0 * width);
    EXPECT_NEAR(h.density[k], expected, 1e-12) << k;
  }
  EXPECT_NEAR(integral, 3.0 / 5.0, 1e-12);  // 3 of the 5 finite values in range
  // std(Γ̇)/γ̇ of {1.5, 0.5, 21, 1, 1e4}
  const std::vector<double> r{1.5, 0.5, 21, 1, 1e4};
  double mean = 0, square = 0;
  for (double v : r) mean += v / 5, square += v * v / 5;
  EXPECT_NEAR(relative_spread(acc), std::sqrt(square - mean * mean), 1e-9);
  EXPECT_NEAR(relative_mean(acc), mean, 1e-12);
}

TEST(GammaHistogram, AffineFlowHasNoSpread) {
  GammaAccumulator acc;
  const std::vector<double> rates(100, 0.02);
  accumulate(acc, rates, 0.02);
  EXPECT_DOUBLE_EQ(relative_spread(acc), 0.0);
  EXPECT_DOUBLE_EQ(acc.below, 100.0);
  EXPECT_TRUE(std::isnan(relative_spread(GammaAccumulator{})));
}

TEST(GammaMeanRate, IsTheSpreadOfGammaInAbsoluteUnitsOverTheMeanOfTheSnapshotsRates) {
  // Two snapshots: Γ̇ {0.02, 0.04, NaN (skipped)} at measured rate 0.03, {−0.01} at −0.005 (a
  // snapshot sheared backwards is in).
  AbsoluteGammaSums sums;
  accumulate_absolute(sums, std::vector<double>{0.02, 0.04, std::nan("")}, 0.03);
  accumulate_absolute(sums, std::vector<double>{-0.01}, -0.005);
  EXPECT_EQ(sums.values, 3.0);
  EXPECT_EQ(sums.snapshots, 2.0);
  // Γ̇ = {0.02, 0.04, −0.01}: mean 0.05/3, ⟨Γ̇²⟩ = 0.0021/3; ⟨γ̇⟩ = 0.025/2
  const double mean = 0.05 / 3, variance = 0.0021 / 3 - mean * mean;
  EXPECT_NEAR(spread_over_mean_rate(sums), std::sqrt(variance) / 0.0125, 1e-12);
  // No value, or a mean rate that is not a forward shear: no reading.
  EXPECT_TRUE(std::isnan(spread_over_mean_rate(AbsoluteGammaSums{})));
  AbsoluteGammaSums backwards;
  accumulate_absolute(backwards, std::vector<double>{0.01}, -0.001);
  EXPECT_TRUE(std::isnan(spread_over_mean_rate(backwards)));
}

}  // namespace
}  // namespace granular::engine::measure
