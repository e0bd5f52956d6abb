#pragma once
// Synthetic time series whose statistics are known analytically, for the statistics tests.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace granular::engine::testing {

// x_t = φ x_{t−1} + ε_t, ε ~ N(0, 1), started in the stationary distribution: variance
// 1 / (1 − φ²), statistical inefficiency (1 + φ) / (1 − φ).
inline std::vector<double> ar1_series(double phi, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(n);
  double value = noise(rng) / std::sqrt(1.0 - phi * phi);
  for (auto& v : x) {
    value = phi * value + noise(rng);
    v = value;
  }
  return x;
}

// The same with a decaying transient A exp(−t/τ) on top: the mean of the steady part is 0.
inline std::vector<double> with_transient(std::vector<double> x, double amplitude, double decay) {
  for (std::size_t t = 0; t < x.size(); ++t) x[t] += amplitude * std::exp(-static_cast<double>(t) / decay);
  return x;
}

}  // namespace granular::engine::testing
