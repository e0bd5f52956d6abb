#pragma once
// Weighted non-linear least squares (Eigen's Levenberg–Marquardt) with the parameter covariance,
// and the weighted linear solve used for starting values.
#include <Eigen/Dense>
#include <functional>

#include "analysis/fit_types.hpp"

namespace granular::analysis {

// Fills values (n) with the model at every data point and jacobian (n × k) with ∂f_i/∂θ_j.
using ModelFunction =
    std::function<void(const Eigen::VectorXd& theta, Eigen::VectorXd& values, Eigen::MatrixXd& jacobian)>;

struct LeastSquaresFit {
  FitStatus status;            // insufficient_data when LM fails or the covariance is singular
  Eigen::VectorXd theta;       // optimum
  Eigen::MatrixXd covariance;  // (JᵀWJ)⁻¹ × status.error_scale
};

// Minimises χ² = Σ ((y_i − f_i(θ))/σ_i)² from start. Needs n > k (the caller checks the data).
// weighted = true: σ are the runs' standard errors, covariance scaled by max(1, χ²/dof);
// weighted = false: σ are relative weights only, covariance scaled by χ²/dof.
// Not converged within max_evaluations model calls: insufficient_data.
LeastSquaresFit fit_least_squares(const Eigen::VectorXd& y, const Eigen::VectorXd& sigma, bool weighted,
                                  const ModelFunction& model, const Eigen::VectorXd& start,
                                  int max_evaluations = 2000);

struct LinearSolution {
  Eigen::VectorXd beta;
  double chi2 = 0;
  bool ok = false;  // false when the design matrix is rank deficient or the solution not finite
};

// Minimises Σ ((y_i − (Xβ)_i)/σ_i)² by a rank-revealing QR.
LinearSolution solve_weighted_linear(const Eigen::MatrixXd& design, const Eigen::VectorXd& y,
                                     const Eigen::VectorXd& sigma);

}  // namespace granular::analysis
