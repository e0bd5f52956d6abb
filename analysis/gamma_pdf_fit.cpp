#include "analysis/gamma_pdf_fit.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "analysis/least_squares.hpp"

namespace granular::analysis {
namespace {

constexpr int kParameters = 5;  // θ = (ln A, B, ln C, ln a, ln b)

struct Bins {
  Eigen::VectorXd x, log_density;
  int n_excluded = 0;
};

Bins usable_bins(const engine::GammaHistogram& h) {
  std::vector<double> xs, ys;
  int excluded = 0;
  const std::size_t n = h.edges.empty() ? 0 : std::min(h.density.size(), h.edges.size() - 1);
  for (std::size_t k = 0; k < n; ++k) {
    const double lo = h.edges[k], hi = h.edges[k + 1], density = h.density[k];
    if (!(lo > 0) || !(hi > lo) || !std::isfinite(hi) || !std::isfinite(density) || !(density > 0)) {
      ++excluded;
      continue;
    }
    // x at the geometric centre of a logarithmic bin: the mean of ln lo and ln hi.
    xs.push_back(0.5 * (std::log(lo) + std::log(hi)));
    ys.push_back(std::log(density));
  }
  excluded += static_cast<int>(h.density.size()) - static_cast<int>(n);
  Bins bins{Eigen::Map<Eigen::VectorXd>(xs.data(), Eigen::Index(xs.size())),
            Eigen::Map<Eigen::VectorXd>(ys.data(), Eigen::Index(ys.size())), excluded};
  return bins;
}

// ln f(x) = ln A − B x² − b·ln(1 + C u),  u = |x|^q,  q = a/b; and its gradient in θ.
void log_model(const Eigen::VectorXd& theta, const Eigen::VectorXd& x, Eigen::VectorXd& f, Eigen::MatrixXd& jac) {
  const double B = theta[1], C = std::exp(theta[2]), b = std::exp(theta[4]);
  const double q = std::exp(theta[3]) / b;
  f.resize(x.size());
  jac.resize(x.size(), kParameters);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double abs_x = std::abs(x[i]);
    const double log_abs_x = abs_x > 0 ? std::log(abs_x) : 0.0;
    const double u = abs_x > 0 ? std::exp(q * log_abs_x) : 0.0;
    const double one_plus = 1 + C * u;
    // ∂u/∂q = u ln|x|; q depends on ln a (∂q = q) and ln b (∂q = −q).
    const double du_dq = u * log_abs_x;
    f[i] = theta[0] - B * x[i] * x[i] - b * std::log(one_plus);
    jac(i, 0) = 1;
    jac(i, 1) = -x[i] * x[i];
    jac(i, 2) = -b * C * u / one_plus;
    jac(i, 3) = -b * C * du_dq * q / one_plus;
    jac(i, 4) = -b * std::log(one_plus) + b * C * du_dq * q / one_plus;
  }
}

Parameter exp_parameter(double log_value, double log_error) {
  const double value = std::exp(log_value);
  return {value, value * log_error};
}

}  // namespace

double gamma_pdf_model(const GammaPdfParameters& p, double x) {
  // f(x) = A e^{−B x²} / (1 + C |x|^{a/b})^b
  return p.A * std::exp(-p.B * x * x) / std::pow(1 + p.C * std::pow(std::abs(x), p.a / p.b), p.b);
}

