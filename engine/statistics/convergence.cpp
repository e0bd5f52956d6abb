#include "engine/statistics/convergence.hpp"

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

}  // namespace

ConvergenceVerdict check_convergence(std::span<const double> mu_samples, double measured_strain,
                                     const ConvergenceParameters& policy) {
  ConvergenceVerdict verdict;
  const BlockAnalysis whole = analyse_blocks(mu_samples);
  // relative error = e(μ̄) / |μ̄|
  verdict.relative_error = whole.estimate.error / std::abs(whole.estimate.mean);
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
  if (mu_samples.size() < 4) {
    verdict.reason = format("only %.0f samples of mu", static_cast<double>(mu_samples.size()));
    return verdict;
  }
  if (!(verdict.relative_error <= policy.rel_tol)) {
    verdict.reason =
        format("relative error of mu %.3g > rel_tol %.3g", verdict.relative_error, policy.rel_tol);
    return verdict;
  }
  if (!(whole.independent_samples >= kMinIndependentSamples)) {
    verdict.reason = format("only %.1f independent samples of mu (< %.0f)",
                            whole.independent_samples, kMinIndependentSamples);
    return verdict;
  }
  const std::size_t half = mu_samples.size() / 2;
  const Estimate first = block_average(mu_samples.first(half));
  const Estimate second = block_average(mu_samples.subspan(half));
  // |μ̄₁ − μ̄₂| <= z sqrt(e₁² + e₂²)
  const double difference = std::abs(first.mean - second.mean);
  const double combined = std::hypot(first.error, second.error);
  if (!(difference <= kHalvesAgreement * combined)) {
    verdict.reason = format("halves disagree: mu %.4g +- %.2g then %.4g +- %.2g", first.mean,
                            first.error, second.mean, second.error);
    return verdict;
  }
  verdict.converged = true;
  verdict.reason = format("converged: relative error %.3g <= %.3g, %.0f independent samples",
                          verdict.relative_error, policy.rel_tol, whole.independent_samples) +
                   format(", halves %.4g and %.4g agree", first.mean, second.mean);
  return verdict;
}

}  // namespace granular::engine::statistics
