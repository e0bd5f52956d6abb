#pragma once
// Synthetic records for the tests of the run's stages: every series AR(1) noise about its own
// mean, so that the steady start, the stopping rule and the physical test see a steady flow.
#include <cstdint>
#include <vector>

#include "engine/run/record.hpp"
#include "synthetic_series.hpp"

namespace granular::engine::testing {

// mean + sigma x, x AR(1) noise (φ = 0.5) of unit innovations.
inline std::vector<double> noisy(double mean, double sigma, std::size_t n, std::uint64_t seed) {
  std::vector<double> x = ar1_series(0.5, n, seed);
  for (double& v : x) v = mean + sigma * v;
  return x;
}

// A steady record of n samples from strain 1 on (sample_strain 0.01): the walls agree, the
// grains' momentum is bounded, every statistic is within 1 % and the measured I has the spread
// I_sigma about 0.1.
inline run::Record steady_record(std::size_t n, double I_sigma = 0.001) {
  run::Record record;
  record.begin(1.0);
  for (std::size_t k = 0; k < n; ++k) record.append(run::SampleMeasures{}, 1.0 + 0.01 * static_cast<double>(k + 1));
  record["mu_top"] = noisy(0.3, 0.01, n, 1);
  record["mu_bot"] = noisy(0.3, 0.01, n, 2);
  for (std::size_t k = 0; k < n; ++k) record["mu"][k] = 0.5 * (record["mu_top"][k] + record["mu_bot"][k]);
  record["I"] = noisy(0.1, I_sigma, n, 3);
  record["phi"] = noisy(0.8, 0.001, n, 4);
  record["Z"] = noisy(3.5, 0.01, n, 5);
  record["dZ"] = noisy(-0.5, 0.01, n, 6);
  record["Ep"] = noisy(1e-3, 1e-5, n, 7);
  record["dEk"] = noisy(1e-3, 1e-5, n, 8);
  record["H"] = noisy(20, 0.01, n, 9);
  record.momentum = noisy(0, 1, n, 10);
  return record;
}

}  // namespace granular::engine::testing