GammaPdfFit fit_gamma_pdf(const engine::GammaHistogram& histogram) {
  const Bins bins = usable_bins(histogram);
  GammaPdfFit out;
  const int n = static_cast<int>(bins.x.size());
  out.fit.n_points = n;
  out.fit.n_excluded = bins.n_excluded;
  out.fit.weighted = false;
  if (n > 0) {
    out.fit.x_min = bins.x.minCoeff();
    out.fit.x_max = bins.x.maxCoeff();
  }
  if (n < 3) {
    out.fit.reason = "need at least 3 bins with density > 0, have " + std::to_string(n);
    return out;
  }
  const Eigen::VectorXd unit = Eigen::VectorXd::Ones(n);

  // The Gaussian part first: ln y = ln A − B x², linear in (ln A, B).
  Eigen::MatrixXd design(n, 2);
  design.col(0).setOnes();
  design.col(1) = -bins.x.array().square().matrix();
  const LinearSolution gaussian = solve_weighted_linear(design, bins.log_density, unit);
  if (!gaussian.ok) {
    out.fit.reason = "the bins do not constrain a Gaussian in x (all at one x?)";
    return out;
  }

  // Five parameters from several tail shapes, the most generic first; the best converged,
  // non-degenerate fit wins. The further starts only run when the first two both fail, which is
  // what a histogram without a visible tail does.
  LeastSquaresFit best;
  best.status.chi2 = std::numeric_limits<double>::infinity();
  if (n > kParameters) {
    const ModelFunction model = [&bins](const Eigen::VectorXd& theta, Eigen::VectorXd& f, Eigen::MatrixXd& jac) {
      log_model(theta, bins.x, f, jac);
    };
    // A start near the optimum converges in tens of evaluations; a degenerate one (no tail)
    // drifts towards C → 0 and is cut off.
    const int max_evaluations = 200;
    const std::array<std::array<double, 3>, 4> starts = {{// C, a, b
                                                          {1.0, 2.0, 1.0},
                                                          {0.2, 3.0, 2.0},
                                                          {2.0, 1.0, 0.5},
                                                          {10.0, 4.0, 1.0}}};
    for (std::size_t s = 0; s < starts.size(); ++s) {
      if (s == 2 && std::isfinite(best.status.chi2)) break;
      Eigen::VectorXd start(kParameters);
      start << gaussian.beta[0], std::max(gaussian.beta[1], 1e-3), std::log(starts[s][0]), std::log(starts[s][1]),
          std::log(starts[s][2]);
      LeastSquaresFit trial = fit_least_squares(bins.log_density, unit, false, model, start, max_evaluations);
      if (!trial.status.insufficient_data && trial.status.chi2 < best.status.chi2) best = std::move(trial);
    }
  }
  if (std::isfinite(best.status.chi2)) {
    const FitStatus bookkeeping = out.fit;
    out.fit = best.status;
    out.fit.n_excluded = bins.n_excluded;
    out.fit.x_min = bookkeeping.x_min;
    out.fit.x_max = bookkeeping.x_max;
    const Eigen::VectorXd err = best.covariance.diagonal().cwiseSqrt();
    out.A = exp_parameter(best.theta[0], err[0]);
    out.B = {best.theta[1], err[1]};
    out.C = exp_parameter(best.theta[2], err[2]);
    out.a = exp_parameter(best.theta[3], err[3]);
    out.b = exp_parameter(best.theta[4], err[4]);
    out.tail_constrained = true;
    return out;
  }

  // No tail the data can constrain: report the Gaussian, errors scaled by its χ²/dof.
  const int dof = n - 2;
  const double chi2_per_dof = gaussian.chi2 / dof;
  const Eigen::MatrixXd covariance = (design.transpose() * design).inverse() * chi2_per_dof;
  out.fit.insufficient_data = false;
  out.fit.reason.clear();
  out.fit.dof = dof;
  out.fit.chi2 = gaussian.chi2;
  out.fit.chi2_per_dof = chi2_per_dof;
  out.fit.error_scale = chi2_per_dof;
  out.A = exp_parameter(gaussian.beta[0], std::sqrt(covariance(0, 0)));
  out.B = {gaussian.beta[1], std::sqrt(covariance(1, 1))};
  out.tail_constrained = false;
  out.note = n > kParameters ? "tail parameters C, a, b not constrained by the data: pure Gaussian fit"
                             : "too few bins for the tail parameters: pure Gaussian fit";
  return out;
}

