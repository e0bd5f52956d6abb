#include "analysis/campaign_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace granular::analysis {
namespace {

bool same_value(double l, double r) { return std::abs(l - r) <= 1e-9 * std::max(std::abs(l), std::abs(r)); }

// Distinct values, ascending, merged within the relative tolerance.
std::vector<double> distinct_values(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  std::vector<double> out;
  for (double v : values) {
    if (out.empty() || !same_value(out.back(), v)) out.push_back(v);
  }
  return out;
}

std::vector<RunPoint> runs_at_S(const std::vector<RunPoint>& runs, double S) {
  std::vector<RunPoint> out;
  for (const RunPoint& r : runs) {
    if (same_value(r.S, S)) out.push_back(r);
  }
  return out;
}

std::vector<Observation> against_I(const std::vector<RunPoint>& runs, engine::Estimate RunPoint::*field) {
  std::vector<Observation> out;
  for (const RunPoint& r : runs) out.push_back({r.I, (r.*field).mean, (r.*field).error});
  return out;
}

// The three named parameters of an offset power law y = c + a·x^p.
struct OffsetPowerLawParameters {
  FitStatus fit;
  Parameter offset, amplitude, exponent;
};

OffsetPowerLawParameters single_offset_fit(const std::vector<Observation>& points) {
  const OffsetPowerLawFit f = fit_offset_power_law(points);
  if (f.fit.insufficient_data) return {f.fit, {}, {}, {}};
  return {f.fit, f.offsets[0], f.amplitude, f.exponent};
}

MuFit mu_fit(const std::vector<RunPoint>& runs) {
  const auto f = single_offset_fit(against_I(runs, &RunPoint::mu));
  return {f.fit, f.offset, f.amplitude, f.exponent};
}

// φ = φc − b·I^β is the offset power law with amplitude −b.
PhiFit phi_fit(const std::vector<RunPoint>& runs) {
  const auto f = single_offset_fit(against_I(runs, &RunPoint::phi));
  return {f.fit, f.offset, {-f.amplitude.value, f.amplitude.error}, f.exponent};
}

DeltaZFit dZ_fit(const std::vector<RunPoint>& runs, engine::Estimate RunPoint::*count) {
  const auto f = single_offset_fit(against_I(runs, count));
  return {f.fit, f.offset, f.amplitude, f.exponent};
}

MuCollapseFit mu_collapse_fit(const std::vector<RunPoint>& runs, const std::vector<double>& S_values) {
  std::vector<Observation> points;
  for (const RunPoint& r : runs) {
    const auto g = std::find_if(S_values.begin(), S_values.end(), [&r](double S) { return same_value(S, r.S); });
    points.push_back({r.I, r.mu.mean, r.mu.error, int(g - S_values.begin())});
  }
  UsableObservations usable = usable_observations(points, true);
  // Only the S values keeping a usable μ get an offset, so that none is left unconstrained.
  std::vector<int> group_of_S(S_values.size(), -1);
  for (const Observation& p : usable.kept) group_of_S[p.group] = 0;
  MuCollapseFit out;
  for (std::size_t k = 0; k < S_values.size(); ++k) {
    if (group_of_S[k] < 0) continue;
    group_of_S[k] = int(out.S.size());
    out.S.push_back(S_values[k]);
  }
  for (Observation& p : usable.kept) p.group = group_of_S[p.group];

  const OffsetPowerLawFit f = fit_offset_power_law(usable.kept, std::max<int>(1, int(out.S.size())));
  out.fit = f.fit;
  out.fit.n_excluded = usable.n_excluded;
  if (f.fit.insufficient_data) {
    if (!usable.why_excluded.empty()) out.fit.reason += " (excluded: " + usable.why_excluded + ")";
    out.S.clear();
    return out;
  }
  out.mu_c = f.offsets;
  out.a = f.amplitude;
  out.alpha = f.exponent;
  return out;
}

PowerLawFit minus_dZ0_law(const std::vector<AtS<DeltaZFit>>& per_S) {
  std::vector<Observation> points;
  for (const auto& at : per_S) {
    if (!at.fit.fit.insufficient_data) points.push_back({at.S, -at.fit.dZ0.value, at.fit.dZ0.error});
  }
  PowerLawFit f = fit_power_law(points);
  if (f.fit.insufficient_data) f.fit.reason = "from " + std::to_string(points.size()) + " per-S δZ fits: " + f.fit.reason;
  return f;
}

// μc at S for the μ = 2μc line: the per-S fit if it has one, else the collapse fit's μc(S).
bool mu_c_at(const MuPAnalysis& a, double S, Parameter& mu_c, std::string& source) {
  for (const auto& at : a.mu_per_S) {
    if (same_value(at.S, S) && !at.fit.fit.insufficient_data) {
      mu_c = at.fit.mu_c;
      source = "per-S fit";
      return true;
    }
  }
  for (std::size_t g = 0; g < a.mu_collapse.S.size(); ++g) {
    if (same_value(a.mu_collapse.S[g], S)) {
      mu_c = a.mu_collapse.mu_c[g];
      source = "collapse fit";
      return true;
    }
  }
  return false;
}

double log_ratio(double numerator, double denominator) {
  return numerator > 0 && denominator > 0 ? std::log(numerator / denominator) : std::nan("");
}

Crossovers crossovers(const MuPAnalysis& a, const std::vector<RunPoint>& runs) {
  Crossovers c;
  c.isostatic = named_line("isostatic", std::string(fit_count().key) + " = 0",
                           std::string("g = ") + fit_count().key + " (" + fit_count().meaning + "), errors from the runs");
  c.kinetic_potential = named_line("kinetic_potential", "dEk = dEp",
                         "g = ln(dEk/dEp); dEp is stored without an error, so I* errors are the bracket's resolution");
  c.potential_geometric = named_line("potential_geometric", "dEp = dEg",
                           "g = ln(dEp/dEg); stored without errors, so I* errors are the bracket's resolution");
  c.gamma_tails = named_line("gamma_tails", "W(r > 3 sigma_core) = 2 W_Gauss",
                             "g = ln(W/W_G) - ln 2: W the weight of the p.d.f. of r = |Gamma_dot - gamma_dot|/gamma_dot "
                             "beyond 3 sigma_core (sigma_core = median(r)/0.6745), W_G = erfc(3/sqrt 2) a Gaussian's; "
                             "errors from the tail's bin-to-bin scatter; runs without a histogram are left out");
  c.mu_doubling = named_line("mu_doubling", "mu = 2 mu_c",
                   "g = mu - 2 mu_c(S), mu_c from the per-S fit (else the collapse fit); its error enters as a "
                   "common offset");
  std::vector<GridSample> g_iso, g_kp, g_pg, g_tails, g_mu;
  std::vector<double> S_without_mu_c;
  for (const RunPoint& r : runs) {
    const engine::Estimate& dZ = r.*fit_count().value;
    g_iso.push_back({r.S, r.I, dZ.mean, dZ.error, 0, r.I_error, r.I_target});
    // σ of ln(dEk/dEp) from dEk alone would understate it, so no error is passed: bracket.
    g_kp.push_back({r.S, r.I, log_ratio(r.dEk.mean, r.dEp), 0, 0, r.I_error, r.I_target});
    g_pg.push_back({r.S, r.I, log_ratio(r.dEp, r.dEg), 0, 0, r.I_error, r.I_target});
  }
  for (const RunGammaPdfFit& g : a.gamma_pdf) {
    if (g.tail.measured)
      g_tails.push_back(
          {g.S, g.I, g.tail.log_excess, g.tail.log_excess_error, 0, g.I_error, g.I_target});
  }
  for (double S : a.S_values) {
    Parameter mu_c;
    std::string source;
    if (!mu_c_at(a, S, mu_c, source)) {
      S_without_mu_c.push_back(S);
      continue;
    }
    for (const RunPoint& r : runs_at_S(runs, S))
      g_mu.push_back({r.S, r.I, r.mu.mean - 2 * mu_c.value, r.mu.error, 2 * mu_c.error, r.I_error,
                      r.I_target});
  }
  c.isostatic.samples = g_iso;
  c.kinetic_potential.samples = g_kp;
  c.potential_geometric.samples = g_pg;
  c.gamma_tails.samples = g_tails;
  c.mu_doubling.samples = g_mu;
  locate_contour(c.isostatic, g_iso);
  locate_contour(c.kinetic_potential, g_kp);
  locate_contour(c.potential_geometric, g_pg);
  locate_contour(c.gamma_tails, g_tails);
  locate_contour(c.mu_doubling, g_mu);
  for (double S : S_without_mu_c) c.mu_doubling.missing.push_back({S, "no fitted mu_c at this S"});
  std::sort(c.mu_doubling.missing.begin(), c.mu_doubling.missing.end(),
            [](const MissingCrossing& l, const MissingCrossing& r) { return l.S < r.S; });
  if (g_mu.empty()) c.mu_doubling.not_found_reason = "no fitted mu_c at any S";
  return c;
}

}  // namespace

