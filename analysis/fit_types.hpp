#pragma once
// Plain result types shared by every fit of the analysis: a parameter as value ± standard error,
// and the bookkeeping a reader needs to judge a fit (points used, χ²/dof, why it is missing).
#include <limits>
#include <string>

namespace granular::analysis {

// A fitted parameter and its standard error (square root of the covariance diagonal).
struct Parameter {
  double value = 0;
  double error = 0;
};

// How a fit went. When insufficient_data is true every Parameter of the fit is 0 ± 0 and reason
// says why (too few points, a single abscissa, no usable errors, a degenerate covariance, ...).
struct FitStatus {
  bool insufficient_data = true;
  std::string reason = "not fitted";
  int n_points = 0;    // points that entered the fit
  int n_excluded = 0;  // points dropped: non-finite value, unusable error, outside the domain
  int dof = 0;         // n_points − number of parameters
  double chi2 = 0;     // Σ ((y − f)/σ)² at the optimum
  double chi2_per_dof = 0;
  // Factor applied to the covariance (JᵀWJ)⁻¹: max(1, χ²/dof) for fits weighted by the runs'
  // errors (never shrinks them, widens them when the scatter exceeds the errors), χ²/dof for
  // unweighted fits (the residual variance is then the only estimate of the noise).
  double error_scale = 1;
  bool weighted = true;  // false: unit weights, errors estimated from the scatter
  // The fitted range: least and greatest x of the points that entered (NaN when not fitted),
  // over which fit_curves.hpp samples the fitted model for the dashboard.
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace granular::analysis
