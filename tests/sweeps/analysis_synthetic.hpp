#pragma once
// Synthetic data for the analysis tests: known laws plus Gaussian noise from a fixed seed, and
// the pull statistics (fit − truth)/error that say whether reported errors are honest.
#include <cmath>
#include <random>
#include <vector>

namespace granular::analysis::testing {

inline std::vector<double> logspace(double lo, double hi, int count) {
  std::vector<double> out;
  for (int i = 0; i < count; ++i) out.push_back(lo * std::pow(hi / lo, count == 1 ? 0.0 : double(i) / (count - 1)));
  return out;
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

}  // namespace granular::analysis::testing
