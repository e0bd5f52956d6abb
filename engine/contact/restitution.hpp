#pragma once
// Linear spring-dashpot damping chosen per pair so that every pair has the same restitution e
// (docs/design.md §2; MercuryDPM LinearViscoelasticNormalSpecies): γ_n = 2ζ sqrt(m_r k_n) with one ζ
// for all pairs. Because the normal force is clipped at zero (no attraction), ζ is not the
// unclipped −ln e / sqrt(π² + ln² e) but the value for which the clipped law rebounds with e.
#include <cmath>
#include <numbers>

namespace granular::engine::contact {

// Restitution of the clipped linear spring-dashpot F_n = max(0, k_n δ + γ_n δ̇) with damping
// ratio ζ = γ_n / (2 sqrt(m_r k_n)) < 1. The unclipped oscillator δ = (v₀/ω_d) e^{−ζω₀t} sin ω_d t
// would give e = exp(−ζπ/sqrt(1 − ζ²)); the clip ends the force when k δ + γ δ̇ = 0, i.e. at
// ω_d t* = θ = π − atan2(2ζ ω_d, 1 − 2ζ²) (ω₀ = 1), after which the grains separate freely at
//   e_clipped = −δ̇(t*)/v₀ = −e^{−ζθ/ω_d} (cos θ − (ζ/ω_d) sin θ),
// which is larger than the unclipped value (0.550 instead of 0.5 at ζ(0.5) = 0.2155) and tends
// to e^{−2} ≈ 0.135 at critical damping.
inline double clipped_restitution(double zeta) {
  const double omega_d = std::sqrt(1.0 - zeta * zeta);
  const double theta = std::numbers::pi - std::atan2(2.0 * zeta * omega_d, 1.0 - 2.0 * zeta * zeta);
  return -std::exp(-zeta * theta / omega_d) * (std::cos(theta) - zeta / omega_d * std::sin(theta));
}

// The smallest restitution an underdamped clipped contact can have (ζ → 1): e^{−2}.
inline const double kMinimumRestitution = std::exp(-2.0);

// The damping ratio ζ whose clipped contact has restitution e (so the e a user asks for is the
// e every pair actually gets), by bisection of the decreasing clipped_restitution(ζ) on [0, 1).
// For e in (e^{−2}, 1]; e = 1 gives ζ = 0.
inline double damping_ratio(double restitution) {
  double low = 0.0, high = 1.0;
  for (int iteration = 0; iteration < 200 && high - low > 1e-16; ++iteration) {
    const double middle = 0.5 * (low + high);
    if (clipped_restitution(middle) > restitution)
      low = middle;
    else
      high = middle;
  }
  return restitution >= 1.0 ? 0.0 : 0.5 * (low + high);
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
