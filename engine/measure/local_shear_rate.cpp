#include "engine/measure/local_shear_rate.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace granular::engine::measure {

double coarse_graining_cutoff(double kappa) { return 3.0 * kappa; }

void local_shear_rates(const GrainsView& grains, std::span<const NeighbourPair> pairs_within_cutoff,
                       double kappa, std::vector<double>& rates_out) {
  assert(kappa > 0);
  const std::size_t n = grains.vx.size();
  std::vector<double> numerator(n, 0.0), denominator(n, 0.0);
  const double cutoff_squared = coarse_graining_cutoff(kappa) * coarse_graining_cutoff(kappa);
  const double inverse_two_kappa_squared = 1.0 / (2.0 * kappa * kappa);
  for (const NeighbourPair& p : pairs_within_cutoff) {
    const double distance_squared = p.dx * p.dx + p.dy * p.dy;
    if (distance_squared > cutoff_squared) continue;
    // w = exp(−|Δr|²/2κ²)
    const double weight = std::exp(-distance_squared * inverse_two_kappa_squared);
    // (u_i − u_j)(y_i − y_j) w and (y_i − y_j)² w, with y_i − y_j = −dy: symmetric in i ↔ j
    const double du = grains.vx[p.i] - grains.vx[p.j];
    const double shear_term = -du * p.dy * weight;
    const double height_term = p.dy * p.dy * weight;
    numerator[p.i] += shear_term, denominator[p.i] += height_term;
    numerator[p.j] += shear_term, denominator[p.j] += height_term;
  }
  rates_out.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    rates_out[i] = denominator[i] > 0 ? numerator[i] / denominator[i]
                                      : std::numeric_limits<double>::quiet_NaN();
}

void accumulate(GammaAccumulator& accumulator, std::span<const double> rates, double gamma_dot) {
  assert(gamma_dot > 0 && accumulator.bins_per_decade > 0 &&
         accumulator.log10_max > accumulator.log10_min);
  auto& a = accumulator;
  const double bins = std::round((a.log10_max - a.log10_min) * a.bins_per_decade);
  if (a.counts.empty()) a.counts.assign(static_cast<std::size_t>(bins), 0.0);
  for (double rate : rates) {
    if (!std::isfinite(rate)) continue;
    const double ratio = rate / gamma_dot;
    a.samples += 1;
    a.sum += ratio;
    a.sum_squares += ratio * ratio;
    // x = |Γ̇ − γ̇|/γ̇, bin k = floor(b (log10 x − log10_min))
    const double x = std::abs(ratio - 1.0);
    const double position = x > 0 ? (std::log10(x) - a.log10_min) * a.bins_per_decade : -1.0;
    if (position < 0) {
      a.below += 1;
    } else if (position >= bins) {
      a.above += 1;
    } else {
      a.counts[static_cast<std::size_t>(position)] += 1;
    }
  }
}

GammaHistogram histogram(const GammaAccumulator& accumulator) {
  const auto& a = accumulator;
  GammaHistogram h;
  const std::size_t bins = a.counts.size();
  h.edges.resize(bins + 1);
  for (std::size_t k = 0; k <= bins; ++k)
    h.edges[k] = std::pow(10.0, a.log10_min + static_cast<double>(k) / a.bins_per_decade);
  h.density.assign(bins, 0.0);
  if (!(a.samples > 0)) return h;
  for (std::size_t k = 0; k < bins; ++k)
    h.density[k] = a.counts[k] / (a.samples * (h.edges[k + 1] - h.edges[k]));
  return h;
}

double relative_mean(const GammaAccumulator& accumulator) {
  if (!(accumulator.samples > 0)) return std::numeric_limits<double>::quiet_NaN();
  return accumulator.sum / accumulator.samples;
}

double relative_spread(const GammaAccumulator& accumulator) {
  if (!(accumulator.samples > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double mean = accumulator.sum / accumulator.samples;
  // σ² = ⟨r²⟩ − ⟨r⟩², clamped at 0 against rounding
  const double variance = accumulator.sum_squares / accumulator.samples - mean * mean;
  return std::sqrt(std::max(variance, 0.0));
}

void accumulate_absolute(AbsoluteGammaSums& sums, std::span<const double> rates, double snapshot_rate) {
  for (double rate : rates) {
    if (!std::isfinite(rate)) continue;
    sums.values += 1;
    sums.sum += rate;
    sums.sum_squares += rate * rate;
  }
  sums.snapshots += 1;
  sums.rate_sum += snapshot_rate;
}

double spread_over_mean_rate(const AbsoluteGammaSums& sums) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(sums.values > 0) || !(sums.snapshots > 0)) return nan;
  // ⟨γ̇⟩ = Σ γ̇_s / n_s over the snapshots that entered
  const double mean_rate = sums.rate_sum / sums.snapshots;
  if (!(mean_rate > 0)) return nan;
  const double mean = sums.sum / sums.values;
  // δΓ̇ = sqrt(⟨Γ̇²⟩ − ⟨Γ̇⟩²) over grains and samples, clamped at 0 against rounding
  const double variance = sums.sum_squares / sums.values - mean * mean;
  return std::sqrt(std::max(variance, 0.0)) / mean_rate;
}

}  // namespace granular::engine::measure
