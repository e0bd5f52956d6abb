#include "analysis/power_laws.hpp"

#include <cmath>
#include <limits>

#include "analysis/least_squares.hpp"

namespace granular::analysis {
namespace {

struct Columns {
  Eigen::VectorXd x, y, sigma;
};

Columns columns(const std::vector<Observation>& points) {
  const auto n = static_cast<Eigen::Index>(points.size());
  Columns c{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    c.x[i] = points[i].x;
    c.y[i] = points[i].y;
    c.sigma[i] = points[i].sigma;
  }
  return c;
}

FitStatus refused(const UsableObservations& usable, std::string reason) {
  FitStatus status;
  status.n_points = static_cast<int>(usable.kept.size());
  status.n_excluded = usable.n_excluded;
  status.reason = std::move(reason);
  if (!usable.why_excluded.empty()) status.reason += " (excluded: " + usable.why_excluded + ")";
  return status;
}

double error_of(const Eigen::MatrixXd& covariance, int i) { return std::sqrt(covariance(i, i)); }

void set_range(FitStatus& status, const std::vector<Observation>& kept) {
  for (const Observation& p : kept) {
    if (!(p.x >= status.x_min)) status.x_min = p.x;  // NaN at first
    if (!(p.x <= status.x_max)) status.x_max = p.x;
  }
}

}  // namespace

double power_law_model(double prefactor, double exponent, double x) { return prefactor * std::pow(x, exponent); }

double offset_power_law_model(double offset, double amplitude, double exponent, double x) {
  return offset + amplitude * std::pow(x, exponent);
}

PowerLawFit fit_power_law(const std::vector<Observation>& points) {
  const UsableObservations usable = usable_observations(points, /*require_positive_x=*/true);
  PowerLawFit out;
  const int n = static_cast<int>(usable.kept.size());
  if (n < 3) {
    out.fit = refused(usable, "need at least 3 points for 2 parameters, have " + std::to_string(n));
    return out;
  }
  if (distinct_abscissae(usable.kept) < 2) {
    out.fit = refused(usable, "all points share one x: the exponent is not constrained");
    return out;
  }
  const Columns c = columns(usable.kept);

  // Start: ln y = ln K + p ln x, σ_ln y = σ/y, over the points with y > 0.
  std::vector<Observation> positive;
  for (const Observation& p : usable.kept) {
    if (p.y > 0) positive.push_back({std::log(p.x), std::log(p.y), p.sigma / p.y});
  }
  if (positive.size() < 2 || distinct_abscissae(positive) < 2) {
    out.fit = refused(usable, "fewer than 2 distinct x with y > 0: no power law K x^p with K > 0");
    return out;
  }
  const Columns lc = columns(positive);
  Eigen::MatrixXd design(lc.x.size(), 2);
  design.col(0).setOnes();
  design.col(1) = lc.x;
  const LinearSolution line = solve_weighted_linear(design, lc.y, lc.sigma);
  Eigen::VectorXd start = line.ok ? line.beta : Eigen::VectorXd(Eigen::Vector2d(0.0, 1.0));

  const Eigen::ArrayXd log_x = c.x.array().log();
  const ModelFunction model = [&log_x](const Eigen::VectorXd& theta, Eigen::VectorXd& f, Eigen::MatrixXd& jac) {
    // f = exp(ln K + p ln x)
    const Eigen::ArrayXd value = (theta[0] + theta[1] * log_x).exp();
    f = value.matrix();
    jac.resize(f.size(), 2);
    jac.col(0) = value.matrix();
    jac.col(1) = (value * log_x).matrix();
  };
  const LeastSquaresFit lsq = fit_least_squares(c.y, c.sigma, true, model, start);
  out.fit = lsq.status;
  out.fit.n_excluded = usable.n_excluded;
  if (lsq.status.insufficient_data) {
    out.fit = refused(usable, lsq.status.reason);
    return out;
  }
  set_range(out.fit, usable.kept);
  const double prefactor = std::exp(lsq.theta[0]);
  out.prefactor = {prefactor, prefactor * error_of(lsq.covariance, 0)};
  out.exponent = {lsq.theta[1], error_of(lsq.covariance, 1)};
  return out;
}

OffsetPowerLawFit fit_offset_power_law(const std::vector<Observation>& points, int n_groups) {
  const UsableObservations usable = usable_observations(points, /*require_positive_x=*/true);
  OffsetPowerLawFit out;
  const int n = static_cast<int>(usable.kept.size());
  const int k = n_groups + 2;
  if (n_groups < 1) {
    out.fit = refused(usable, "no group to fit");
    return out;
  }
  if (n < k + 1) {
    out.fit = refused(usable, "need at least " + std::to_string(k + 1) + " points for " + std::to_string(k) +
                                  " parameters, have " + std::to_string(n));
    return out;
  }
  if (distinct_abscissae(usable.kept) < 3) {
    out.fit = refused(usable, "fewer than 3 distinct x: offset, amplitude and exponent are not all constrained");
    return out;
  }
  std::vector<int> members(n_groups, 0);
  for (const Observation& p : usable.kept) {
    if (p.group < 0 || p.group >= n_groups) {
      out.fit = refused(usable, "group index out of range");
      return out;
    }
    ++members[p.group];
  }
  for (int g = 0; g < n_groups; ++g) {
    if (members[g] == 0) {
      out.fit = refused(usable, "group " + std::to_string(g) + " has no usable point");
      return out;
    }
  }

  const Columns c = columns(usable.kept);
  const Eigen::ArrayXd log_x = c.x.array().log();
  Eigen::MatrixXd indicator = Eigen::MatrixXd::Zero(n, n_groups);
  for (int i = 0; i < n; ++i) indicator(i, usable.kept[i].group) = 1;

  // Start: profile χ²(p) over a log grid of exponents; at fixed p the model is linear in (c, a).
  double best_chi2 = std::numeric_limits<double>::infinity();
  Eigen::VectorXd start = Eigen::VectorXd::Zero(k);
  // 16 exponents, 0.02 … 4, a factor 1.42 apart: LM refines from the best of them.
  const int grid = 16;
  for (int j = 0; j < grid; ++j) {
    const double exponent = 0.02 * std::pow(200.0, double(j) / (grid - 1));
    Eigen::MatrixXd design(n, k - 1);
    design << indicator, (exponent * log_x).exp().matrix();
    const LinearSolution linear = solve_weighted_linear(design, c.y, c.sigma);
    if (linear.ok && linear.chi2 < best_chi2) {
      best_chi2 = linear.chi2;
      start << linear.beta, std::log(exponent);
    }
  }
  if (!std::isfinite(best_chi2)) {
    out.fit = refused(usable, "no starting point: the linear problem is degenerate for every exponent");
    return out;
  }

  const ModelFunction model = [&](const Eigen::VectorXd& theta, Eigen::VectorXd& f, Eigen::MatrixXd& jac) {
    // f = c_g + a·x^p with p = exp(θ_last)
    const double a = theta[n_groups];
    const double p = std::exp(theta[n_groups + 1]);
    const Eigen::ArrayXd power = (p * log_x).exp();
    f = indicator * theta.head(n_groups) + (a * power).matrix();
    jac.resize(n, k);
    jac << indicator, power.matrix(), (a * power * log_x * p).matrix();
  };
  const LeastSquaresFit lsq = fit_least_squares(c.y, c.sigma, true, model, start);
  if (lsq.status.insufficient_data) {
    out.fit = refused(usable, lsq.status.reason);
    return out;
  }
  out.fit = lsq.status;
  out.fit.n_excluded = usable.n_excluded;
  set_range(out.fit, usable.kept);
  for (int g = 0; g < n_groups; ++g) out.offsets.push_back({lsq.theta[g], error_of(lsq.covariance, g)});
  out.amplitude = {lsq.theta[n_groups], error_of(lsq.covariance, n_groups)};
  const double exponent = std::exp(lsq.theta[n_groups + 1]);
  out.exponent = {exponent, exponent * error_of(lsq.covariance, n_groups + 1)};
  return out;
}

}  // namespace granular::analysis
