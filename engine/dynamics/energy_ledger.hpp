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
#include "engine/dynamics/integrator.hpp"
#include "engine/system.hpp"

namespace granular::engine {

// The top walls' part of D, once the grains' part is in `power`.
inline double add_top_wall_work(const System& s, double power) {
  const DissipativeForces& u = s.dissipative;
  // Wall grains do not rotate; the bottom wall is at rest and the top wall moves as one body.
  double top_x = 0, top_y = 0;
  for (int body = s.first_top(); body < s.body_count(); ++body) {
    top_x += u.x[body];
    top_y += u.y[body];
  }
  power += top_x * s.top.vx + top_y * s.top.vy;
  return power * s.constants.dt;
}

// D of the last step; call after the second half kick, forces of the step still in place.
inline double non_stored_work(const System& s) {
  const Bodies& b = s.bodies;
  const DissipativeForces& u = s.dissipative;
  double power = 0;
  for (int i = 0; i < s.grains(); ++i)
    power += u.x[i] * b.vx[i] + u.y[i] * b.vy[i] - b.torque[i] * b.omega[i];
  return add_top_wall_work(s, power);
}

// The grains' part of half_kick_and_non_stored_work. Restrict parameters (gcc 12 honours no
// restrict locals), so that the kick vectorizes without run-time alias checks.
template <bool Frictional>
double kick_grains_and_sum_power(int n, double half_dt, double* __restrict vx, double* __restrict vy,
                                 double* __restrict omega, const double* __restrict fx, const double* __restrict fy,
                                 const double* __restrict torque, const double* __restrict inverse_mass,
                                 const double* __restrict inverse_inertia, const double* __restrict ux,
                                 const double* __restrict uy) {
  double power = 0;
  for (int i = 0; i < n; ++i) {
    vx[i] += fx[i] * inverse_mass[i] * half_dt;
    vy[i] += fy[i] * inverse_mass[i] * half_dt;
    if constexpr (Frictional) omega[i] += torque[i] * inverse_inertia[i] * half_dt;
    power += ux[i] * vx[i] + uy[i] * vy[i] - torque[i] * omega[i];
  }
  return power;
}

// The step's second half kick and then its D, the same values as half_kick<Frictional> followed
// by non_stored_work, in one pass over the grains: each grain is kicked and its term added to the
// sum right away, in grain order as there. The sum is a serial chain of additions (its order is
// the result's); in the kick's loop it runs alongside the kick's independent work instead of
// alone after it.
template <bool Frictional>
double half_kick_and_non_stored_work(System& s) {
  Bodies& b = s.bodies;
  const DissipativeForces& u = s.dissipative;
  const double power = kick_grains_and_sum_power<Frictional>(
      s.grains(), 0.5 * s.constants.dt, b.vx.data(), b.vy.data(), b.omega.data(), b.fx.data(), b.fy.data(),
      b.torque.data(), b.inverse_mass.data(), b.inverse_inertia.data(), u.x.data(), u.y.data());
  half_kick_top_wall(s);
  return add_top_wall_work(s, power);
}

}  // namespace granular::engine