bool usable_status(const std::string& status) { return measuring_status(status); }

MuPAnalysis analyse_mu_p(double mu_p, const std::vector<RunPoint>& all_runs) {
  MuPAnalysis a;
  a.mu_p = mu_p;
  a.n_runs = static_cast<int>(all_runs.size());
  std::vector<RunPoint> runs;
  std::vector<double> S_values;
  for (const RunPoint& r : all_runs) {
    if (unfinished_status(r.status)) continue;
    if (simple_shear_exclusion(r)) {
      ++a.n_excluded;
      continue;
    }
    runs.push_back(r);
    S_values.push_back(r.S);
  }
  a.n_usable = static_cast<int>(runs.size());
  a.S_values = distinct_values(S_values);

  a.mu_global = mu_fit(runs);
  a.mu_collapse = mu_collapse_fit(runs, a.S_values);
  std::vector<Observation> dEk;
  for (const RunPoint& r : runs) dEk.push_back({r.I, r.dEk.mean, r.dEk.error});
  a.dEk_vs_I = fit_power_law(dEk);

  // Each S's runs, selected once for the μ, φ and three δZ fits.
  std::vector<std::vector<RunPoint>> runs_by_S;
  for (double S : a.S_values) runs_by_S.push_back(runs_at_S(runs, S));
  for (std::size_t k = 0; k < a.S_values.size(); ++k) {
    const int n = static_cast<int>(runs_by_S[k].size());
    a.mu_per_S.push_back({a.S_values[k], n, mu_fit(runs_by_S[k])});
    a.phi_per_S.push_back({a.S_values[k], n, phi_fit(runs_by_S[k])});
  }
  for (const CountingRule& rule : kCountingRules) {
    DeltaZByCount fits{rule.key, {}, {}};
    for (std::size_t k = 0; k < a.S_values.size(); ++k)
      fits.per_S.push_back({a.S_values[k], static_cast<int>(runs_by_S[k].size()), dZ_fit(runs_by_S[k], rule.value)});
    fits.minus_dZ0_vs_S = minus_dZ0_law(fits.per_S);
    a.dZ_by_count.push_back(std::move(fits));
  }
  // The chosen count (counting_rules.hpp) is the one the crossovers and the figures use.
  a.dZ_per_S = a.dZ_by_count[kFitCount].per_S;
  a.minus_dZ0_vs_S = a.dZ_by_count[kFitCount].minus_dZ0_vs_S;

  for (const RunPoint& r : runs) {
    if (!r.gamma_pdf.density.empty())
      a.gamma_pdf.push_back({r.S, r.I, r.I_error,
                             r.gamma_pdf_fit ? *r.gamma_pdf_fit : fit_gamma_pdf(r.gamma_pdf),
                             tail_weight(r.gamma_pdf), r.I_target});
  }
  a.crossovers = crossovers(a, runs);
  return a;
}

