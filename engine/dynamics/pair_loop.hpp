#pragma once
// The one pair loop: contact forces (and torques when frictional) of every pair in the Verlet
// list, from the stateless laws of engine/contact/. Frictional = false (μp = 0) compiles to a
// kernel without tangential springs, torques or rotation. The observer sees each force-carrying
// contact; the default one does nothing and compiles away (it is used only at sample steps).
//
// Three passes, because about half of the listed pairs touch and which half is unpredictable:
// a narrow phase keeps the touching pairs (narrow_phase.hpp: branch-free, as the "does it
// touch" test would be mispredicted every other pair); a geometry pass takes their square roots
// and divisions over contiguous arrays (it vectorizes); then the force pass, without
// data-dependent branches, runs over the touching pairs only. Each pass is a short dependency
// chain per pair, so successive pairs overlap in the pipeline.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/contact/cundall_strack.hpp"
#include "engine/contact/normal_spring_dashpot.hpp"
#include "engine/dynamics/narrow_phase.hpp"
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
  double worst_overlap_excess = -std::numeric_limits<double>::infinity();  // max δ − limit·r_min
  // D/dt of the step (energy_ledger.hpp), when the step accounted for it; 0 otherwise.
  double non_stored_power = 0;
};

// F = 0 (and τ = 0) on every body, before the pair loop adds the contact forces.
inline void clear_forces(System& s) {
  Bodies& b = s.bodies;
  const int bodies = s.body_count();
  std::fill_n(b.fx.begin(), bodies, 0.0);
  std::fill_n(b.fy.begin(), bodies, 0.0);
  std::fill_n(b.torque.begin(), bodies, 0.0);
}

// n = (r_j − r_i)/r and r for the touching pairs, in place: independent iterations over
// contiguous arrays. The arrays are restrict parameters, not restrict locals: gcc 12 honours only
// the former.
inline void contact_normals(std::size_t count, double* __restrict x, double* __restrict y,
                            double* __restrict length) {
  for (std::size_t n = 0; n < count; ++n) {
    const double distance = std::sqrt(length[n]);
    const double inverse_r = 1.0 / distance;
    length[n] = distance;
    x[n] *= inverse_r;
    y[n] *= inverse_r;
  }
}

inline void contact_normals(TouchingPairs& t) { contact_normals(t.count, t.nx.data(), t.ny.data(), t.r.data()); }

// Two doubles as one SSE register (GCC's vector extension), for the energy ledger's interleaved
// per-body sums: lane by lane the scalar additions. memcpy in place, no function taking a Pair by
// value (its ABI would depend on -march: gcc's -Wpsabi).
using Pair = double __attribute__((vector_size(2 * sizeof(double))));
inline void add_to_pair(double* __restrict sum, const Pair& term) {
  Pair now;
  std::memcpy(&now, sum, sizeof now);
  now += term;
  std::memcpy(sum, &now, sizeof now);
}
inline void subtract_from_pair(double* __restrict sum, const Pair& term) {
  Pair now;
  std::memcpy(&now, sum, sizeof now);
  now -= term;
  std::memcpy(sum, &now, sizeof now);
}

// Accounting = true also collects, per body, the non-stored part of the contact forces, which
// engine/dynamics/energy_ledger.hpp turns into the energy dissipated at full-step velocities
// (used while measuring the energy balance).
template <bool Frictional, bool Accounting = false, class Observer = IgnoreContacts>
PairLoopTotals contact_forces(System& s, Observer&& observe = {}) {
  const Constants& c = s.constants;
  Bodies& b = s.bodies;
  const contact::NormalSpringDashpot normal{c.kn};
  const contact::CundallStrack tangential{c.kt, c.friction, c.dt};

  clear_forces(s);
  DissipativeForces& ledger = s.dissipative;
  if constexpr (Accounting) ledger.clear(s.body_count());
  find_touching_pairs<Frictional>(s);
  contact_normals(s.touching);

  const double* __restrict vx = b.vx.data();
  const double* __restrict vy = b.vy.data();
  const double* __restrict omega = b.omega.data();
  const double* __restrict radius = b.radius.data();
  double* __restrict fx = b.fx.data();
  double* __restrict fy = b.fy.data();
  double* __restrict torque = b.torque.data();
  double* __restrict u = ledger.xy.data();
  const std::int32_t* __restrict pi = s.pairs.i.data();
  const std::int32_t* __restrict pj = s.pairs.j.data();
  const double* __restrict damping = s.pairs.damping.data();
  double* __restrict spring = s.pairs.spring.data();
  const TouchingPairs& touching = s.touching;

  double worst_excess = -std::numeric_limits<double>::infinity();
  for (std::size_t n = 0; n < touching.count; ++n) {
    const std::size_t k = static_cast<std::size_t>(touching.pair[n]);
    const int i = pi[k], j = pj[k];
    const double nx = touching.nx[n], ny = touching.ny[n];
    const double overlap = radius[i] + radius[j] - touching.r[n];
    worst_excess = std::max(worst_excess, overlap - c.overlap_limit * std::min(radius[i], radius[j]));

    const double vrx = vx[j] - vx[i], vry = vy[j] - vy[i];
    // δ̇ = −(v_j − v_i)·n
    const double overlap_rate = -(vrx * nx + vry * ny);
    const double fn = normal.force(overlap, overlap_rate, damping[k]);
    double force_x = fn * nx, force_y = fn * ny;  // on j

    double ft = 0.0;
    bool sliding = false;
    if constexpr (Frictional) {
      // Lever arms to the contact point (LAMMPS pair granular): R − δ/2.
      const double arm_i = radius[i] - 0.5 * overlap;
      const double arm_j = radius[j] - 0.5 * overlap;
      // v_t = (v_j − v_i)·t − (a_i ω_i + a_j ω_j), t = (−n_y, n_x)
      const double tangential_velocity = (-vrx * ny + vry * nx) - (arm_i * omega[i] + arm_j * omega[j]);
      const contact::TangentialResult t = tangential.update(spring[k], tangential_velocity, fn);
      spring[k] = t.spring;
      ft = t.force;
      sliding = t.sliding;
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
      // w = (F_n − k_n δ) n + F_t t, the part of the force on j whose work is not stored in the
      // normal spring; see energy_ledger.hpp.
      const double dashpot = fn - normal.kn * overlap;
      const double wx = dashpot * nx - ft * ny, wy = dashpot * ny + ft * nx;
      const Pair w{wx, wy};
      add_to_pair(u + 2 * static_cast<std::ptrdiff_t>(i), w);
      subtract_from_pair(u + 2 * static_cast<std::ptrdiff_t>(j), w);
    }
    observe(ContactRecord{i, j, nx, ny, nx * touching.r[n], ny * touching.r[n], fn, ft, overlap,
                          Frictional ? spring[k] : 0.0, sliding});
  }
  PairLoopTotals totals;
  totals.worst_overlap_excess = worst_excess;
  return totals;
}

}  // namespace granular::engine
