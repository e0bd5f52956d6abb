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
#include <cstring>

#include "engine/dynamics/integrator.hpp"
#include "engine/lanes.hpp"
#include "engine/system.hpp"

namespace granular::engine {

// The top wall's grains' non-stored forces, summed: wall grains do not rotate; the bottom wall is
// at rest and the top wall moves as one body, so its part of D/dt is this sum times the wall's
// velocity.
struct TopWallForce {
  double x = 0, y = 0;
};
inline TopWallForce top_wall_non_stored_force(const System& s) {
  TopWallForce sum;
  for (int body = s.first_top(); body < s.body_count(); ++body) {
    sum.x += s.dissipative.x(body);
    sum.y += s.dissipative.y(body);
  }
  return sum;
}

// D/dt of the last step; call after the second half kick, forces of the step still in place.
// The definition; the recorded step computes it with its second half kick
// (half_kick_and_non_stored_power below), the same bits. D/dt, not D: the record's ledger
// multiplies by dt in its own sum (RecordLedger::add_non_stored_work), one fused multiply-add.
inline double non_stored_power(const System& s) {
  const Bodies& b = s.bodies;
  const DissipativeForces& u = s.dissipative;
  double power = 0;
  for (int i = 0; i < s.grains(); ++i)
    power += u.x(i) * b.vx[i] + u.y(i) * b.vy[i] - b.torque[i] * b.omega[i];
  const TopWallForce top = top_wall_non_stored_force(s);
  return power + (top.x * s.top.vx + top.y * s.top.vy);
}

// The second half kick and D/dt of the step in one pass over the grains: the operations of
// half_kick<Frictional> then non_stored_power, each lane the scalar one, and D's terms summed grain
// after grain as there, so the same bits; the one pass saves reloading the velocities and
// overlaps the sum's serial additions with the kick's independent work.
template <bool Frictional>
double half_kick_and_non_stored_power(System& s) {
  Bodies& b = s.bodies;
  const int n = s.grains();
  const double half_dt = 0.5 * s.constants.dt;
  const Lanes half_dt4 = {half_dt, half_dt, half_dt, half_dt};
  double* __restrict vx = b.vx.data();
  double* __restrict vy = b.vy.data();
  double* __restrict omega = b.omega.data();
  const double* __restrict fx = b.fx.data();
  const double* __restrict fy = b.fy.data();
  const double* __restrict torque = b.torque.data();
  const double* __restrict inverse_mass = b.inverse_mass.data();
  const double* __restrict inverse_inertia = b.inverse_inertia.data();
  const double* __restrict u = s.dissipative.xy.data();
  double power = 0;
  int i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    Lanes v_x, v_y, spin, f_x, f_y, tau, mass_inverse, ledger_low, ledger_high;
    std::memcpy(&v_x, vx + i, sizeof v_x);
    std::memcpy(&v_y, vy + i, sizeof v_y);
    std::memcpy(&f_x, fx + i, sizeof f_x);
    std::memcpy(&f_y, fy + i, sizeof f_y);
    std::memcpy(&tau, torque + i, sizeof tau);
    std::memcpy(&mass_inverse, inverse_mass + i, sizeof mass_inverse);
    std::memcpy(&spin, omega + i, sizeof spin);
    v_x += f_x * mass_inverse * half_dt4;
    v_y += f_y * mass_inverse * half_dt4;
    std::memcpy(vx + i, &v_x, sizeof v_x);
    std::memcpy(vy + i, &v_y, sizeof v_y);
    if constexpr (Frictional) {
      Lanes inertia_inverse;
      std::memcpy(&inertia_inverse, inverse_inertia + i, sizeof inertia_inverse);
      spin += tau * inertia_inverse * half_dt4;
      std::memcpy(omega + i, &spin, sizeof spin);
    }
    // U of the four grains: x0 y0 x1 y1 | x2 y2 x3 y3, taken apart into x0..x3 and y0..y3
    std::memcpy(&ledger_low, u + 2 * i, sizeof ledger_low);
    std::memcpy(&ledger_high, u + 2 * i + 4, sizeof ledger_high);
    const Lanes u_x = __builtin_shuffle(ledger_low, ledger_high, LaneIndex{0, 2, 4, 6});
    const Lanes u_y = __builtin_shuffle(ledger_low, ledger_high, LaneIndex{1, 3, 5, 7});
    const Lanes term = u_x * v_x + u_y * v_y - tau * spin;
    for (int lane = 0; lane < kLanes; ++lane) power += term[lane];
  }
  for (; i < n; ++i) {
    vx[i] += fx[i] * inverse_mass[i] * half_dt;
    vy[i] += fy[i] * inverse_mass[i] * half_dt;
    if constexpr (Frictional) omega[i] += torque[i] * inverse_inertia[i] * half_dt;
    power += u[2 * i] * vx[i] + u[2 * i + 1] * vy[i] - torque[i] * omega[i];
  }
  half_kick_top_wall(s);
  const TopWallForce top = top_wall_non_stored_force(s);
  return power + (top.x * s.top.vx + top.y * s.top.vy);
}

}  // namespace granular::engine
