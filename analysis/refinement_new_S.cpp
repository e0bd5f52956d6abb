#include "analysis/refinement_new_S.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace granular::analysis {
namespace {

constexpr double kSameS = 5e-3;  // relative: an S this close to a column is that column

std::string text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}

bool located(const LineColumn& c) {
  return c.settled && c.I_star > 0 && std::isfinite(c.I_star) && std::isfinite(c.ln_error);
}

// The slope change between interval `k` (columns k, k+1) and its neighbour `j` (k−1 or k+1),
// and the midpoint error of interval k's chord that it implies; nullopt unless significant.
struct Bend {
  double slope_here = 0, slope_there = 0, sigma = 0, chord_error = 0;
};
std::optional<Bend> bend(const std::vector<LineColumn>& c, std::size_t k, std::size_t j) {
  // The three columns a < b < d of the two intervals; u(s) through them.
  const std::size_t a = std::min(k, j), b = a + 1, d = a + 2;
  if (d >= c.size() || !located(c[a]) || !located(c[b]) || !located(c[d])) return std::nullopt;
  const double s_a = std::log(c[a].S), s_b = std::log(c[b].S), s_d = std::log(c[d].S);
  const double u_a = std::log(c[a].I_star), u_b = std::log(c[b].I_star),
               u_d = std::log(c[d].I_star);
  const double left = s_b - s_a, right = s_d - s_b;
  const double p_left = (u_b - u_a) / left, p_right = (u_d - u_b) / right;
  // p_right − p_left = u_d/right − u_b (1/left + 1/right) + u_a/left, the u independent.
  const double sigma = std::sqrt(std::pow(c[d].ln_error / right, 2) +
                                 std::pow(c[b].ln_error * (1 / left + 1 / right), 2) +
                                 std::pow(c[a].ln_error / left, 2));
  const double change = p_right - p_left;
  if (!(std::abs(change) > 2 * sigma)) return std::nullopt;
  const double curvature = 2 * change / (left + right);
  const double width = k == a ? left : right;
  const bool here_is_left = k == a;
  return Bend{here_is_left ? p_left : p_right, here_is_left ? p_right : p_left, sigma,
              std::abs(curvature) * width * width / 8};
}

}  // namespace

std::vector<NewSStep> new_S_steps(const std::vector<LineColumn>& columns, double precision,
                                  std::optional<double> max_S_ratio, IRange S_bounds,
                                  IRange I_bounds) {
  std::vector<NewSStep> steps;
  for (std::size_t k = 0; k + 1 < columns.size(); ++k) {
    const LineColumn &low = columns[k], &high = columns[k + 1];
    if (!located(low) || !located(high)) continue;
    const double S_mid = round_significant(std::sqrt(low.S * high.S));
    if (std::abs(S_mid - low.S) <= kSameS * S_mid || std::abs(high.S - S_mid) <= kSameS * S_mid)
      continue;  // the interval is as narrow as a proposed S can resolve
    if (S_mid < S_bounds.lo * (1 - 1e-9) || S_mid > S_bounds.hi * (1 + 1e-9)) continue;

    std::optional<Bend> worst;
    for (const std::size_t j : {k - 1, k + 1}) {
      if (j >= columns.size() || (j == k - 1 && k == 0)) continue;
      const auto b = bend(columns, k, j);
      if (b && (!worst || b->chord_error > worst->chord_error)) worst = b;
    }
    const bool bends = worst && worst->chord_error > precision;
    const bool gap = max_S_ratio && high.S / low.S > *max_S_ratio;
    if (!bends && !gap) continue;

    NewSStep step;
    step.S_low = low.S;
    step.S_high = high.S;
    step.S_mid = S_mid;
    const double u_mid = 0.5 * (std::log(low.I_star) + std::log(high.I_star));
    const double sigma_mid = 0.5 * std::hypot(low.ln_error, high.ln_error);
    step.I_predicted = std::exp(u_mid);
    step.predicted_error = bends ? worst->chord_error : 0;
    const double h = std::clamp(std::max({step.predicted_error, 2 * sigma_mid, precision}),
                                std::log(1.25), std::log(3.1622776601683795));
    for (const double I : {step.I_predicted * std::exp(-h), step.I_predicted * std::exp(h)}) {
      const double run = round_significant(std::clamp(I, I_bounds.lo, I_bounds.hi));
      if (step.I_runs.empty() || std::abs(run - step.I_runs.back()) > kSameS * run)
        step.I_runs.push_back(run);
    }
    std::string why = "new S " + text(S_mid) + " between S " + text(low.S) + " (I* " +
                      text(low.I_star) + " +- " + text(100 * low.ln_error) + " %) and S " +
                      text(high.S) + " (I* " + text(high.I_star) + " +- " +
                      text(100 * high.ln_error) + " %): ";
    if (bends)
      why += "the line bends (slope " + text(worst->slope_here) + " here, " +
             text(worst->slope_there) + " beside, +- " + text(worst->sigma) +
             "), the interpolation's error there ~" + text(100 * step.predicted_error) +
             " % > the precision " + text(100 * precision) + " %";
    else
      why += "S ratio " + text(high.S / low.S) + " > max_S_ratio " + text(*max_S_ratio);
    step.reason = why + "; bracket the predicted I* " + text(step.I_predicted);
    steps.push_back(step);
  }
  return steps;
}

}  // namespace granular::analysis
