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
