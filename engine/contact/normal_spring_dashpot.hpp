#pragma once
// Normal contact law: linear spring-dashpot without attraction.
namespace granular::engine::contact {

struct NormalSpringDashpot {
  double kn;

  // F_n = max(0, k_n δ + γ_n δ̇), δ̇ > 0 while loading. The clip (as LIGGGHTS' limitForce) removes
  // the dashpot's pull at the end of a collision: no attraction. It would raise the restitution
  // above the unclipped formula's; engine/contact/restitution.hpp picks γ_n for the clipped law,
  // and tests/engine/contact_law_test.cpp measures the e and t_c a collision actually gets.
  double force(double overlap, double overlap_rate, double gamma_n) const {
    const double f = kn * overlap + gamma_n * overlap_rate;
    return f > 0.0 ? f : 0.0;
  }
};

}  // namespace granular::engine::contact
