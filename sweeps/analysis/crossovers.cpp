#include "sweeps/analysis/crossovers.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace granular::analysis {
namespace {

bool has_error(double e) { return std::isfinite(e) && e > 0; }

std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

}  // namespace

CrossingSearch locate_crossing(double S, std::vector<CrossingSample> samples, double common_error) {
  CrossingSearch out;
  std::erase_if(samples, [](const CrossingSample& s) { return !std::isfinite(s.g) || !(s.I > 0) || !std::isfinite(s.I); });
  std::sort(samples.begin(), samples.end(), [](const auto& l, const auto& r) { return l.I < r.I; });
  if (samples.size() < 2) {
    out.reason = "fewer than 2 runs with a finite value";
    return out;
  }
  // g = 0 counts as the positive side, so that a run sitting exactly on the line is found.
  auto negative = [](const CrossingSample& s) { return s.g < 0; };
  std::vector<std::size_t> changes;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    if (negative(samples[i]) != negative(samples[i + 1])) changes.push_back(i);
  }
  if (changes.empty()) {
    out.reason = std::string("no sign change over I in ") + range_text(samples.front().I, samples.back().I) +
                 (negative(samples.front()) ? ": below zero at every run" : ": above zero at every run");
    return out;
  }

  const CrossingSample& lo = samples[changes.front()];
  const CrossingSample& hi = samples[changes.front() + 1];
  const double u1 = std::log(lo.I), u2 = std::log(hi.I);
  const double delta = u2 - u1, d = lo.g - hi.g;
  // u* = u₁ + g₁ Δ / (g₁ − g₂)
  const double u_star = u1 + lo.g * delta / d;

  double sigma_u = 0;
  const bool propagated = has_error(lo.g_error) && has_error(hi.g_error) && std::isfinite(common_error);
  if (propagated) {
    // σ_u² = Δ²/D⁴ (g₂²σ₁² + g₁²σ₂²) + (Δ/D)² σ_c²
    sigma_u = std::sqrt(delta * delta / std::pow(d, 4) *
                            (hi.g * hi.g * lo.g_error * lo.g_error + lo.g * lo.g * hi.g_error * hi.g_error) +
                        std::pow(delta / d, 2) * common_error * common_error);
  } else {
    // Bracket resolution: u* uniform on [u₁, u₂].
    sigma_u = delta / std::sqrt(12.0);
  }
  const bool poorly_resolved =
      propagated && std::abs(d) < 2 * std::sqrt(lo.g_error * lo.g_error + hi.g_error * hi.g_error);
  if (poorly_resolved) sigma_u = std::max(sigma_u, delta / std::sqrt(12.0));
  if (changes.size() > 1) {
    // Several sign changes: the crossing is only known to lie within all of them.
    const double span = std::log(samples[changes.back() + 1].I) - u1;
    sigma_u = std::max(sigma_u, span / std::sqrt(12.0));
  }

  out.found = true;
  out.point.S = S;
  out.point.I = std::exp(u_star);
  out.point.I_error = out.point.I * sigma_u;
  out.point.I_below = lo.I;
  out.point.I_above = hi.I;
  out.point.error_from_bracket = !propagated;
  out.point.sign_changes = static_cast<int>(changes.size());
  out.point.poorly_resolved = poorly_resolved;
  return out;
}

void fit_crossover_line(CrossoverLine& line, const std::vector<CrossingSearch>& searches_by_S,
                        const std::vector<double>& S_values) {
  line.points.clear();
  line.missing.clear();
  std::vector<Observation> observations;
  for (std::size_t k = 0; k < searches_by_S.size() && k < S_values.size(); ++k) {
    const CrossingSearch& search = searches_by_S[k];
    if (search.found) {
      line.points.push_back(search.point);
      observations.push_back({search.point.S, search.point.I, search.point.I_error});
    } else {
      line.missing.push_back({S_values[k], search.reason});
    }
  }
  line.fit = fit_power_law(observations);
  if (line.fit.fit.insufficient_data) {
    line.fit.fit.reason = "crossings at " + std::to_string(line.points.size()) +
                          " S values; a power law in S needs at least 3 distinct S (" + line.fit.fit.reason + ")";
    line.beta = {};
    return;
  }
  line.beta = {-line.fit.exponent.value, line.fit.exponent.error};
}

}  // namespace granular::analysis
