#pragma once
// Where the steady part of a time series begins, decided from the whole record afterwards
// (issue 22; notes/dem-methods.md "Automatic truncation of the transient"):
//   - Chodera, J. Chem. Theory Comput. 12, 1799 (2016): the start t0 that maximises the effective
//     number of uncorrelated samples after it, n_eff(t0) = (n − t0) / g(t0);
//   - White's Marginal Standard Error Rule (MSER, 1997): the t0 that minimises the squared
//     standard error of the remaining mean, Σ_{t≥t0} (x_t − x̄_{t0})² / (n − t0)².
// g is the statistical inefficiency of the truncated series, estimated from its autocovariance
// with Geyer's initial positive sequence (Geyer, Stat. Sci. 7, 473, 1992; the estimator Clark,
// Cole and Michel, J. Chem. Theory Comput. 2024, recommend for this use).
#include <cstddef>
#include <span>
#include <vector>

#include "engine/results.hpp"

namespace granular::engine::statistics {

// g = 1 + 2 Σ_{t≥1} ρ(t), summed over Geyer's initial positive sequence: the pair sums
// Γ_m = ρ(2m) + ρ(2m+1) (ρ(0) = 1) are kept while they stay positive and are made monotone
// non-increasing, which cuts the noisy tail of ρ off without a tuning parameter. g ≥ 1 for a
// positively correlated series (1 for white noise); g = 1 for fewer than 4 samples or a constant
// series. The error of the mean is then sqrt(g c0 / n) (c0 the samples' variance).
double statistical_inefficiency(std::span<const double> samples);

// The mean and its error sqrt(g c0 / n) from the statistical inefficiency, with n_eff = n / g:
// the effective-sample-size error the truncation reports beside the block-averaged one.
struct EffectiveEstimate {
  Estimate estimate;
  double inefficiency = 1;         // g
  double independent_samples = 0;  // n / g
};
EffectiveEstimate effective_estimate(std::span<const double> samples);

struct Equilibration {
  std::size_t start = 0;           // t0: the first sample of the steady part
  double inefficiency = 1;         // g(t0)
  double independent_samples = 0;  // n_eff(t0) = (n − t0) / g(t0)
};

// The means of consecutive batches of `batch` samples (a leftover shorter than a batch is dropped).
std::vector<double> batch_means(std::span<const double> samples, std::size_t batch);

// n_eff(t0) at every candidate start t0 = 0, s, 2s, ... (as detect_equilibration searches them).
std::vector<Equilibration> equilibration_profile(std::span<const double> samples, std::size_t candidates = 200,
                                                 std::size_t min_tail = 8);

// Chodera's rule over the candidate starts t0 = 0, s, 2s, ... with s = max(1, n / candidates),
// never later than n − min_tail (the steady part keeps at least min_tail samples; with fewer
// samples than that, t0 = 0). Ties go to the earliest start.
Equilibration detect_equilibration(std::span<const double> samples, std::size_t candidates = 200,
                                   std::size_t min_tail = 8);

// MSER-b: the series averaged over batches of `batch` samples, and the batch start that minimises
// the marginal standard error, searched over the first half of the batches (beyond the half the
// statistic is too noisy to be informative, White 1997). Returned in samples.
std::size_t mser_start(std::span<const double> samples, std::size_t batch = 5);

}  // namespace granular::engine::statistics
