#include "engine/statistics/steady_state.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/statistics/block_average.hpp"

namespace granular::engine::statistics {
namespace {

constexpr std::size_t kMinWindowSamples = 8;

// Standard deviation of the residuals of a least-squares line through (k, x_k): the fluctuation
// of x without its trend (a steadily accelerating flow has a trending momentum, not a wandering
// one).
double detrended_spread(std::span<const double> x) {
  const double n = static_cast<double>(x.size());
  double mean_k = 0, mean_x = 0;
  for (std::size_t k = 0; k < x.size(); ++k) mean_k += static_cast<double>(k), mean_x += x[k];
  mean_k /= n;
  mean_x /= n;
  double skk = 0, skx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    skk += (static_cast<double>(k) - mean_k) * (static_cast<double>(k) - mean_k);
    skx += (static_cast<double>(k) - mean_k) * (x[k] - mean_x);
  }
  // slope b = S_kx / S_kk; residual r_k = x_k − x̄ − b (k − k̄)
  const double slope = skk > 0 ? skx / skk : 0;
  double sum_squares = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double residual = x[k] - mean_x - slope * (static_cast<double>(k) - mean_k);
    sum_squares += residual * residual;
  }
  return std::sqrt(sum_squares / n);
}

std::string format(const char* pattern, const char* name, double a, double b = 0, double c = 0,
                   double d = 0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, name, a, b, c, d);
  return buffer;
}

// The halves-agreement test of one series; empty when it passes.
std::string drift(const char* name, std::span<const double> samples, double tolerance) {
  const std::size_t half = samples.size() / 2;
  const Estimate first = block_average(samples.first(half));
  const Estimate second = block_average(samples.subspan(half));
  // |x̄₁ − x̄₂| <= max(z sqrt(e₁² + e₂²), tolerance)
  const double difference = std::abs(first.mean - second.mean);
  const double allowed =
      std::max(kSteadyAgreement * std::hypot(first.error, second.error), tolerance);
  if (difference <= allowed) return {};
  return format("%s drifts: %.4g +- %.2g then %.4g +- %.2g", name, first.mean, first.error,
                second.mean, second.error);
}

}  // namespace

SteadyVerdict check_steady_state(const TransientWindow& w) {
  SteadyVerdict verdict;
  const std::size_t n = w.mu_top.size();
  if (n < kMinWindowSamples) {
    verdict.reason =
        format("%s: only %.0f samples in the window", "transient", static_cast<double>(n));
    return verdict;
  }
  std::vector<double> difference(n);
  for (std::size_t k = 0; k < n; ++k) difference[k] = w.mu_top[k] - w.mu_bot[k];
  const Estimate balance = block_average(difference);
  // ΔP_x/(T P W) of a flow whose mean velocity fluctuates by σ(P_x): z sqrt(2) σ(P_x)/(T P W)
  const double momentum_bound =
      w.momentum.size() >= 2 && w.duration > 0 && w.load > 0
          ? kSteadyAgreement * std::sqrt(2.0) * detrended_spread(w.momentum) / (w.duration * w.load)
          : 0.0;
  // |μ_top − μ_bot| <= max(z e, tolerance, momentum bound)
  const double allowed =
      std::max({kSteadyAgreement * balance.error, kWallBalanceTolerance, momentum_bound});
  if (!(std::abs(balance.mean) <= allowed)) {
    verdict.reason = format("%s: mu_top - mu_bot = %.3g +- %.2g (allowed %.2g)", "walls disagree",
                            balance.mean, balance.error, allowed);
    return verdict;
  }
  const double mean_H = block_average(w.H).mean, mean_I = block_average(w.inertial).mean;
  // H and φ wander slowly in a small cell (a correlation time comparable to the half window, which
  // the half windows' block errors cannot see): a shift below their own spread about their trend
  // is not a drift (the spread about the trend, so that a steady compaction is not hidden by
  // itself).
  const double spread_H = detrended_spread(w.H), spread_phi = detrended_spread(w.phi);
  for (const std::string& failed :
       {drift("H", w.H, std::max({1e-3 * mean_H, spread_H, kGapDriftTolerance})),
        drift("phi", w.phi, std::max(1e-3, spread_phi)), drift("slip_top", w.slip_top, 0.01),
        drift("slip_bottom", w.slip_bottom, 0.01),
        drift("I", w.inertial, 0.01 * std::abs(mean_I))}) {
    if (!failed.empty()) {
      verdict.reason = failed;
      return verdict;
    }
  }
  verdict.steady = true;
  verdict.reason = format("%s: mu_top - mu_bot = %.3g +- %.2g, no drift of H, phi, slip, I",
                          "steady", balance.mean, balance.error);
  return verdict;
}

bool rate_off_target(const Estimate& measured, double target, double tolerance, double significance) {
  assert(target > 0 && tolerance >= 0 && significance >= 0);
  const double offset = std::abs(measured.mean - target);
  return offset > tolerance * target && std::isfinite(measured.error) && offset > significance * measured.error;
}

}  // namespace granular::engine::statistics
