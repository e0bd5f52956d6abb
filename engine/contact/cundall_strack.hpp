#pragma once
// Tangential contact law: Cundall–Strack spring with a Coulomb cap (MercuryDPM
// SlidingFrictionInteraction; LAMMPS gran/hooke/history). In 2D the spring ξ is a signed scalar
// along t = (−n_y, n_x), so the projection onto a rotating contact plane is automatic.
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

  // ξ += v_t dt; trial F_t = −k_t ξ; if |F_t| > μp F_n: F_t = μp F_n sign, ξ = −F_t/k_t.
  TangentialResult update(double spring, double tangential_velocity, double normal_force) const {
    double xi = spring + tangential_velocity * dt;
    double ft = -kt * xi;
    const double cap = friction * normal_force;
    if (std::abs(ft) > cap) {
      ft = std::copysign(cap, ft);
      xi = -ft / kt;
    }
    // A contact without normal force carries no friction and is not counted as sliding.
    return {ft, xi, cap > 0.0 && std::abs(ft) >= cap * (1.0 - 1e-9)};
  }

  // ½ F_t² / k_t = ½ k_t ξ²
  double energy(double spring) const { return 0.5 * kt * spring * spring; }
};

}  // namespace granular::engine::contact
