#pragma once
// The paper's local shear rate Γ̇ (Favier de Coulomb et al. 2017, Eq. "Gamma", after Bouzid et
// al. 2015) and the statistics of its distribution.
#include <cstdint>
#include <span>
#include <vector>

#include "engine/measure/snapshot.hpp"
#include "engine/results.hpp"

namespace granular::engine::measure {

// Gaussian truncation radius: pairs farther apart than 3κ carry weight < exp(−4.5) ≈ 1 %.
double coarse_graining_cutoff(double kappa);

// Γ̇ at every free grain i (x horizontal, y across the gap, u the x velocity):
//
//            Σ_j (u_i − u_j)(y_i − y_j) exp(−|Δr|²/2κ²)
//   Γ̇_i = ───────────────────────────────────────────────
//              Σ_j (y_i − y_j)² exp(−|Δr|²/2κ²)
//
// with the Gaussian truncated at coarse_graining_cutoff(κ) (pairs beyond it are ignored, so the
// caller may pass a superset). Each unordered pair (i, j) is given ONCE with Δr = r_j − r_i
// (periodic image resolved); both terms are symmetric in i ↔ j, so the pair adds the same
// amounts to the sums of i and of j. Only free grains enter (walls have no u_j in the paper's
// sum over the N grains). A grain with no neighbour off its own height (zero denominator) gets
// NaN, which accumulate() skips. rates_out is resized to the number of grains.
void local_shear_rates(const GrainsView& grains, std::span<const NeighbourPair> pairs_within_cutoff,
                       double kappa, std::vector<double>& rates_out);

// Running statistics of x = |Γ̇ − γ̇|/γ̇ over grains and samples. Plain data (checkpointable).
// Bins are logarithmic: bin k covers [10^(log10_min + k/b), 10^(log10_min + (k+1)/b)), b bins per
// decade; values below the range (including x = 0) go to `below`, above it to `above`.
struct GammaAccumulator {
  double log10_min = -3.0, log10_max = 3.0;
  int bins_per_decade = 10;
  std::vector<double> counts;       // sized on first use
  double below = 0, above = 0;      // out of range
  double samples = 0;               // all accumulated values, in range or not
  double sum = 0, sum_squares = 0;  // of Γ̇/γ̇, for the mean and the spread
};

// Adds every finite rate of one snapshot; gamma_dot is the reference shear rate γ̇ (> 0): the
// simulation passes the snapshot's measured bulk rate, so that x measures the departure from
// the shear the grains actually undergo, not from the target.
void accumulate(GammaAccumulator& accumulator, std::span<const double> rates, double gamma_dot);

// The seed's normalisation of Γ̇ (its § "Local shear rate distribution": "rescaled by γ̇ […] By
// construction, its time average is everywhere equal to γ̇"): Γ̇ in absolute units over the
// bulk grains and the samples, every sample's snapshot included (one sheared backwards too), and
// the snapshots' measured bulk rates, so that the spread is divided by the flow's mean rate, not
// by each snapshot's own. Plain data (checkpointable).
struct AbsoluteGammaSums {
  double values = 0;                // finite Γ̇ accumulated, over grains and samples
  double sum = 0, sum_squares = 0;  // of Γ̇
  double snapshots = 0;             // samples accumulated
  double rate_sum = 0;              // of the snapshots' measured bulk rates γ̇_s
};

// Adds the finite rates of one snapshot and its measured bulk rate (any sign).
void accumulate_absolute(AbsoluteGammaSums& sums, std::span<const double> rates, double snapshot_rate);

// δΓ̇/⟨γ̇⟩ = sqrt(⟨Γ̇²⟩ − ⟨Γ̇⟩²) / (Σ γ̇_s / n_s); NaN without values or with a mean rate ≤ 0.
double spread_over_mean_rate(const AbsoluteGammaSums& sums);

// p.d.f. of x: density[k] = counts[k] / (samples · (edges[k+1] − edges[k])), so that the
// integral over the range is the fraction of values in range (1 minus the out-of-range share).
GammaHistogram histogram(const GammaAccumulator& accumulator);

// δΓ̇/γ̇ = std(Γ̇)/γ̇ = sqrt(⟨(Γ̇/γ̇)²⟩ − ⟨Γ̇/γ̇⟩²) over all accumulated values; NaN if none.
double relative_spread(const GammaAccumulator& accumulator);

// ⟨Γ̇⟩/γ̇ over all accumulated values (≈ 1 by construction in steady shear); NaN if none.
double relative_mean(const GammaAccumulator& accumulator);

}  // namespace granular::engine::measure
