#pragma once
// When the transient is over: the tests a window of the transient's samples must pass before
// measuring starts (DESIGN.md §2, README "Protocol").
#include <span>
#include <string>

#include "engine/results.hpp"

namespace granular::engine::statistics {

// Two means agree when they differ by at most kSteadyAgreement combined standard errors (about
// 95 % two-sided for Gaussian errors), or by at most the test's tolerance (below which a drift
// does not matter for any reported figure).
inline constexpr double kSteadyAgreement = 2.0;
// The walls balance when |μ_top − μ_bot| <= max(kSteadyAgreement σ, kWallBalanceTolerance,
// the momentum bound below).
inline constexpr double kWallBalanceTolerance = 0.02;

// A shift of the gap below this (in d) is not a drift, whatever its error: half the free wall's
// δH ≈ 0.1 d (the paper's, at every S and I). While the transient's wall brake is on, the gap's
// own spread is damped, and in a small cell (200 grains, H 10) its slow wandering of 0.02-0.05 d
// per half window then read as a drift for more than 10 strain.
inline constexpr double kGapDriftTolerance = 0.05;

// The samples of the last window of the transient, oldest first, all of the same length.
struct TransientWindow {
  std::span<const double> mu_top, mu_bot;  // μ at each wall
  std::span<const double> H, phi;          // gap and bulk packing fraction
  std::span<const double> slip_top, slip_bottom;
  std::span<const double> inertial;  // measured (bulk) I
  // The grains' total x momentum at each sample, the window's duration T and the load P W: over
  // the window the walls' imbalance is exactly ΔP_x / (T P W), so a flow whose mean velocity only
  // fluctuates shows an imbalance up to ~2 sqrt(2) σ(P_x) / (T P W) (large at high I, where a
  // 2-strain window is short in time), σ the spread of P_x about its linear trend (a trend is an
  // acceleration, not a fluctuation). The block error of μ_top − μ_bot does not see this bound.
  std::span<const double> momentum;
  double duration = 0, load = 0;
};

struct SteadyVerdict {
  bool steady = false;
  std::string reason;  // the first test that failed, or a summary of the passing ones
};

// steady iff, in this order,
//   walls:  the momentum balance holds: d = μ_top − μ_bot over the window has
//           |d̄| <= max(kSteadyAgreement e(d̄), kWallBalanceTolerance,
//                      kSteadyAgreement sqrt(2) σ(P_x) / (T P W)) (block-averaged e; σ(P_x)
//           the spread of P_x about its least-squares line);
//   drift:  for H, φ, slip_top, slip_bottom and I the two halves of the window agree:
//           |x̄₁ − x̄₂| <= max(kSteadyAgreement sqrt(e₁² + e₂²), tolerance), with the tolerances
//           H: max(1e-3 H̄, σ_H, kGapDriftTolerance), φ: max(1e-3, σ_φ) (σ the samples' spread about their
//           least-squares line in the window: H and φ wander slowly, and a shift below that
//           spread is not a drift), slip: 0.01, I: 0.01 Ī.
// Fewer than 8 samples is never steady.
SteadyVerdict check_steady_state(const TransientWindow& window);

// Whether a measured I is off its target: by more than `tolerance` relative to the target AND by
// more than `significance` of its standard error. A noisy estimate is not off: at I = 0.003 a
// 2-strain window knows I to about 9 %, and a 2 % test on it alone corrects V after noise. An
// estimate without an error (NaN, too few samples) is never off.
bool rate_off_target(const Estimate& measured, double target, double tolerance, double significance);

}  // namespace granular::engine::statistics