CampaignAnalysis analyse_campaign(const std::vector<RunPoint>& runs) {
  CampaignAnalysis out;
  out.n_runs = static_cast<int>(runs.size());
  std::vector<double> mu_ps;
  for (const RunPoint& r : runs) {
    if (usable_status(r.status)) {
      mu_ps.push_back(r.mu_p);
    } else {
      ++out.n_skipped;
    }
  }
  for (double mu_p : distinct_values(mu_ps)) {
    std::vector<RunPoint> of_mu_p;
    for (const RunPoint& r : runs) {
      if (same_value(r.mu_p, mu_p)) of_mu_p.push_back(r);
    }
    out.by_mu_p.push_back(analyse_mu_p(mu_p, of_mu_p));
  }
  for (const RunPoint& r : runs) {
    if (unfinished_status(r.status)) continue;
    if (auto exclusion = simple_shear_exclusion(r))
      out.excluded.push_back({r.run_id, r.S, r.I, r.I_target, r.mu_p, r.status, std::move(*exclusion)});
  }
  std::sort(out.excluded.begin(), out.excluded.end(), [](const ExcludedRun& l, const ExcludedRun& r) {
    return std::tie(l.mu_p, l.S, l.I_target, l.run_id) < std::tie(r.mu_p, r.S, r.I_target, r.run_id);
  });
  return out;
}

}  // namespace granular::analysis
