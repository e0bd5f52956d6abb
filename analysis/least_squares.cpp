#include "analysis/least_squares.hpp"

#include <cmath>
#include <unsupported/Eigen/NonLinearOptimization>

namespace granular::analysis {
namespace {

// Residual a trial step gets when the model is not finite there: LM then rejects the step.
constexpr double kRejectedResidual = 1e50;

// Eigen's LM functor: weighted residuals r_i = (f_i − y_i)/σ_i and their Jacobian.
struct WeightedResiduals {
  const Eigen::VectorXd& y;
  const Eigen::VectorXd& sigma;
  const ModelFunction& model;
  int n_params;

  int inputs() const { return n_params; }
  int values() const { return static_cast<int>(y.size()); }

  int operator()(const Eigen::VectorXd& theta, Eigen::VectorXd& residuals) const {
    Eigen::VectorXd f(y.size());
    Eigen::MatrixXd jacobian(y.size(), n_params);
    model(theta, f, jacobian);
    residuals = ((f - y).array() / sigma.array()).matrix();
    for (Eigen::Index i = 0; i < residuals.size(); ++i) {
      if (!std::isfinite(residuals[i])) residuals[i] = kRejectedResidual;
    }
    return 0;
  }

  int df(const Eigen::VectorXd& theta, Eigen::MatrixXd& jac) const {
    Eigen::VectorXd f(y.size());
    jac.resize(y.size(), n_params);
    model(theta, f, jac);
    jac = sigma.cwiseInverse().asDiagonal() * jac;
    if (!jac.allFinite()) jac.setZero();
    return 0;
  }
};

bool converged(Eigen::LevenbergMarquardtSpace::Status status) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (status) {
    case RelativeReductionTooSmall:
    case RelativeErrorTooSmall:
    case RelativeErrorAndReductionTooSmall:
    case CosinusTooSmall:
    case FtolTooSmall:
    case XtolTooSmall:
    case GtolTooSmall:
      return true;
    default:
      return false;
  }
}

}  // namespace

LeastSquaresFit fit_least_squares(const Eigen::VectorXd& y, const Eigen::VectorXd& sigma, bool weighted,
                                  const ModelFunction& model, const Eigen::VectorXd& start,
                                  int max_evaluations) {
  const int n = static_cast<int>(y.size());
  const int k = static_cast<int>(start.size());
  LeastSquaresFit fit;
  fit.theta = start;
  fit.status.n_points = n;
  fit.status.dof = n - k;
  fit.status.weighted = weighted;
  if (n <= k) {
    fit.status.reason = "fewer points than parameters + 1";
    return fit;
  }

  WeightedResiduals residuals{y, sigma, model, k};
  Eigen::LevenbergMarquardt<WeightedResiduals> lm(residuals);
  lm.parameters.maxfev = max_evaluations;
  lm.parameters.xtol = 1e-12;
  lm.parameters.ftol = 1e-12;
  const auto outcome = lm.minimize(fit.theta);
  if (!converged(outcome) || !fit.theta.allFinite()) {
    fit.status.reason = "Levenberg-Marquardt did not converge (status " + std::to_string(int(outcome)) + ")";
    return fit;
  }

  Eigen::VectorXd r(n);
  Eigen::MatrixXd jac;
  residuals(fit.theta, r);
  residuals.df(fit.theta, jac);
  const double chi2 = r.squaredNorm();
  // Covariance of θ: (JᵀWJ)⁻¹ = V Σ⁻² Vᵀ from the SVD of the weighted Jacobian.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac, Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  if (!(s.size() == k && s[k - 1] > 1e-10 * s[0]) || !std::isfinite(chi2) || chi2 >= kRejectedResidual) {
    fit.status.reason = "the data do not constrain all parameters (singular covariance)";
    return fit;
  }
  const Eigen::MatrixXd v = svd.matrixV();
  fit.covariance = v * s.array().square().inverse().matrix().asDiagonal() * v.transpose();

  fit.status.chi2 = chi2;
  fit.status.chi2_per_dof = chi2 / fit.status.dof;
  fit.status.error_scale = weighted ? std::max(1.0, fit.status.chi2_per_dof) : fit.status.chi2_per_dof;
  fit.covariance *= fit.status.error_scale;
  if (!fit.covariance.allFinite()) {
    fit.status.reason = "non-finite covariance";
    return fit;
  }
  fit.status.insufficient_data = false;
  fit.status.reason.clear();
  return fit;
}

LinearSolution solve_weighted_linear(const Eigen::MatrixXd& design, const Eigen::VectorXd& y,
                                     const Eigen::VectorXd& sigma) {
  const Eigen::VectorXd w = sigma.cwiseInverse();
  const Eigen::MatrixXd a = w.asDiagonal() * design;
  const Eigen::VectorXd b = w.asDiagonal() * y;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  LinearSolution out;
  if (qr.rank() < design.cols()) return out;
  out.beta = qr.solve(b);
  out.chi2 = (a * out.beta - b).squaredNorm();
  out.ok = out.beta.allFinite() && std::isfinite(out.chi2);
  return out;
}

}  // namespace granular::analysis
