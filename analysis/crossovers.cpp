#include "analysis/crossovers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace granular::analysis {
namespace {

bool has_error(double e) { return std::isfinite(e) && e > 0; }

// The relative error σ_I/I of a run's measured I (0 when it has none).
double relative_I_error(double I, double I_error) {
  return has_error(I_error) && I > 0 ? I_error / I : 0;
}

// σ_u of u* = (1 − t)u₁ + t u₂ from the ends' own ln I errors ε₁, ε₂ (t at the interpolated zero;
// clamped to the bracket for a zero it places outside): σ² = (1 − t)²ε₁² + t²ε₂².
double abscissa_error(double t, double epsilon_1, double epsilon_2) {
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot((1 - t) * epsilon_1, t * epsilon_2);
}

std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

// The interpolation's error of the chord's zero u_chord in ln I: g is not straight in u = ln I
// (δZ_bulk is convex, so the chord's zero lies low by up to 14 % of I* at a factor-3 bracket on
// the committed stores), and the difference between the chord's zero and the zero of the
// parabola through the bracket's runs and a third run is the size of that error. The parabola,
// by divided differences, with x = u − u₁ and Δ = u₂ − u₁:
//   g(x) = g₁ + x [s₁₂ + c (x − Δ)],  s₁₂ = (g₂ − g₁)/Δ,  c = (s₂₃ − s₁₂)/(u₃ − u₁),
// has exactly one zero in the bracket (g₁, g₂ of opposite signs), found by bisection.
double parabola_minus_chord(double u1, double g1, double u2, double g2, double u3, double g3,
                            double u_chord) {
  const double s12 = (g2 - g1) / (u2 - u1), s23 = (g3 - g2) / (u3 - u2);
  const double c = (s23 - s12) / (u3 - u1);
  auto g = [&](double x) { return g1 + x * (s12 + c * (x - (u2 - u1))); };
  double a = 0, b = u2 - u1;
  for (int k = 0; k < 60; ++k) {
    const double m = 0.5 * (a + b);
    if ((g(a) < 0) == (g(m) < 0))
      a = m;
    else
      b = m;
  }
  return std::abs(u1 + 0.5 * (a + b) - u_chord);
}

// The same for a bracket (k, k + 1) of a column sorted by I: the larger of the two parabolas', each
// through the bracket and a run on one side (on the isostatic shape, noise-free, one side's alone
// can fall to 0.4 of the chord's bias and the larger stays 1.3-3 times it); 0 when no run
// qualifies. The run on a side is the nearest at least half the bracket's width Δ from it: the
// parabola's zero moves with that run's g by its Lagrange weight, Δ²/(4(Δ + h)h) at the bracket's
// middle for a run h beyond its end, at most 1/6 for h ≥ Δ/2 against ~1/2 for each of the two
// bracketing runs, so that the term measures the bend, not one run's noise (at h = Δ/7 the weight
// is 1.6).
template <class Sample>
double interpolation_error(const std::vector<Sample>& column, std::size_t k, double u_chord) {
  const double u1 = std::log(column[k].I), u2 = std::log(column[k + 1].I), half = (u2 - u1) / 2;
  auto parabola_with = [&](const Sample& third) {
    return parabola_minus_chord(u1, column[k].g, u2, column[k + 1].g, std::log(third.I), third.g,
                                u_chord);
  };
  double error = 0;
  for (std::size_t j = k; j-- > 0;)
    if (u1 - std::log(column[j].I) >= half) {
      error = parabola_with(column[j]);
      break;
    }
  for (std::size_t j = k + 2; j < column.size(); ++j)
    if (std::log(column[j].I) - u2 >= half) {
      error = std::max(error, parabola_with(column[j]));
      break;
    }
  return error;
}

// The point where g = 0 on the edge from a to b (opposite signs), in (ln S, ln I).
CrossingPoint edge_point(const GridSample& a, const GridSample& b, bool along_S) {
  const double s1 = std::log(a.S), s2 = std::log(b.S), u1 = std::log(a.I), u2 = std::log(b.I);
  const double d = a.g - b.g;
  // t* = g₁/D
  const double t = a.g / d;
  // Along I both ends share their column's constant; along S the two constants are independent.
  const double common = along_S ? 0.0 : a.common_error;
  const double own_a = along_S ? std::hypot(a.g_error, a.common_error) : a.g_error;
  const double own_b = along_S ? std::hypot(b.g_error, b.common_error) : b.g_error;
  const bool propagated = has_error(own_a) && has_error(own_b) && std::isfinite(common);
  double sigma_t = 1 / std::sqrt(12.0);
  bool poorly_resolved = false;
  if (propagated) {
    // σ_t² = (g₂²σ₁² + g₁²σ₂²)/D⁴ + σ_c²/D²
    sigma_t = std::sqrt((b.g * b.g * own_a * own_a + a.g * a.g * own_b * own_b) / std::pow(d, 4) +
                        common * common / (d * d));
    poorly_resolved = std::abs(d) < 2 * std::hypot(own_a, own_b);
    if (poorly_resolved) sigma_t = std::max(sigma_t, 1 / std::sqrt(12.0));
  }
  CrossingPoint p;
  p.along_S = along_S;
  p.S = std::exp(s1 + t * (s2 - s1));
  p.I = std::exp(u1 + t * (u2 - u1));
  // σ_S = S*·|Δs|σ_t, σ_I = I*·|Δu|σ_t, with the two runs' own errors of ln I in quadrature
  p.S_error = p.S * std::abs(s2 - s1) * sigma_t;
  p.I_error = p.I * std::hypot(std::abs(u2 - u1) * sigma_t,
                               abscissa_error(t, relative_I_error(a.I, a.I_error),
                                              relative_I_error(b.I, b.I_error)));
  p.S_below = a.S;
  p.S_above = b.S;
  p.I_below = a.I;
  p.I_above = b.I;
  p.error_from_bracket = !propagated;
  p.poorly_resolved = poorly_resolved;
  return p;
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

  // The first sign change's edge, as the contour's (edge_point); then the interpolation's error,
  // and with several changes the span of all of them.
  const std::size_t k = changes.front();
  const auto grid = [&](const CrossingSample& c) {
    return GridSample{S, c.I, c.g, c.g_error, common_error, c.I_error};
  };
  out.found = true;
  out.point = edge_point(grid(samples[k]), grid(samples[k + 1]), false);
  out.point.S = S;
  out.point.interpolation_error = interpolation_error(samples, k, std::log(out.point.I));
  double sigma_u = std::hypot(out.point.I_error / out.point.I, out.point.interpolation_error);
  if (changes.size() > 1) {
    // Several sign changes: the crossing is only known to lie within all of them.
    const double span = std::log(samples[changes.back() + 1].I / samples[k].I);
    sigma_u = std::max(sigma_u, span / std::sqrt(12.0));
  }
  out.point.I_error = out.point.I * sigma_u;
  out.point.sign_changes = static_cast<int>(changes.size());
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

namespace {

bool same_S(double l, double r) { return std::abs(l - r) <= 1e-9 * std::max(std::abs(l), std::abs(r)); }

// g = 0 counts as the positive side, as in locate_crossing.
bool negative(const GridSample& s) { return s.g < 0; }

std::size_t nearest_in_log_I(const std::vector<GridSample>& column, double I) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < column.size(); ++k) {
    if (std::abs(std::log(column[k].I / I)) < std::abs(std::log(column[best].I / I))) best = k;
  }
  return best;
}

// S* of the along-S points outside the I range [I_lo, I_hi] spanned by the runs that bracket the
// along-I crossings (inside it the line may be bending between two crossings), when ≥ 2 of them
// lie between one pair of S.
void vertical_part(CrossoverLine& line, double I_lo, double I_hi) {
  std::vector<const CrossingPoint*> outside;
  for (const CrossingPoint& p : line.points) {
    if (p.along_S && (p.I < I_lo * (1 - 1e-9) || p.I > I_hi * (1 + 1e-9))) outside.push_back(&p);
  }
  if (outside.size() < 2) return;
  for (const CrossingPoint* p : outside) {
    if (!same_S(p->S_below, outside.front()->S_below)) return;  // runs across several S: not one S*
  }
  // Weighted mean of s = ln S, w = 1/σ_s², σ_s = σ_S/S; widened by √(χ²/dof) when the points
  // scatter more than their errors.
  double sum_w = 0, sum_ws = 0;
  for (const CrossingPoint* p : outside) {
    const double sigma_s = std::max(p->S_error / p->S, 1e-12);
    sum_w += 1 / (sigma_s * sigma_s);
    sum_ws += std::log(p->S) / (sigma_s * sigma_s);
  }
  const double mean_s = sum_ws / sum_w;
  double chi2 = 0;
  for (const CrossingPoint* p : outside) {
    const double sigma_s = std::max(p->S_error / p->S, 1e-12);
    chi2 += std::pow((std::log(p->S) - mean_s) / sigma_s, 2);
  }
  const double scale = std::max(1.0, std::sqrt(chi2 / double(outside.size() - 1)));
  const double S_star = std::exp(mean_s);
  line.S_star = {S_star, S_star * scale / std::sqrt(sum_w)};
  line.S_star_points = static_cast<int>(outside.size());
  line.S_star_I_min = outside.front()->I;
  line.S_star_I_max = outside.front()->I;
  for (const CrossingPoint* p : outside) {
    line.S_star_I_min = std::min(line.S_star_I_min, p->I);
    line.S_star_I_max = std::max(line.S_star_I_max, p->I);
  }
}

}  // namespace

