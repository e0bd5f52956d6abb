#pragma once
// Linear spring-dashpot damping chosen per pair so that every pair has the same restitution e
// (DESIGN.md §2; MercuryDPM LinearViscoelasticNormalSpecies).
#include <cmath>
#include <numbers>

namespace granular::engine::contact {

// Damping ratio of the linear oscillator with restitution e: ζ = −ln e / sqrt(π² + ln² e).
inline double damping_ratio(double restitution) {
  const double log_e = std::log(restitution);
  return -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
}

// γ_n = 2 ζ sqrt(m_r k_n)
inline double normal_damping(double reduced_mass, double kn, double zeta) {
  return 2.0 * zeta * std::sqrt(reduced_mass * kn);
}

// t_c = π / sqrt(k_n/m_r − (γ_n/2m_r)²)
inline double contact_time(double reduced_mass, double kn, double gamma_n) {
  const double decay = gamma_n / (2.0 * reduced_mass);
  return std::numbers::pi / std::sqrt(kn / reduced_mass - decay * decay);
}

// m_r = 1/(1/m_i + 1/m_j); a glued wall grain has 1/m = 0, so m_r = m_i against a wall.
inline double reduced_mass(double inverse_mass_i, double inverse_mass_j) {
  return 1.0 / (inverse_mass_i + inverse_mass_j);
}

}  // namespace granular::engine::contact
