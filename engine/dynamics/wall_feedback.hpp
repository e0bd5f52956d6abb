#pragma once
// The seed's top wall (wall_control pressure_feedback): "The vertical position of the top wall
// is adjusted at each time-step to keep the confining pressure P constant". Read as a wall
// without inertia whose position each step moves by a first-order feedback on the pressure
// error,
//   ΔH = dt (P_wall − P) W / ζ_w,   P_wall = F_y / W (the grains' force on it),
// beside ours, a massive body under the load P W (README, "Protocol").
#include "engine/parameters.hpp"
#include "engine/system.hpp"

namespace granular::engine {

// The gain: ζ_w = (W/d) sqrt(k_n m̄), the impedance sqrt(k_n m) of a column of grains in contact
// per column under the wall (W/d of them), m̄ the mean mass of the free grains. Why this one:
// - it keeps P "at each time step" as fast as the grains can: a force error on the wall's own
//   contacts (stiffness ~ k_n per column) relaxes in ζ_w/(k_n W/d) = sqrt(m/k_n) = t_c/π, a third
//   of a contact time, and the gap's load (the layer's stiffness k_n (W/d)/(H/d), the columns'
//   springs in series) in (H/d) sqrt(m/k_n), the time a compression wave takes to cross the
//   layer: no control can restore the load on the bottom faster than the layer carries it;
// - a dashpot of the column's impedance absorbs a compression wave that reaches it without
//   reflecting it, so the wall neither rings (it has no mass) nor sends the grains' collisions
//   back into the layer;
// - it is stable with a wide margin: the explicit update multiplies a local error by
//   1 − dt k_wall/ζ_w per step, k_wall ≈ 2 k_n W/d (two contacts per wall grain), i.e.
//   1 − 2 dt sqrt(k_n/m) ≈ 1 − 0.07 at dt_fraction 0.02 (and 1 − 0.36 at its bound 0.1), far
//   from the limit dt k_wall/ζ_w < 2.
// A smaller gain (a faster wall) would track the load's error within fewer steps but move the
// wall faster than the grains under it can follow; a larger one lags the dilatancy of the flow
// (the lag in strain is γ̇ (H/d) sqrt(m/k_n) = (H/d) I/sqrt(S): 0.008–0.25 for H 25, S 100,
// I 0.003–0.1). The gain is not neutral for δH: what it does, measured against ours on the same
// packings, is in docs/results/dH_wall_control.md.
// wall_feedback_time τ scales it (ζ_w × τ, every relaxation time above × τ): validate() keeps
// τ >= 3 dt sqrt(k_n/m), where a local error still relaxes monotonically (factor >= 0).
double pressure_feedback_gain(const System& system, double wall_feedback_time);

// From the start of shear: ζ_w on the top wall for wall_control pressure_feedback, 0 (the
// inertial wall) otherwise. Preparation is always under the inertial wall, so that both walls
// shear the same packing.
void apply_wall_control(System& system, const RunParameters& parameters);

}  // namespace granular::engine
