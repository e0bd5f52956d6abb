#pragma once
// The two model families of the paper's fits, fitted by weighted Levenberg–Marquardt:
//   y = K·x^p                      (δE_k(I), −δZ0(S), crossover lines I*(S))
//   y = c_g + a·x^p,  p > 0        (μ(I), φ(I), δZ(I); one offset c_g per group, e.g. per S)
// Points are weighted by 1/σ²; see observations.hpp for which points enter.
#include <vector>

#include "analysis/fit_types.hpp"
#include "analysis/observations.hpp"

namespace granular::analysis {

// The two models at one x: what the fits below minimise (they evaluate it in vector form, in
// their fitted variables ln K and ln p), and what fit_curves.hpp samples for the dashboard.
double power_law_model(double prefactor, double exponent, double x);                      // K·x^p
double offset_power_law_model(double offset, double amplitude, double exponent, double x);  // c + a·x^p

struct PowerLawFit {
  FitStatus fit;
  Parameter prefactor;  // K
  Parameter exponent;   // p
};

// y = K·x^p with K > 0 (fitted as ln K; σ_K = K·σ_lnK). Starts from the weighted log-log line
// through the points with y > 0. Needs x > 0, at least 3 points and 2 distinct x.
PowerLawFit fit_power_law(const std::vector<Observation>& points);

struct OffsetPowerLawFit {
  FitStatus fit;
  std::vector<Parameter> offsets;  // c_g for g = 0 … n_groups−1
  Parameter amplitude;             // a
  Parameter exponent;              // p > 0 (fitted as ln p; σ_p = p·σ_lnp)
};

// y = c_g + a·x^p, with point i in group points[i].group ∈ [0, n_groups). Starting values: for p
// on a log grid the model is linear in (c, a); the grid point of least χ² starts LM. Needs x > 0,
// every group populated, at least n_groups + 3 points and 3 distinct x.
OffsetPowerLawFit fit_offset_power_law(const std::vector<Observation>& points, int n_groups = 1);

}  // namespace granular::analysis
