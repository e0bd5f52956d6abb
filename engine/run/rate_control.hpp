#pragma once
// The top wall's speed V over the shear (README, "Protocol"): shear starts from the affine flow
// under the braked wall, V = c I ⟨H⟩ through the transient, the brake is released once the layer
// has settled, and from then on the rate hold keeps the bulk's measured I on the target. Every
// change of V gives the free grains the matching affine increment.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/parameters.hpp"
#include "engine/system.hpp"

namespace granular::engine::run {

// From the end of the braked transient on, V is held on the target by an integral control: after
// every kRateHoldStrain of samples V → V (I/Ī_window)^kRateHoldGain, the factor within
// [1/kRateHoldStep, kRateHoldStep]. It also takes up the slip at the walls that the transient's
// V = c I ⟨H⟩ leaves (10-30 % at low I), within about 2 strain, which the truncation then leaves
// out (engine ≤ 10 corrected it in the transient's steady test, which at low I rarely passed;
// issue 22). 0.25 strain, measured on the demo's 16 runs (N 400, H 20, 30 strain): windows of 0.5
// strain left the slip's wander uncorrected within them (2 runs 5.6-6.2 % off their I, 9 of 16
// converged), 0.25 delivered all 16 within 3.1 % (12 converged), and 0.1 as well (15 converged)
// but its jitter of V raised δE_k by up to 40 % and δH by 30 % at I 0.027.
inline constexpr double kRateHoldGain = 0.5;
inline constexpr double kRateHoldStep = 1.1;
inline constexpr double kRateHoldStrain = 0.25;
// The transient's wall brake in units of P W / (γ̇ d) (critical damping of the layer's
// breathing, measured: see transient_wall_drag).
inline constexpr double kTransientWallDamping = 1.0;
// The brake is released (and the record starts) once transient_strain is done and the layer has
// stopped dilating or compacting: H's least-squares slope over the last kSettleStrain of the
// transient (at most transient_strain) within kSettledSlope d per unit strain, i.e. the brake
// carries at most 10 % of the load on average (its force is c dH/dt = P W dH/dγ). Released while
// the layer still dilates, the free wall overshoots and the gap rings for tens of strain: at S 200,
// I 0.2, N 2000 released at strain 2 (H rising 1.5 d per strain) the gap went 50.1 → 52.8 → 49.8 d
// over the next 8 strain, and no part of a 10-strain run was steady (issue 22). A layer that has
// not settled by half of max_strain (or by max_transient_strain) is released there, so that half
// the run is recorded.
inline constexpr double kSettleStrain = 1.0;
inline constexpr double kSettledSlope = 0.1;

// What the rate control keeps between samples (checkpointed with the run).
struct RateControl {
  // c of V = c I ⟨H⟩: 1 from a cold start, the source's from a warm start; the rate hold's
  // factors multiply it.
  double correction = 1;
  // The gap during the transient, for V = c I ⟨H⟩ and the brake's release.
  std::vector<double> transient_H;
  // When and why the transient's wall brake was released (empty with the truncation off).
  std::string brake_note;
};

// During the transient only, the top wall's vertical motion is braked by c = P W / (γ̇ d): a
// wall rising one diameter per unit strain costs the whole load. Without it the layer and the
// pressure-controlled wall ring after the start: at S 1000, I 0.2 (N 500, H 25) H swings
// between 25.4 and 28.5 d with a period of about 4 strain and is still ringing after 15 strain
// (φ 0.72-0.79); with c = k P W / (γ̇ d), k = 0.1 still rings, k = 1 settles within 3 strain
// without overshoot and k = 3 creeps for 6 (docs/results/steady_state.md, section 5).
// Measuring starts with the drag off, so δH and every statistic are those of the free wall.
double transient_wall_drag(double load, double target_rate);

// Shear starts from the flow it will have, not from rest: the top wall moves at V = I H under
// its brake, and every free grain gets the affine velocity on top of its fluctuation, and (with
// friction) the mean spin of simple shear. From rest, the top wall's jump to V drives a shock
// into the top layer (overlaps of 0.5 r within 0.007 strain at S = 20) and momentum must diffuse
// across the gap, which takes tens of strain at H = 50 (docs/results/steady_state.md).
void start_braked_shear(System& system, double target_rate, double load, bool frictional);

// Adds the simple shear of wall speed dV to every free grain's velocity.
void add_affine_flow(System& system, double wall_speed, bool frictional);

// V → V' for the top wall and its grains, and u(y) += (V' − V)(y − y_bottom)/H for the free
// grains, so that the grains' momentum keeps up with the walls.
void change_wall_speed(System& system, double speed, bool frictional);

// The samples of the transient's mean gap: the last transient_strain of strain (at least one).
std::size_t transient_window_samples(const RunParameters& parameters);

// During the transient V = c I ⟨H⟩, ⟨H⟩ over the later half of the transient's samples (at most
// one window); nullopt before the first sample. The grains get the affine increment of every
// change of V: without it a dilating layer (H grows by ~8 % at I = 0.2) leaves the grains'
// momentum behind the faster wall, and the walls' imbalance pays that deficit back only over tens
// of strain, which showed as a top wall slipping 3-8 x more than the bottom one (the asymmetry
// moved to the bottom wall when the bottom was the moving one: docs/results/steady_state.md,
// section 8).
std::optional<double> transient_wall_speed(const RateControl& control, const RunParameters& parameters);

// dH/dγ over the last kSettleStrain of the transient (at most all of it), by least squares.
double gap_slope_per_strain(std::span<const double> transient_H, const RunParameters& parameters);

// The end of the braked transient at this sample (see kSettledSlope): nullopt while it goes on,
// else the note that says when and why (empty with the truncation off, max_transient_strain 0,
// where the record starts at transient_strain).
std::optional<std::string> brake_release(double strain, std::span<const double> transient_H,
                                         const RunParameters& parameters);

// The samples of one window of the rate hold: kRateHoldStrain of strain (at least one).
std::size_t hold_window_samples(double sample_strain);

// While recording, V is held on the target (see kRateHoldGain): after every window of samples
// V is rescaled by (I/Ī_window)^gain. The factor once the record's measured I (its last sample
// included) closes a window with a positive mean, nullopt otherwise.
std::optional<double> rate_hold_factor(std::span<const double> recorded_I, double target_rate, double sample_strain);

// V → factor·V, and c with it (the rate hold); the grains get the affine increment, so the flow
// goes on steady and the samples are kept. Returns the kinetic energy that increment gave the
// grains, which the record books as external work (the energy balance's W_hold).
double rescale_wall_speed(System& system, RateControl& control, double factor, bool frictional);

}  // namespace granular::engine::run
