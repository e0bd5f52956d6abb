#pragma once
// The one pair loop: contact forces (and torques when frictional) of every pair in the Verlet
// list, from the stateless laws of engine/contact/. Frictional = false (μp = 0) compiles to a
// kernel without tangential springs, torques or rotation. The observer sees each force-carrying
// contact; the default one does nothing and compiles away (it is used only at sample steps).
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/contact/cundall_strack.hpp"
#include "engine/contact/normal_spring_dashpot.hpp"
#include "engine/system.hpp"

namespace granular::engine {

struct ContactRecord {
  int i, j;
  double nx, ny, dx, dy;  // unit normal i -> j, and r_j − r_i
  double fn, ft, overlap;
  double spring;          // tangential ξ after the step
  bool sliding;
};

struct IgnoreContacts {
  void operator()(const ContactRecord&) const {}
};

struct PairLoopTotals {
  double dissipated_normal = 0;      // energy taken by the dashpots this step
  double dissipated_tangential = 0;  // energy taken by friction this step
  double worst_overlap_excess = -std::numeric_limits<double>::infinity();  // max δ − limit·r_min
};

// Accounting = true also collects, per body, what engine/dynamics/energy_ledger.hpp needs to
// evaluate the dissipation at full-step velocities (used while measuring the energy balance).
template <bool Frictional, bool Accounting = false, class Observer = IgnoreContacts>
PairLoopTotals contact_forces(System& s, Observer&& observe = {}) {
  const Constants& c = s.constants;
  Bodies& b = s.bodies;
  const contact::NormalSpringDashpot normal{c.kn};
  const contact::CundallStrack tangential{c.kt, c.friction, c.dt};

  const int bodies = s.body_count();
  std::fill_n(b.fx.begin(), bodies, 0.0);
  std::fill_n(b.fy.begin(), bodies, 0.0);
  if constexpr (Frictional) std::fill_n(b.torque.begin(), bodies, 0.0);
  DissipativeForces& ledger = s.dissipative;
  if constexpr (Accounting) {
    ledger.x.assign(bodies, 0.0);
    ledger.y.assign(bodies, 0.0);
    ledger.torque.assign(bodies, 0.0);
  }

  const double* __restrict x = b.x.data();
  const double* __restrict y = b.y.data();
  const double* __restrict vx = b.vx.data();
  const double* __restrict vy = b.vy.data();
  const double* __restrict omega = b.omega.data();
  const double* __restrict radius = b.radius.data();
  double* __restrict fx = b.fx.data();
  double* __restrict fy = b.fy.data();
  double* __restrict torque = b.torque.data();
  const std::int32_t* __restrict pi = s.pairs.i.data();
  const std::int32_t* __restrict pj = s.pairs.j.data();
  const double* __restrict damping = s.pairs.damping.data();
  double* __restrict spring = s.pairs.spring.data();
  const double width = c.width, half_width = 0.5 * c.width;

  PairLoopTotals totals;
  double dissipated_normal = 0, dissipated_tangential = 0;
  double worst_excess = totals.worst_overlap_excess;
  const std::size_t pairs = s.pairs.i.size();
  for (std::size_t k = 0; k < pairs; ++k) {
    const int i = pi[k], j = pj[k];
    double dx = x[j] - x[i];
    dx = dx > half_width ? dx - width : (dx < -half_width ? dx + width : dx);
    const double dy = y[j] - y[i];
    const double reach = radius[i] + radius[j];
    const double r2 = dx * dx + dy * dy;
    if (r2 >= reach * reach) {
      // The pair separated: its history ends.
      if constexpr (Frictional) spring[k] = 0.0;
      continue;
    }
    const double r = std::sqrt(r2);
    const double nx = dx / r, ny = dy / r;
    const double overlap = reach - r;
    worst_excess = std::max(worst_excess, overlap - c.overlap_limit * std::min(radius[i], radius[j]));

    const double vrx = vx[j] - vx[i], vry = vy[j] - vy[i];
    // δ̇ = −(v_j − v_i)·n
    const double overlap_rate = -(vrx * nx + vry * ny);
    const double fn = normal.force(overlap, overlap_rate, damping[k]);
    dissipated_normal += normal.dissipated_power(fn, overlap, overlap_rate);
    double force_x = fn * nx, force_y = fn * ny;  // on j

    double ft = 0.0;
    bool sliding = false;
    double arm_i = 0.0, arm_j = 0.0;
    if constexpr (Frictional) {
      // Lever arms to the contact point (LAMMPS pair granular): R − δ/2.
      arm_i = radius[i] - 0.5 * overlap;
      arm_j = radius[j] - 0.5 * overlap;
      // v_t = (v_j − v_i)·t − (a_i ω_i + a_j ω_j), t = (−n_y, n_x)
      const double tangential_velocity = (-vrx * ny + vry * nx) - (arm_i * omega[i] + arm_j * omega[j]);
      const double old_spring = spring[k];
      const contact::TangentialResult t = tangential.update(old_spring, tangential_velocity, fn);
      spring[k] = t.spring;
      ft = t.force;
      sliding = t.sliding;
      // Friction's dissipation: −F_t v_t dt minus the change of the spring's energy.
      dissipated_tangential += -ft * tangential_velocity * c.dt -
                               (tangential.energy(t.spring) - tangential.energy(old_spring));
      force_x -= ft * ny;
      force_y += ft * nx;
      // τ = r × F with r = ±a n and F = ±F_t t: both grains get −a F_t.
      torque[i] -= arm_i * ft;
      torque[j] -= arm_j * ft;
    }
    fx[i] -= force_x;
    fy[i] -= force_y;
    fx[j] += force_x;
    fy[j] += force_y;
    if constexpr (Accounting) {
      // w = (F_n − k_n δ) n + F_t t, the part of the force whose work is not stored in a spring
      // of this step; see energy_ledger.hpp.
      const double dashpot = fn - normal.kn * overlap;
      const double wx = dashpot * nx - ft * ny, wy = dashpot * ny + ft * nx;
      ledger.x[i] += wx;
      ledger.y[i] += wy;
      ledger.x[j] -= wx;
      ledger.y[j] -= wy;
      ledger.torque[i] += ft * arm_i;
      ledger.torque[j] += ft * arm_j;
    }
    observe(ContactRecord{i, j, nx, ny, dx, dy, fn, ft, overlap, Frictional ? spring[k] : 0.0, sliding});
  }
  totals.dissipated_normal = dissipated_normal * c.dt;
  totals.dissipated_tangential = dissipated_tangential;
  totals.worst_overlap_excess = worst_excess;
  return totals;
}

}  // namespace granular::engine
