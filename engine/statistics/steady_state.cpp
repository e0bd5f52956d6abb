#include "engine/statistics/steady_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/statistics/block_average.hpp"
#include "engine/statistics/equilibration.hpp"

namespace granular::engine::statistics {
namespace {

constexpr std::size_t kMinWindowSamples = 8;

// The least-squares line through (k, x_k): its slope, and the residuals about it.
struct Trend {
  double slope = 0;
  double index_spread = 0;  // Σ (k − k̄)²
  std::vector<double> residuals;
};

Trend trend_of(std::span<const double> x) {
  Trend t;
  const double n = static_cast<double>(x.size());
  double mean_k = 0, mean_x = 0;
  for (std::size_t k = 0; k < x.size(); ++k) mean_k += static_cast<double>(k), mean_x += x[k];
  mean_k /= n;
  mean_x /= n;
  double skx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    t.index_spread += (static_cast<double>(k) - mean_k) * (static_cast<double>(k) - mean_k);
    skx += (static_cast<double>(k) - mean_k) * (x[k] - mean_x);
  }
  // b = S_kx / S_kk; r_k = x_k − x̄ − b (k − k̄)
  t.slope = t.index_spread > 0 ? skx / t.index_spread : 0;
  t.residuals.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) t.residuals[k] = x[k] - mean_x - t.slope * (static_cast<double>(k) - mean_k);
  return t;
}

double root_mean_square(std::span<const double> x) {
  double sum = 0;
  for (double v : x) sum += v * v;
  return std::sqrt(sum / static_cast<double>(x.size()));
}

std::string format(const char* pattern, double a, double b = 0, double c = 0, double d = 0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, a, b, c, d);
  return buffer;
}

// Chodera's start is the maximum of n_eff(t0), but n_eff is itself an estimate: g from a tail of
// n_eff independent samples has a relative error of about 2/sqrt(n_eff) (Sokal 1997 for the
// integrated autocorrelation time), so on a steady but strongly correlated record the maximum
// wanders to late starts by chance and cuts a steady record short. The start taken is the
// earliest whose n_eff is within 1/sqrt(n_eff) of the maximum (half that error): a real
// transient inflates g(t0) far beyond it, a flat profile keeps its early start. (Within the whole
// 2/sqrt(n_eff), a transient's tail was left in: 86 of 100 synthetic records were honest within
// 2 errors instead of ≥ 88; tests/engine/statistics_steady_state_test.cpp.)
std::size_t earliest_near_best(const std::vector<Equilibration>& profile) {
  if (profile.empty()) return 0;
  double best = 0;
  for (const Equilibration& e : profile) best = std::max(best, e.independent_samples);
  const double tolerance = best > 4 ? 1.0 / std::sqrt(best) : 1.0;
  for (const Equilibration& e : profile)
    if (e.independent_samples >= best * (1 - tolerance)) return e.start;
  return profile.back().start;
}

}  // namespace

SteadyStart steady_start(std::span<const std::span<const double>> series, std::size_t latest) {
  SteadyStart result;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const std::span<const double> x = series[s];
    if (x.size() < 2 * kMinSteadyBatches) continue;
    const std::size_t batch = (x.size() + kTruncationBatches - 1) / kTruncationBatches;
    const std::vector<double> means = batch_means(x, batch);
    const std::size_t start = earliest_near_best(equilibration_profile(means, means.size(), kMinSteadyBatches)) * batch;
    if (start > result.start) {
      result.start = start;
      result.deciding = s;
    }
  }
  // No later than half the record: beyond it the start is decided on too short a tail for its
  // n_eff to be informative, and a slow wander of one of several statistics would then cut most
  // of a steady record (White 1997 restricts MSER to the first half for the same reason).
  const std::size_t n = series.empty() ? 0 : series.front().size();
  if (result.start > std::min(latest, n / 2)) {
    result.capped = latest <= n / 2 ? SteadyStart::Cap::latest : SteadyStart::Cap::half;
    result.start = std::min(latest, n / 2);
  }
  return result;
}

SteadyVerdict check_steady_window(const SteadyWindow& w) {
  const std::size_t n = w.H.size();
  if (n < kMinWindowSamples) return {false, format("only %.0f samples", static_cast<double>(n))};
  const double z = kSteadySigmas;

  std::vector<double> imbalance(n);
  for (std::size_t k = 0; k < n; ++k) imbalance[k] = w.mu_top[k] - w.mu_bot[k];
  const Estimate balance = block_average(imbalance);
  // sqrt(2) σ(P_x) / (T P W): the imbalance a fluctuating mean velocity alone produces.
  const double momentum_bound =
      w.duration > 0 && w.load > 0 ? std::sqrt(2.0) * root_mean_square(trend_of(w.momentum).residuals) / (w.duration * w.load) : 0;
  const double allowed_imbalance = std::max({z * balance.error, z * momentum_bound, w.wall_effect});
  if (!(std::abs(balance.mean) <= allowed_imbalance))
    return {false, format("walls disagree: mu_top - mu_bot = %.3g +- %.2g, more than %.2g", balance.mean, balance.error,
                          allowed_imbalance)};

  const Trend gap = trend_of(w.H);
  const double spread = root_mean_square(gap.residuals);
  const double span_samples = static_cast<double>(n - 1);
  // Δ = b (n − 1); e(b)² = g s² / Σ (k − k̄)², s² the residuals' variance (n − 2 degrees of freedom)
  const double drift = gap.slope * span_samples;
  const double residual_variance = spread * spread * static_cast<double>(n) / static_cast<double>(n - 2);
  const double drift_error =
      std::sqrt(statistical_inefficiency(gap.residuals) * residual_variance / gap.index_spread) * span_samples;
  const double allowed_drift = std::max(z * drift_error, kCompactionEffect * spread);
  if (!(std::abs(drift) <= allowed_drift))
    return {false, format("H drifts by %.3g +- %.2g over the window, more than %.2g (dH %.2g)", drift, drift_error,
                          allowed_drift, spread)};
  return {true, format("walls agree (%.2g +- %.2g), H steady (drift %.2g +- %.2g)", balance.mean, balance.error, drift,
                       drift_error)};
}

double trend_slope(std::span<const double> x) { return x.size() < 2 ? 0.0 : trend_of(x).slope; }

}  // namespace granular::engine::statistics
