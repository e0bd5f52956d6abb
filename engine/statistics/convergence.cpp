#include "engine/statistics/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/statistics/block_average.hpp"

namespace granular::engine::statistics {
namespace {

std::string format(const char* pattern, double a, double b = 0, double c = 0, double d = 0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, a, b, c, d);
  return buffer;
}

// Rule 5 of check_convergence: the window's halves, each block-averaged on its own, agree within
// kHalvesAgreement errors. `disagreement` is the reason when they do not, empty when they do.
struct Halves {
  Estimate first, second;
  std::string disagreement;
};
Halves compare_halves(std::span<const double> samples, const std::string& name) {
  const std::size_t half = samples.size() / 2;
  Halves halves{block_average(samples.first(half)), block_average(samples.subspan(half)), ""};
  // |x̄₁ − x̄₂| <= z sqrt(e₁² + e₂²)
  const double difference = std::abs(halves.first.mean - halves.second.mean);
  const double combined = std::hypot(halves.first.error, halves.second.error);
  if (!(difference <= kHalvesAgreement * combined))
    halves.disagreement = "halves disagree: " + name +
                          format(" %.4g +- %.2g then %.4g +- %.2g", halves.first.mean, halves.first.error,
                                 halves.second.mean, halves.second.error);
  return halves;
}

ConvergenceVerdict check_one(const StatisticSeries& statistic, double measured_strain,
                             const ConvergenceParameters& policy) {
  const std::span<const double> samples = statistic.samples;
  const std::string name = statistic.name;
  const double tolerance = statistic.tolerance_factor * policy.rel_tol;
  ConvergenceVerdict verdict;
  const BlockAnalysis whole = analyse_blocks(samples);
  // relative error = e(x̄) / max(|x̄|, floor)
  verdict.relative_error = whole.estimate.error / std::max(std::abs(whole.estimate.mean), statistic.scale_floor);
  if (std::isnan(whole.estimate.error))
    verdict.relative_error = std::numeric_limits<double>::quiet_NaN();
  verdict.independent_samples = whole.independent_samples;

  if (!(measured_strain >= policy.min_strain)) {
    verdict.reason =
        format("measured strain %.3g < min_strain %.3g", measured_strain, policy.min_strain);
    return verdict;
  }
  if (!(policy.rel_tol > 0)) {
    verdict.reason = "rel_tol 0: runs to max_strain";
    return verdict;
  }
  if (samples.size() < 4) {
    verdict.reason = format("only %.0f samples of ", static_cast<double>(samples.size())) + name;
    return verdict;
  }
  if (!(verdict.relative_error <= tolerance)) {
    verdict.reason = "relative error of " + name +
                     format(" %.3g > rel_tol %.3g", verdict.relative_error, tolerance);
    return verdict;
  }
  if (!(whole.independent_samples >= kMinIndependentSamples)) {
    verdict.reason = format("only %.1f independent samples of ", whole.independent_samples) + name +
                     format(" (< %.0f)", kMinIndependentSamples);
    return verdict;
  }
  const Halves halves = compare_halves(samples, name);
  if (!halves.disagreement.empty()) {
    verdict.reason = halves.disagreement;
    return verdict;
  }
  verdict.converged = true;
  verdict.reason = format("converged: relative error %.3g <= %.3g, %.0f independent samples",
                          verdict.relative_error, tolerance, whole.independent_samples) +
                   format(", halves %.4g and %.4g agree", halves.first.mean, halves.second.mean);
  return verdict;
}

}  // namespace

ConvergenceVerdict check_sign(const char* name, std::span<const double> samples,
                              double measured_strain, const ConvergenceParameters& policy) {
  ConvergenceVerdict verdict;
  const BlockAnalysis whole = analyse_blocks(samples);
  verdict.independent_samples = whole.independent_samples;
  verdict.relative_error = whole.estimate.error / std::abs(whole.estimate.mean);
  const std::string label = name;
  if (!(measured_strain >= policy.min_strain)) {
    verdict.reason =
        format("measured strain %.3g < min_strain %.3g", measured_strain, policy.min_strain);
    return verdict;
  }
  if (samples.size() < 4) {
    verdict.reason = format("only %.0f samples of ", static_cast<double>(samples.size())) + label;
    return verdict;
  }
  // |x̄| / e(x̄): how many errors the mean lies from 0
  const double clearance = std::abs(whole.estimate.mean) / whole.estimate.error;
  if (!(clearance >= kSignClearance)) {
    verdict.reason =
        label + format("'s sign unsettled: %.4g +- %.2g, %.3g errors from 0 < %.0f",
                       whole.estimate.mean, whole.estimate.error, clearance, kSignClearance);
    return verdict;
  }
  if (!(whole.independent_samples >= kMinIndependentSamples)) {
    verdict.reason = format("only %.1f independent samples of ", whole.independent_samples) +
                     label + format(" (< %.0f)", kMinIndependentSamples);
    return verdict;
  }
  if (const Halves halves = compare_halves(samples, label); !halves.disagreement.empty()) {
    verdict.reason = halves.disagreement;
    return verdict;
  }
  verdict.converged = true;
  verdict.reason = label +
                   format("'s sign settled: %.4g +- %.2g, %.3g errors from 0 >= %.0f",
                          whole.estimate.mean, whole.estimate.error, clearance, kSignClearance) +
                   format(", %.0f independent samples", whole.independent_samples);
  return verdict;
}

ConvergenceVerdict check_convergence(std::span<const double> mu_samples, double measured_strain,
                                     const ConvergenceParameters& policy) {
  return check_one({"mu", mu_samples}, measured_strain, policy);
}

MultiVerdict check_convergence(std::span<const StatisticSeries> statistics, double measured_strain,
                               const ConvergenceParameters& policy) {
  MultiVerdict result;
  for (std::size_t k = 0; k < statistics.size(); ++k) {
    const ConvergenceVerdict verdict = check_one(statistics[k], measured_strain, policy);
    if (k == 0) result.verdict = verdict;
    if (!verdict.converged) {
      result.verdict.converged = false;
      result.verdict.reason = verdict.reason;
      result.statistic = statistics[k].name;
      return result;
    }
  }
  return result;
}

}  // namespace granular::engine::statistics
