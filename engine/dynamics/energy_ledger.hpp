#pragma once
// The energy taken by the dashpots and friction in one step, at full-step velocities.
//
// Velocity Verlet changes the kinetic energy by exactly F_n·v_n dt per step (v_n the full-step
// velocity, after the second half kick), but the pair loop only knows the half-step velocity
// v_{n−½} = v_n − F_n dt/2m. Its dissipation estimate (F_n − k δ) δ̇_{n−½} + friction is therefore
// O(ζ ω dt) off (about 1 % at dt = t_c/50). The correction is linear in the velocity change
// Δv_i = F_i dt/2m_i, Δω_i = τ_i dt/2I_i, so it reduces to per-body sums (DissipativeForces):
//   ΔD = dt Σ_i (U_i · Δv_i + A_i Δω_i),
// with U_i = Σ_c ±[(F_n − k_n δ) n + F_t t] (+ for the contact's grain i, − for j) and
// A_i = Σ_c F_t a_i (a the lever arm).
#include "engine/system.hpp"

namespace granular::engine {

// ΔD of the last step; call after the second half kick, forces of the step still in place.
inline double dissipation_correction(const System& s) {
  const Bodies& b = s.bodies;
  const DissipativeForces& d = s.dissipative;
  const double half_dt = 0.5 * s.constants.dt;
  double correction = 0;
  for (int i = 0; i < s.grains(); ++i) {
    correction += (d.x[i] * b.fx[i] + d.y[i] * b.fy[i]) * b.inverse_mass[i] * half_dt +
                  d.torque[i] * b.torque[i] * b.inverse_inertia[i] * half_dt;
  }
  return correction * s.constants.dt;
}

}  // namespace granular::engine
