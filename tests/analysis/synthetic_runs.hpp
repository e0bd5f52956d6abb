#pragma once
// Synthetic data for the analysis tests: known laws plus Gaussian noise from a fixed seed, and
// the pull statistics (fit − truth)/error that say whether reported errors are honest.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace granular::analysis::testing {

inline std::vector<double> logspace(double lo, double hi, int count) {
  std::vector<double> out;
  for (int i = 0; i < count; ++i) out.push_back(lo * std::pow(hi / lo, count == 1 ? 0.0 : double(i) / (count - 1)));
  return out;
}

// Runs on the grid S_values × I_values whose value is g(S, I) + noise, stored with error noise.
template <class Sample, class G, class Rng>
std::vector<Sample> grid_of(const std::vector<double>& S_values, const std::vector<double>& I_values, G g,
                            double noise, Rng& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Sample> out;
  for (double S : S_values) {
    for (double I : I_values) out.push_back({S, I, g(S, I) + noise * unit(rng), noise, 0.0});
  }
  return out;
}

// p.d.f. of r = |Γ̇ − γ̇|/γ̇ for Γ̇ = γ̇(1 + σz), z Gaussian, with a share w of algebraic tails
// p(r) = r₀/r² (r > r₀; Γ̇⁻² at large Γ̇): the exact mean density of each logarithmic bin of
// [1e-3, 1e3] (10 per decade, like the engine's accumulator), times exp(noise·N(0,1)).
template <class Histogram, class Rng>
Histogram gaussian_with_tails(double sigma, double w, double r0, double noise, Rng& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  Histogram h;
  h.edges = logspace(1e-3, 1e3, 61);
  for (std::size_t k = 0; k + 1 < h.edges.size(); ++k) {
    const double lo = h.edges[k], hi = h.edges[k + 1];
    // ∫ 2φ(r/σ)/σ dr = erf(r/σ√2);  ∫_{max(lo,r₀)} r₀/r² dr = r₀(1/max(lo, r₀) − 1/hi)
    const double gaussian = std::erf(hi / (sigma * std::sqrt(2.0))) - std::erf(lo / (sigma * std::sqrt(2.0)));
    const double tail = hi > r0 ? r0 * (1 / std::max(lo, r0) - 1 / hi) : 0.0;
    h.density.push_back(((1 - w) * gaussian + w * tail) / (hi - lo) * std::exp(noise * unit(rng)));
  }
  return h;
}

struct PullSummary {
  double mean = 0;
  double std = 0;
};

inline PullSummary summarise(const std::vector<double>& pulls) {
  PullSummary s;
  for (double p : pulls) s.mean += p;
  s.mean /= double(pulls.size());
  for (double p : pulls) s.std += (p - s.mean) * (p - s.mean);
  s.std = std::sqrt(s.std / double(pulls.size() - 1));
  return s;
}

// Honest errors: the pulls of many replicas have mean ≈ 0 and standard deviation ≈ 1. Prints the
// measured values so that a log shows them.
inline void expect_honest_pulls(const std::vector<double>& pulls, const std::string& what,
                                double max_abs_mean = 0.3) {
  const PullSummary s = summarise(pulls);
  std::cout << "pulls of " << what << " over " << pulls.size() << " replicas: mean " << s.mean << ", std " << s.std
            << "\n";
  EXPECT_GT(s.std, 0.7) << what;
  EXPECT_LT(s.std, 1.4) << what;
  EXPECT_LT(std::abs(s.mean), max_abs_mean) << what;
}

}  // namespace granular::analysis::testing