void locate_contour(CrossoverLine& line, const std::vector<GridSample>& all_samples) {
  line.points.clear();
  line.missing.clear();
  line.fit = {};
  line.beta = {};
  line.S_star = {};
  line.S_star_points = 0;
  line.n_runs = 0;
  line.shape = "not found";
  line.not_found_reason.clear();

  // Columns of runs at one S, each sorted by I.
  std::vector<GridSample> samples = all_samples;
  std::erase_if(samples, [](const GridSample& s) {
    return !std::isfinite(s.g) || !std::isfinite(s.I) || !(s.I > 0) || !std::isfinite(s.S) || !(s.S > 0);
  });
  line.n_runs = static_cast<int>(samples.size());
  std::sort(samples.begin(), samples.end(),
            [](const GridSample& l, const GridSample& r) { return l.S < r.S || (l.S == r.S && l.I < r.I); });
  std::vector<std::vector<GridSample>> columns;
  for (const GridSample& s : samples) {
    if (columns.empty() || !same_S(columns.back().front().S, s.S)) columns.emplace_back();
    columns.back().push_back(s);
  }
  for (auto& column : columns) {
    std::sort(column.begin(), column.end(), [](const auto& l, const auto& r) { return l.I < r.I; });
  }
  if (samples.empty()) {
    line.not_found_reason = "no run with a finite value";
    return;
  }

  // Along I at each S.
  std::vector<Observation> along_I;
  std::vector<double> multiple_at;
  double I_lo = std::numeric_limits<double>::infinity(), I_hi = -I_lo;
  for (const auto& column : columns) {
    const double S = column.front().S;
    if (column.size() < 2) {
      line.missing.push_back({S, "fewer than 2 runs with a finite value"});
      continue;
    }
    int changes = 0;
    for (std::size_t k = 0; k + 1 < column.size(); ++k) {
      if (negative(column[k]) == negative(column[k + 1])) continue;
      CrossingPoint p = edge_point(column[k], column[k + 1], false);
      p.S = S;
      // σ_I/I = hypot(what edge_point gives, the interpolation's error in ln I)
      p.interpolation_error = interpolation_error(column, k, std::log(p.I));
      p.I_error = p.I * std::hypot(p.I_error / p.I, p.interpolation_error);
      p.sign_changes = 0;  // set below, once they are counted
      line.points.push_back(p);
      ++changes;
    }
    if (changes == 0) {
      line.missing.push_back({S, std::string("no sign change over I in ") +
                                     range_text(column.front().I, column.back().I) +
                                     (negative(column.front()) ? ": below zero at every run" : ": above zero at every run")});
      continue;
    }
    for (auto it = line.points.end() - changes; it != line.points.end(); ++it) {
      it->sign_changes = changes;
      I_lo = std::min(I_lo, it->I_below);
      I_hi = std::max(I_hi, it->I_above);
    }
    if (changes == 1) {
      along_I.push_back({S, line.points.back().I, line.points.back().I_error});
    } else {
      multiple_at.push_back(S);
    }
  }

  // Along S between neighbouring columns, at mutually nearest I.
  for (std::size_t c = 0; c + 1 < columns.size(); ++c) {
    const auto& left = columns[c];
    const auto& right = columns[c + 1];
    for (std::size_t k = 0; k < left.size(); ++k) {
      const std::size_t j = nearest_in_log_I(right, left[k].I);
      if (nearest_in_log_I(left, right[j].I) != k) continue;
      if (negative(left[k]) == negative(right[j])) continue;
      line.points.push_back(edge_point(left[k], right[j], true));
    }
  }

  if (line.points.empty()) {
    line.not_found_reason = "g has one sign over the whole grid (" + std::string(negative(samples.front()) ? "below" : "above") +
                            " zero at every run)";
    return;
  }
  vertical_part(line, I_lo, I_hi);
  if (!multiple_at.empty()) {
    std::ostringstream s;
    s << "g changes sign more than once along I at S =";
    for (double S : multiple_at) s << " " << S;
    s << ": the line is not a function of S there, no power law";
    line.shape = "not a function of S";
    line.not_found_reason = s.str();
    return;
  }
  if (along_I.empty()) {
    line.shape = "vertical";
    line.not_found_reason = "the line crosses no S value (it runs between S values at every I): no power law in S";
    return;
  }
  line.shape = "function of S";
  line.fit = fit_power_law(along_I);
  if (line.fit.fit.insufficient_data) {
    line.not_found_reason = "crossings along I at " + std::to_string(along_I.size()) +
                            " S values; a power law in S needs at least 3 distinct S (" + line.fit.fit.reason + ")";
    line.fit.fit.reason = line.not_found_reason;
    return;
  }
  line.beta = {-line.fit.exponent.value, line.fit.exponent.error};
}

}  // namespace granular::analysis
