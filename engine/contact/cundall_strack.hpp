#pragma once
// Tangential contact law: Cundall–Strack spring with a Coulomb cap (MercuryDPM
// SlidingFrictionInteraction; LAMMPS gran/hooke/history). In 2D the spring ξ is a signed scalar
// along t = (−n_y, n_x), so the projection onto a rotating contact plane is automatic.
#include <cmath>

#include "engine/lanes.hpp"

namespace granular::engine::contact {

// For one contact (T = double) or for the pair loop's four-contact lanes
// (engine/lanes.hpp).
template <class T>
struct TangentialResult {
  T force;   // along t, acting on j (−force on i)
  T spring;  // ξ after the step
};

struct CundallStrack {
  double kt;
  double friction;  // μp
  double dt;
  double inverse_kt = 1.0 / kt;

  // ξ += v_t dt; trial F_t = −k_t ξ; if |F_t| > μp F_n: F_t = μp F_n sign, ξ = −F_t/k_t.
  // Written without branches (whether a contact slides is unpredictable): F_t is the trial force
  // clamped to ±μp F_n, and ξ = ξ_trial + (F_trial − F_t)/k_t, which is −F_t/k_t when the cap
  // acts and exactly ξ_trial when it does not.
  template <class T>
  TangentialResult<T> update(const T& spring, const T& tangential_velocity,
                             const T& normal_force) const {
    const T stretched = fused_multiply_add(tangential_velocity, splat<T>(dt), spring);
    const T trial = -kt * stretched;
    const T cap = friction * normal_force;
    const T ft = smaller(larger(trial, -cap), cap);
    const T xi = fused_multiply_add(trial - ft, splat<T>(inverse_kt), stretched);
    return {ft, xi};
  }

  // |F_t| >= μp F_n (1 − 1e-9). A contact without normal force carries no friction and is not
  // counted as sliding.
  bool sliding(double ft, double normal_force) const {
    const double cap = friction * normal_force;
    return cap > 0.0 && std::abs(ft) >= cap * (1.0 - 1e-9);
  }
};

}  // namespace granular::engine::contact
