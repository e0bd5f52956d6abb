#include "engine/statistics/block_average.hpp"

#include <cmath>
#include <limits>

namespace granular::engine::statistics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(std::span<const double> x) {
  double sum = 0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

BlockingLevel describe_level(std::span<const double> x) {
  const std::size_t n = x.size();
  const double mean = mean_of(x);
  // c0 = (1/n) Σ (x_t − x̄)²,  c1 = (1/n) Σ_{t<n−1} (x_t − x̄)(x_{t+1} − x̄)
  double c0 = 0, c1 = 0;
  for (std::size_t t = 0; t < n; ++t) {
    const double a = x[t] - mean;
    c0 += a * a;
    if (t + 1 < n) c1 += a * (x[t + 1] - mean);
  }
  c0 /= static_cast<double>(n);
  c1 /= static_cast<double>(n);
  // σ²(x̄) ≈ c0 / (n − 1) once the blocks are uncorrelated (Flyvbjerg–Petersen Eq. 28)
  return BlockingLevel{n, c0, c1, std::sqrt(c0 / static_cast<double>(n - 1))};
}

// Upper 1 % quantile of the χ² distribution with ν degrees of freedom, Wilson–Hilferty:
// χ²_ν(0.99) ≈ ν (1 − 2/(9ν) + z √(2/(9ν)))³ with z = Φ⁻¹(0.99) = 2.3263 (within 0.5 % for ν ≥ 1).
double chi_squared_99(std::size_t degrees_of_freedom) {
  const double nu = static_cast<double>(degrees_of_freedom);
  const double a = 2.0 / (9.0 * nu);
  const double cube = 1.0 - a + 2.3263478740408408 * std::sqrt(a);
  return nu * cube * cube * cube;
}

}  // namespace

std::vector<BlockingLevel> blocking_levels(std::span<const double> samples) {
  std::vector<BlockingLevel> levels;
  std::vector<double> blocks(samples.begin(), samples.end());
  while (blocks.size() >= 2) {
    levels.push_back(describe_level(blocks));
    // Blocking transformation: x'_t = (x_{2t} + x_{2t+1}) / 2, an odd last sample is dropped.
    const std::size_t half = blocks.size() / 2;
    for (std::size_t t = 0; t < half; ++t) blocks[t] = 0.5 * (blocks[2 * t] + blocks[2 * t + 1]);
    blocks.resize(half);
  }
  return levels;
}

// Plateau rule (Jonsson 2018): at level j the lag-one autocorrelation ρ_j = c1_j / c0_j of
// uncorrelated blocks is ~ N(0, 1/n_j), so the statistic
//     M_k = Σ_{j=k}^{d−1} n_j ρ_j²        (d = number of levels)
// is ~ χ²(d − k) if every level from k on is uncorrelated. The chosen level is the first k with
// M_k < χ²_{d−k}(0.99): the finest blocking whose blocks, and all coarser ones, pass as
// independent. The last level (2 blocks) always passes, so a short correlated series ends on few
// blocks and a small independent_samples, which the convergence rule refuses.
BlockAnalysis analyse_blocks(std::span<const double> samples) {
  BlockAnalysis analysis;
  if (samples.empty()) return analysis;
  analysis.estimate.mean = mean_of(samples);
  analysis.levels = blocking_levels(samples);
  if (analysis.levels.empty()) return analysis;

  const auto& levels = analysis.levels;
  const std::size_t d = levels.size();
  std::vector<double> tail_statistic(d + 1, 0.0);  // M_k, with M_d = 0
  for (std::size_t j = d; j-- > 0;) {
    const double rho =
        levels[j].variance > 0 ? levels[j].lag_one_covariance / levels[j].variance : 0.0;
    tail_statistic[j] = tail_statistic[j + 1] + static_cast<double>(levels[j].blocks) * rho * rho;
  }
  std::size_t chosen = d - 1;
  for (std::size_t k = 0; k < d; ++k) {
    if (tail_statistic[k] < chi_squared_99(d - k)) {
      chosen = k;
      break;
    }
  }
  analysis.level = chosen;
  analysis.blocks = levels[chosen].blocks;
  analysis.estimate.error = levels[chosen].error;
  // n_eff = c0_0 / σ²(x̄); a constant series (zero error) counts all its samples as independent.
  const double error_squared = analysis.estimate.error * analysis.estimate.error;
  analysis.independent_samples =
      error_squared > 0 ? levels[0].variance / error_squared : static_cast<double>(samples.size());
  return analysis;
}

Estimate block_average(std::span<const double> samples) { return analyse_blocks(samples).estimate; }

double standard_deviation(std::span<const double> samples) {
  if (samples.empty()) return kNaN;
  // σ = sqrt((1/n) Σ (x_t − x̄)²)
  const double mean = mean_of(samples);
  double sum = 0;
  for (double v : samples) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / static_cast<double>(samples.size()));
}

Estimate fluctuation_amplitude(std::span<const double> samples) {
  Estimate amplitude;
  if (samples.empty()) return amplitude;
  const Estimate mean = block_average(samples);
  std::vector<double> squared(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) squared[k] = (samples[k] - mean.mean) * (samples[k] - mean.mean);
  const Estimate variance = block_average(squared);
  amplitude.mean = std::sqrt(variance.mean);
  // e(σ) = e(σ²) / (2σ)
  amplitude.error = amplitude.mean > 0 ? variance.error / (2 * amplitude.mean) : variance.error;
  return amplitude;
}

double block_means_spread(std::span<const double> samples, std::size_t per_block,
                          std::size_t min_blocks) {
  if (per_block == 0) return kNaN;
  const std::size_t blocks = samples.size() / per_block;
  if (blocks < min_blocks || blocks == 0) return kNaN;
  std::vector<double> means(blocks);
  for (std::size_t b = 0; b < blocks; ++b)
    means[b] = mean_of(samples.subspan(b * per_block, per_block));
  return standard_deviation(means);
}

}  // namespace granular::engine::statistics
