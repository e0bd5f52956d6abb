#pragma once
// When a run's record is steady (issue 22; README "Protocol"). Every sample is kept from the end
// of the braked transient (transient_strain) on. Where the steady part begins is decided from the
// whole record so far, afterwards, per statistic, by Chodera's rule (equilibration.hpp); the run
// measures from the latest of the statistics it stops on. The part kept then passes one physical
// test: the walls' momentum balance and no systematic compaction, each judged with an effect
// size that matters, together at a stated false-alarm rate.
#include <cstddef>
#include <span>
#include <string>

#include "engine/results.hpp"

namespace granular::engine::statistics {

// Chodera's rule runs on the means of at most kTruncationBatches equal batches of the record (a
// batch is far shorter than the correlation time of the slow statistics, so the batch means keep
// the transient's shape; on the raw record the rule costs O(n²) per candidate start), and keeps at
// least kMinSteadyBatches batches after the start.
inline constexpr std::size_t kTruncationBatches = 256;
inline constexpr std::size_t kMinSteadyBatches = 8;

struct SteadyStart {
  std::size_t start = 0;     // the first sample of the steady part, in the record's samples
  std::size_t deciding = 0;  // the series (index into the input) whose start was the latest
  // The data's start was later than allowed: by `latest` (max_transient_strain) or by half the
  // record.
  enum class Cap { none, latest, half } capped = Cap::none;
};

// Each series' own steady start is the earliest t0 whose n_eff(t0) is within 1/sqrt(n_eff) of
// Chodera's maximum (half the estimate's own error: see steady_state.cpp). The latest of the series' own steady
// starts, at most `latest` and at most n/2 (the steady part
// keeps at least half the record). Every series has the same length n (the record); with fewer
// than 2 kMinSteadyBatches samples the start is 0.
SteadyStart steady_start(std::span<const std::span<const double>> series, std::size_t latest);

// The physical test's two parts share a false-alarm rate of kSteadyFalseAlarm for a steady flow
// with Gaussian errors: each is a two-sided test at 1 − (1 − 0.05)^(1/2) = 2.53 %, i.e. at
// kSteadySigmas = Φ⁻¹(1 − 0.0253/2) = 2.237 standard errors (Šidák).
inline constexpr double kSteadyFalseAlarm = 0.05;
inline constexpr double kSteadySigmas = 2.237;
// A compaction (or dilation) of the gap over the window smaller than this fraction of the gap's
// own spread δH does not matter: δH is a reported statistic and the shift is within it.
inline constexpr double kCompactionEffect = 0.5;

// The steady part of the record, oldest first, all of one length.
struct SteadyWindow {
  std::span<const double> mu_top, mu_bot;  // μ at each wall
  std::span<const double> H;               // gap
  // The grains' total x momentum at each sample, the window's duration T and the load P W: over
  // the window the walls' imbalance is exactly ΔP_x / (T P W), so a flow whose mean velocity only
  // fluctuates shows an imbalance up to ~ sqrt(2) σ(P_x) / (T P W) (large at high I, where a
  // window is short in time), σ the spread of P_x about its linear trend. The block error of
  // μ_top − μ_bot does not see this bound.
  std::span<const double> momentum;
  double duration = 0, load = 0;
  // The imbalance that matters: the walls' μ differ by d, so μ = (μ_top + μ_bot)/2 is uncertain
  // by about d/2; an imbalance below twice μ's own error changes μ by less than that error.
  double wall_effect = 0;
};

struct SteadyVerdict {
  bool steady = false;
  std::string reason;  // the part that failed with its numbers, or a summary of both
};

// steady iff both
//   walls:      d = μ_top − μ_bot has |d̄| <= max(z e(d̄), z sqrt(2) σ(P_x) / (T P W), wall_effect),
//               e(d̄) the block-averaged error (block_average.hpp);
//   compaction: the least-squares drift of H over the window, Δ = b (n − 1), has
//               |Δ| <= max(z e(Δ), kCompactionEffect δH), e(Δ) from the slope's error with the
//               residuals' statistical inefficiency g (equilibration.hpp): e(b)² = g s² / Σ(k − k̄)²,
//               δH the spread of H about its line;
// with z = kSteadySigmas. Fewer than 8 samples is never steady.
SteadyVerdict check_steady_window(const SteadyWindow& window);

// The least-squares slope of x_k against k (per sample); 0 for fewer than 2 samples.
double trend_slope(std::span<const double> x);

}  // namespace granular::engine::statistics
