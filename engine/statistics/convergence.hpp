#pragma once
// When a sheared run may stop: the strain-based convergence rule of docs/design.md §2.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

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

// A run that must show only a statistic's sign (ConvergenceParameters::sign_stop) may stop once
// the sign is settled, iff, in this order,
//   1. measured_strain >= policy.min_strain,
//   2. |x̄| >= kSignClearance · e(x̄) (block averaging of the window),
//   3. n_eff >= kMinIndependentSamples (the error bar is trusted),
//   4. the two halves of the window agree (as check_convergence's rule 5: no drift through 0).
// At 3 errors a Gaussian mean has the wrong sign with probability 0.13 %.
inline constexpr double kSignClearance = 3.0;
ConvergenceVerdict check_sign(const char* name, std::span<const double> samples,
                              double measured_strain, const ConvergenceParameters& policy);

// The statistics the stopping rule holds to rel_tol, in the order it checks them (μ first), with
// each one's tolerance factor and scale floor (StatisticSeries). E_p and δE_k fluctuate about ten
// times more from sample to sample than μ does: they are held to 3 rel_tol so that they do not
// multiply the cost of a run. δZ can be near 0: its error is taken relative to max(|δZ|, 1).
// The simulation checks these; the campaign planner (sweeps/cost.hpp) predicts when they pass.
struct StoppingStatistic {
  std::string_view name;  // the statistic's key (engine/schema/statistic_fields.cpp)
  double tolerance_factor;
  double scale_floor;
};
inline constexpr std::array<StoppingStatistic, 7> kStoppingStatistics = {{
    {"mu", 1.0, 0.0},
    {"I", 1.0, 0.0},
    {"phi", 1.0, 0.0},
    {"Z", 1.0, 0.0},
    {"dZ", 1.0, 1.0},
    {"Ep", 3.0, 0.0},
    {"dEk", 3.0, 0.0},
}};

// Whether the k-th statistic of kStoppingStatistics is held to rel_tol under the set of bits
// ConvergenceParameters::stopping_statistics (0: every statistic).
constexpr bool stops_on(std::uint64_t stopping_statistics, std::size_t k) {
  return stopping_statistics == 0 || ((stopping_statistics >> k) & 1u) != 0;
}

}  // namespace granular::engine::statistics
