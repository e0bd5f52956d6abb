#pragma once
// Standard error of the mean of a correlated time series by Flyvbjerg–Petersen blocking
// (J. Chem. Phys. 91, 461, 1989) with the automatic choice of the blocking level of
// Jonsson (Phys. Rev. E 98, 043304, 2018). See block_average.cpp for the exact rule.
#include <cstddef>
#include <span>
#include <vector>

#include "engine/results.hpp"

namespace granular::engine::statistics {

// One blocking level k: the series averaged over blocks of 2^k consecutive samples.
struct BlockingLevel {
  std::size_t blocks = 0;         // n_k, number of blocks (odd leftovers dropped at each halving)
  double variance = 0;            // c0_k, population variance of the block means
  double lag_one_covariance = 0;  // c1_k, covariance of neighbouring block means
  double error = 0;  // sqrt(c0_k / (n_k − 1)), the error of the mean read at this level
};

struct BlockAnalysis {
  Estimate estimate;       // mean of all samples, error at the chosen level
  std::size_t level = 0;   // chosen blocking level k*
  std::size_t blocks = 0;  // n_k* blocks at that level
  // Effective number of independent samples n_eff = c0_0 / error² (= n / statistical
  // inefficiency): how many uncorrelated samples the series is worth. Equals n for white noise.
  double independent_samples = 0;
  std::vector<BlockingLevel> levels;
};

// Every blocking level from the raw series (k = 0) down to 2 blocks; empty when < 2 samples.
std::vector<BlockingLevel> blocking_levels(std::span<const double> samples);

// The full analysis; NaN error and no levels when fewer than 2 samples.
BlockAnalysis analyse_blocks(std::span<const double> samples);

// Mean and block-averaged standard error; NaN error when fewer than 2 samples.
Estimate block_average(std::span<const double> samples);

// Population standard deviation of the samples: a fluctuation amplitude in time such as δH or
// δE_p (not an error of the mean). NaN when empty.
double standard_deviation(std::span<const double> samples);

// The same amplitude σ with an error: σ² is the mean of the squared deviations q_k = (x_k − x̄)²,
// whose block-averaged error e(σ²) gives e(σ) = e(σ²) / (2σ). NaN error when fewer than 2 samples.
Estimate fluctuation_amplitude(std::span<const double> samples);

// Population standard deviation of the means of consecutive blocks of per_block samples (a
// remainder shorter than a block is left out); NaN with fewer than min_blocks blocks.
double block_means_spread(std::span<const double> samples, std::size_t per_block,
                          std::size_t min_blocks);

}  // namespace granular::engine::statistics
