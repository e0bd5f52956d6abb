#pragma once
// The work done in one step by the non-stored part of the contact forces (dashpots and
// friction), at full-step velocities.
//
// Velocity Verlet changes the kinetic energy by F·v dt per step with v the full-step velocity
// (after the second half kick), but the pair loop only sees the half-step velocity v_{n+½}; a
// dissipation evaluated there is O(ζ ω dt) off (about 1 % at dt = t_c/50). The work of a
// contact's non-stored force w = (F_n − k_n δ) n + F_t t (on j; −w on i) is linear in the
// velocities, so it is summed per body in the pair loop (U_i = Σ_c ±w, + for the contact's
// grain i) and evaluated here, once the full-step velocities are known:
//   D = dt Σ_i (U_i · v_i + A_i ω_i),   A_i = Σ_c a_i F_t = −τ_i
// (friction is the only torque). D includes the work friction's force puts into the
// tangential springs; that part is stored, not dissipated, and it cancels against the springs'
// energy in the energy balance (Simulation's results, energy_balance_residual).
#include "engine/system.hpp"

namespace granular::engine {

// D of the last step; call after the second half kick, forces of the step still in place.
inline double non_stored_work(const System& s) {
  const Bodies& b = s.bodies;
  const DissipativeForces& u = s.dissipative;
  double power = 0;
  for (int i = 0; i < s.grains(); ++i)
    power += u.x(i) * b.vx[i] + u.y(i) * b.vy[i] - b.torque[i] * b.omega[i];
  // Wall grains do not rotate; the bottom wall is at rest and the top wall moves as one body.
  double top_x = 0, top_y = 0;
  for (int body = s.first_top(); body < s.body_count(); ++body) {
    top_x += u.x(body);
    top_y += u.y(body);
  }
  power += top_x * s.top.vx + top_y * s.top.vy;
  return power * s.constants.dt;
}

}  // namespace granular::engine