TailWeight tail_weight(const engine::GammaHistogram& h, double k_sigma) {
  TailWeight out;
  out.k_sigma = k_sigma;
  const std::size_t n = h.edges.empty() ? 0 : std::min(h.density.size(), h.edges.size() - 1);
  // Cumulative weight at each upper edge; the median interpolated linearly inside its bin (the
  // density is uniform in r within a bin).
  double cumulative = 0, median = 0;
  for (std::size_t k = 0; k < n && median == 0; ++k) {
    const double lo = h.edges[k], hi = h.edges[k + 1];
    if (!(lo > 0) || !(hi > lo) || !std::isfinite(h.density[k]) || h.density[k] < 0) continue;
    const double w = h.density[k] * (hi - lo);
    if (cumulative + w >= 0.5 && w > 0) median = lo + (0.5 - cumulative) / h.density[k];
    cumulative += w;
  }
  if (!(median > 0)) {
    out.reason = "the histogram holds less than half of the values: no median";
    return out;
  }
  // σ_core = median(r)/Φ⁻¹(3/4)
  out.sigma_core = median / 0.6744897501960817;
  // r_t: the first bin edge at or above k·σ_core, so that no bin is split (the density varies
  // steeply inside a bin on the Gaussian's flank); W_G is the Gaussian's weight beyond that edge.
  out.threshold = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k <= n; ++k) {
    if (h.edges[k] >= k_sigma * out.sigma_core) {
      out.threshold = h.edges[k];
      break;
    }
  }
  if (!std::isfinite(out.threshold)) {
    out.reason = "k sigma_core lies beyond the histogram's range";
    return out;
  }
  // W_G = erfc(r_t/(σ_core√2))
  out.gaussian_weight = std::erfc(out.threshold / (out.sigma_core * std::sqrt(2.0)));

  double weight = 0, sum_w2 = 0;
  std::vector<double> log_r, log_p;
  for (std::size_t k = 0; k < n; ++k) {
    const double lo = h.edges[k], hi = h.edges[k + 1];
    if (lo < out.threshold || !(hi > lo) || !std::isfinite(h.density[k])) continue;
    const double w = h.density[k] * (hi - lo);
    weight += w;
    sum_w2 += w * w;
    if (h.density[k] > 0) {
      log_r.push_back(0.5 * (std::log(lo) + std::log(hi)));
      log_p.push_back(std::log(h.density[k]));
    }
  }
  out.measured = true;
  out.weight = weight;
  out.weight_error = std::numeric_limits<double>::quiet_NaN();
  if (log_r.size() >= 3) {
    Eigen::MatrixXd design(Eigen::Index(log_r.size()), 2);
    Eigen::VectorXd y(Eigen::Index(log_r.size()));
    for (std::size_t i = 0; i < log_r.size(); ++i) {
      design(Eigen::Index(i), 0) = 1;
      design(Eigen::Index(i), 1) = log_r[i];
      y[Eigen::Index(i)] = log_p[i];
    }
    const LinearSolution line = solve_weighted_linear(design, y, Eigen::VectorXd::Ones(y.size()));
    if (line.ok) {
      // s² = χ²/(n − 2) of the unweighted line, σ_W = s·√Σ w_k²
      const double s = std::sqrt(line.chi2 / double(log_r.size() - 2));
      out.weight_error = s * std::sqrt(sum_w2);
    }
  }
  // ln(W/W_G) − ln 2, σ = σ_W/W
  out.log_excess = weight > 0 ? std::log(weight / out.gaussian_weight) - std::log(2.0)
                              : -std::numeric_limits<double>::infinity();
  out.log_excess_error = weight > 0 ? out.weight_error / weight : std::numeric_limits<double>::quiet_NaN();
  if (!(weight > 0)) out.reason = "no value beyond the threshold";
  return out;
}

}  // namespace granular::analysis
