#include "sweeps/cost.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace granular::sweeps {

double lightest_pair_contact_time(const engine::RunParameters& run) {
  const double w = run.system.polydispersity;
  // Mass ∝ d² with mean mass 1: m(d) = d² / <d²>, <d²> = 1 + w²/3 for d uniform in [1−w, 1+w].
  const double lightest_mass = (1 - w) * (1 - w) / (1 + w * w / 3);
  const double reduced_mass = lightest_mass / 2;
  const double k_n = run.point.stiffness;
  const double log_e = std::log(run.system.restitution);
  // ζ = −ln e / sqrt(π² + ln² e);  γ_n = 2ζ sqrt(m_r k_n)  ⇒  (γ_n/2m_r)² = ζ² k_n/m_r.
  const double zeta = -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
  // t_c = π / sqrt(k_n/m_r (1 − ζ²)).
  return std::numbers::pi / std::sqrt(k_n / reduced_mass * (1 - zeta * zeta));
}

double steps_per_strain(const engine::RunParameters& run) {
  const double dt = run.system.dt_fraction * lightest_pair_contact_time(run);
  // γ̇ = I in these units, so a unit of strain takes a time 1/I.
  return 1.0 / (run.point.inertial_number * dt);
}

CostEstimate estimated_cost(const engine::RunParameters& run) {
  const double per_strain = steps_per_strain(run) * run.system.grains;
  const auto& c = run.convergence;
  const double earliest = std::min(c.transient_strain + c.min_strain, c.max_strain);
  return {per_strain * earliest, per_strain * c.max_strain};
}

}  // namespace granular::sweeps
