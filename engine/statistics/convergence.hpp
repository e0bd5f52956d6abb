#pragma once
// When a sheared run may stop: the strain-based convergence rule of docs/design.md §2.
#include <cstddef>
#include <span>
#include <string>

#include "engine/parameters.hpp"

namespace granular::engine::statistics {

// A run needs at least this many independent samples of μ (n_eff of block_average.hpp) after
// the transient before its error bar is trusted (dem-methods.md: "unconverged with fewer than
// ~20 independent blocks").
inline constexpr double kMinIndependentSamples = 20.0;
// The two halves of the window agree when |μ₁ − μ₂| <= kHalvesAgreement · sqrt(e₁² + e₂²):
// a two-sided test at about 95 % for Gaussian errors.
inline constexpr double kHalvesAgreement = 2.0;

struct ConvergenceVerdict {
  bool converged = false;
  double relative_error = 0;       // block-averaged error of μ / |mean μ| (NaN if < 2 samples)
  std::string reason;              // human-readable: what passed or the first rule that failed
  double independent_samples = 0;  // n_eff of the μ series
};

// converged iff, in this order,
//   1. measured_strain >= policy.min_strain,
//   2. policy.rel_tol > 0 (rel_tol 0 means "run to max_strain": never converged),
//   3. relative error of μ <= rel_tol (block averaging of all samples in the window),
//   4. n_eff >= kMinIndependentSamples,
//   5. the first and second halves of the window (by sample count) agree:
//      |μ̄₁ − μ̄₂| <= kHalvesAgreement · sqrt(e₁² + e₂²), each half block-averaged on its own.
// The reason names the first rule that failed, or summarises the passing values.
ConvergenceVerdict check_convergence(std::span<const double> mu_samples, double measured_strain,
                                     const ConvergenceParameters& policy);

// One reported statistic's samples in the window and its tolerance: its relative error must be
// <= tolerance_factor · rel_tol, relative to scale = max(|mean|, scale_floor) (a floor for a
// statistic that can be near 0, such as δZ).
struct StatisticSeries {
  const char* name;
  std::span<const double> samples;
  double tolerance_factor = 1.0;
  double scale_floor = 0.0;
};

// The same rules for every statistic in turn (rule 1 once); the verdict is the first failing
// one's (named in reason and in `statistic`), and relative_error and independent_samples are
// the first statistic's (μ, for progress).
struct MultiVerdict {
  ConvergenceVerdict verdict;
  std::string statistic;  // the first statistic that failed, empty when converged
};
MultiVerdict check_convergence(std::span<const StatisticSeries> statistics, double measured_strain,
                               const ConvergenceParameters& policy);

}  // namespace granular::engine::statistics
