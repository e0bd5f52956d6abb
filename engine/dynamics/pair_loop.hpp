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
#include <type_traits>

#include "engine/contact/cundall_strack.hpp"
#include "engine/contact/normal_spring_dashpot.hpp"
#include "engine/lanes.hpp"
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

// The inputs of contacts c = 0 … (1 or 4) − 1: a double, or four lanes, from contiguous arrays
// (p[c]) or gathered through the contacts' body or pair indices (base[index[c]]).
template <class T>
T contiguous_values(const double* p) {
  if constexpr (sizeof(T) == sizeof(double)) {
    return *p;
  } else {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
}
template <class T, class Index>
T indexed_values(const double* base, const Index* index) {
  if constexpr (sizeof(T) == sizeof(double))
    return base[index[0]];
  else
    return T{base[index[0]], base[index[1]], base[index[2]], base[index[3]]};
}
inline double lane_value(double v, int) { return v; }
#ifdef GRANULAR_LANES
inline double lane_value(const Lanes& v, int c) { return v[c]; }
#endif

// Accounting = true also collects, per body, the non-stored part of the contact forces, which
// engine/dynamics/energy_ledger.hpp turns into the energy dissipated at full-step velocities
// (used while measuring the energy balance).
//
// The force pass takes four contacts at a time where the target has AVX2 and FMA (Lanes,
// engine/lanes.hpp), unless an observer is to see each contact's record; the other
// contacts one by one. Both are the one body below, for T = Lanes or double: each lane does the
// single contact's operations. Where a product meets a sum, the fused multiply-add is written
// out (fused_multiply_add), as gcc fused the scalar lines before the lanes existed: gcc picks
// which of two products it fuses, and picks otherwise for vectors. So the lanes agree with the
// single contacts bit for bit (tests/engine/narrow_phase_test.cpp), and both with the engine
// before them (the checkpoint hashes of bench/shear_instructions).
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
  using Fused = contact::NormalSpringDashpot::Fused;

  // Touching contacts n … n + (1 or 4) − 1, whose pairs are k[c] and bodies i[c], j[c]. Always
  // inlined: as a call, its pointers lose their restrict and the sums are reloaded.
  const auto contacts = [&]<class T>(std::size_t n, const std::size_t* k, const int* i,
                                     const int* j, T& worst) __attribute__((always_inline)) {
    const T nx = contiguous_values<T>(touching.nx.data() + n),
            ny = contiguous_values<T>(touching.ny.data() + n);
    const T distance = contiguous_values<T>(touching.r.data() + n);
    const T radius_i = indexed_values<T>(radius, i), radius_j = indexed_values<T>(radius, j);
    const T overlap = radius_i + radius_j - distance;
    // δ − overlap_limit × the smaller radius
    worst = larger(worst, fused_multiply_add(splat<T>(-c.overlap_limit),
                                             smaller(radius_i, radius_j), overlap));

    const T vrx = indexed_values<T>(vx, j) - indexed_values<T>(vx, i);
    const T vry = indexed_values<T>(vy, j) - indexed_values<T>(vy, i);
    // δ̇ = −(v_j − v_i)·n
    const T overlap_rate = fused_multiply_add(-vrx, nx, -(vry * ny));
    const T fn = normal.force < Accounting
                     ? Fused::dashpot
                     : Fused::spring > (overlap, overlap_rate, indexed_values<T>(damping, k));
    T force_x = fn * nx, force_y = fn * ny;  // on j
    T ft{}, arm_i{}, arm_j{}, spring_after{};
    if constexpr (Frictional) {
      // Lever arms to the contact point (LAMMPS pair granular): R − δ/2.
      arm_i = fused_multiply_add(splat<T>(-0.5), overlap, radius_i);
      arm_j = fused_multiply_add(splat<T>(-0.5), overlap, radius_j);
      // v_t = (v_j − v_i)·t − (a_i ω_i + a_j ω_j), t = (−n_y, n_x)
      const T tangential_velocity = fused_multiply_add(-vrx, ny, vry * nx) -
                                    fused_multiply_add(arm_i, indexed_values<T>(omega, i),
                                                       arm_j * indexed_values<T>(omega, j));
      const contact::TangentialResult<T> t =
          tangential.update(indexed_values<T>(spring, k), tangential_velocity, fn);
      ft = t.force;
      spring_after = t.spring;
      force_x = fused_multiply_add(-ft, ny, force_x);
      force_y = fused_multiply_add(ft, nx, force_y);
    }
    T w_x{}, w_y{};
    if constexpr (Accounting) {
      // w = (F_n − k_n δ) n + F_t t, the part of the force on j whose work is not stored in the
      // normal spring; see energy_ledger.hpp.
      const T dashpot = fn - normal.kn * overlap;
      w_x = fused_multiply_add(-ft, ny, dashpot * nx);
      w_y = fused_multiply_add(ft, nx, dashpot * ny);
    }
    constexpr int lanes = static_cast<int>(sizeof(T) / sizeof(double));
    if constexpr (Frictional)
      for (int l = 0; l < lanes; ++l) spring[k[l]] = lane_value(spring_after, l);
    // Into the bodies' sums, contact after contact as the list has them.
    for (int l = 0; l < lanes; ++l) {
      const int a = i[l], z = j[l];
      if constexpr (Frictional) {
        // τ = r × F with r = ±a n and F = ±F_t t: both grains get −a F_t.
        torque[a] = fused_multiply_add(-lane_value(arm_i, l), lane_value(ft, l), torque[a]);
        torque[z] = fused_multiply_add(-lane_value(arm_j, l), lane_value(ft, l), torque[z]);
        fx[a] -= lane_value(force_x, l);
        fy[a] -= lane_value(force_y, l);
        fx[z] += lane_value(force_x, l);
        fy[z] += lane_value(force_y, l);
      } else {  // F = F_n n, fused into the sums as gcc did
        fx[a] = fused_multiply_add(-lane_value(fn, l), lane_value(nx, l), fx[a]);
        fy[a] = fused_multiply_add(-lane_value(fn, l), lane_value(ny, l), fy[a]);
        fx[z] = fused_multiply_add(lane_value(fn, l), lane_value(nx, l), fx[z]);
        fy[z] = fused_multiply_add(lane_value(fn, l), lane_value(ny, l), fy[z]);
      }
      if constexpr (Accounting) {
        const Pair w{lane_value(w_x, l), lane_value(w_y, l)};
        add_to_pair(u + 2 * static_cast<std::ptrdiff_t>(a), w);
        subtract_from_pair(u + 2 * static_cast<std::ptrdiff_t>(z), w);
      }
      if constexpr (!std::is_same_v<std::decay_t<Observer>, IgnoreContacts>) {
        const double r = touching.r[n + static_cast<std::size_t>(l)];
        const double n_x = lane_value(nx, l), n_y = lane_value(ny, l), f_t = lane_value(ft, l),
                     f_n = lane_value(fn, l);
        observe(ContactRecord{a, z, n_x, n_y, n_x * r, n_y * r, f_n, f_t, lane_value(overlap, l),
                              Frictional ? lane_value(spring_after, l) : 0.0,
                              Frictional && tangential.sliding(f_t, f_n)});
      }
    }
  };

  double worst_excess = -std::numeric_limits<double>::infinity();
  std::size_t n = 0;
#ifdef GRANULAR_LANES
  if constexpr (std::is_same_v<std::decay_t<Observer>, IgnoreContacts>) {
    Lanes worst = splat<Lanes>(worst_excess);
    for (; n + kLanes <= touching.count; n += kLanes) {
      std::size_t k[kLanes];
      int i[kLanes], j[kLanes];
      for (int l = 0; l < kLanes; ++l) {
        k[l] = static_cast<std::size_t>(touching.pair[n + l]);
        i[l] = pi[k[l]];
        j[l] = pj[k[l]];
      }
      contacts(n, k, i, j, worst);
    }
    for (int l = 0; l < kLanes; ++l) worst_excess = larger(worst_excess, worst[l]);
  }
#endif
  for (; n < touching.count; ++n) {
    const std::size_t k = static_cast<std::size_t>(touching.pair[n]);
    const int i = pi[k], j = pj[k];
    contacts(n, &k, &i, &j, worst_excess);
  }
  PairLoopTotals totals;
  totals.worst_overlap_excess = worst_excess;
  return totals;
}

}  // namespace granular::engine
