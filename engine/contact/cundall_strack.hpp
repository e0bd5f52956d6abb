#pragma once
// Tangential contact law: Cundall–Strack spring with a Coulomb cap (MercuryDPM
// SlidingFrictionInteraction; LAMMPS gran/hooke/history). In 2D the spring ξ is a signed scalar
// along t = (−n_y, n_x), so the projection onto a rotating contact plane is automatic.
#include <algorithm>
#include <cmath>

namespace granular::engine::contact {

struct TangentialResult {
  double force;    // along t, acting on j (−force on i)
  double spring;   // ξ after the step
  bool sliding;    // |F_t| >= μp F_n (1 − 1e-9)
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
  TangentialResult update(double spring, double tangential_velocity, double normal_force) const {
    const double stretched = spring + tangential_velocity * dt;
    const double trial = -kt * stretched;
    const double cap = friction * normal_force;
    const double ft = std::min(std::max(trial, -cap), cap);
    const double xi = stretched + (trial - ft) * inverse_kt;
    // A contact without normal force carries no friction and is not counted as sliding.
    return {ft, xi, cap > 0.0 && std::abs(ft) >= cap * (1.0 - 1e-9)};
  }
};

}  // namespace granular::engine::contact
