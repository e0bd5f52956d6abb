#pragma once
// Normal contact law: linear spring-dashpot without attraction. For one contact (double) or for
// the pair loop's four-contact lanes (engine/lanes.hpp), the same roundings.
#include "engine/lanes.hpp"

namespace granular::engine::contact {

struct NormalSpringDashpot {
  double kn;

  // F_n = max(0, k_n δ + γ_n δ̇), δ̇ > 0 while loading. The clip (as LIGGGHTS' limitForce) removes
  // the dashpot's pull at the end of a collision: no attraction. It would raise the restitution
  // above the unclipped formula's; engine/contact/restitution.hpp picks γ_n for the clipped law,
  // and tests/engine/contact_law_test.cpp measures the e and t_c a collision actually gets.
  //
  // With FMA, k_n δ + γ_n δ̇ is rounded once, keeping one of its products exact: the spring's
  // where gcc fused it (k_n δ used only here), the dashpot's where the energy ledger reuses k_n δ
  // (Fused::dashpot), as gcc compiled the scalar lines; the pair loop's lanes round the same way
  // (engine/dynamics/pair_loop.hpp).
  enum class Fused { spring, dashpot };
  template <Fused Kept = Fused::spring, class T>
  T force(const T& overlap, const T& overlap_rate, const T& gamma_n) const {
    T f;
    if constexpr (Kept == Fused::spring)
      f = fused_multiply_add(splat<T>(kn), overlap, gamma_n * overlap_rate);
    else
      f = fused_multiply_add(gamma_n, overlap_rate, kn * overlap);
    return f > 0.0 ? f : T{};
  }
};

}  // namespace granular::engine::contact
