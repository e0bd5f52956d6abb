#include "server/http/api_json.hpp"

#include <cmath>

#include "store/transitions.hpp"

#include "analysis/fit_curves.hpp"
#include "server/campaign_refinement.hpp"
#include "server/results_json.hpp"
#include "server/schema_json.hpp"
#include "sweeps/json_input.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// A fit's bookkeeping: points used, χ²/dof, and why it is missing.
void put_status(json& out, const analysis::FitStatus& fit) {
  out["n"] = fit.n_points;
  out["n_excluded"] = fit.n_excluded;
  out["chi2_dof"] = number(fit.chi2_per_dof);
  out["insufficient_data"] = fit.insufficient_data;
  out["reason"] = fit.insufficient_data ? fit.reason : "";
}

void put_parameter(json& out, const std::string& key, const analysis::Parameter& p, bool missing) {
  out[key] = missing ? json(nullptr) : number(p.value);
  out[key + "_err"] = missing ? json(nullptr) : number(p.error);
}

// A fitted model sampled over the fitted range (fit_curves.hpp): {"x": [...], "y": [...]},
// both empty for an insufficient fit.
json curve_json(const analysis::Curve& curve) {
  json x = json::array(), y = json::array();
  for (double v : curve.x) x.push_back(number(v));
  for (double v : curve.y) y.push_back(number(v));
  return {{"x", std::move(x)}, {"y", std::move(y)}};
}

json mu_fit_json(const analysis::MuFit& f) {
  json out;
  put_status(out, f.fit);
  bool missing = f.fit.insufficient_data;
  put_parameter(out, "mu_c", f.mu_c, missing);
  put_parameter(out, "a", f.a, missing);
  put_parameter(out, "alpha", f.alpha, missing);
  out["curve"] = curve_json(analysis::curve_of(f));
  out["excess_curve"] = curve_json(analysis::excess_curve_of(f));
  return out;
}

json phi_fit_json(const analysis::PhiFit& f) {
  json out;
  put_status(out, f.fit);
  bool missing = f.fit.insufficient_data;
  put_parameter(out, "phi_c", f.phi_c, missing);
  put_parameter(out, "b", f.b, missing);
  put_parameter(out, "beta", f.beta, missing);
  out["curve"] = curve_json(analysis::curve_of(f));
  out["excess_curve"] = curve_json(analysis::excess_curve_of(f));
  return out;
}

json dZ_fit_json(const analysis::DeltaZFit& f) {
  json out;
  put_status(out, f.fit);
  bool missing = f.fit.insufficient_data;
  put_parameter(out, "dZ0", f.dZ0, missing);
  put_parameter(out, "c", f.c, missing);
  put_parameter(out, "gamma", f.gamma, missing);
  out["curve"] = curve_json(analysis::curve_of(f));
  return out;
}

json power_law_json(const analysis::PowerLawFit& f) {
  json out;
  put_status(out, f.fit);
  bool missing = f.fit.insufficient_data;
  put_parameter(out, "prefactor", f.prefactor, missing);
  put_parameter(out, "exponent", f.exponent, missing);
  out["curve"] = curve_json(analysis::curve_of(f));
  return out;
}

template <class Fit, class ToJson>
json per_S_json(const std::vector<analysis::AtS<Fit>>& fits, ToJson to_json) {
  json out = json::array();
  for (const auto& at : fits) {
    json entry = to_json(at.fit);
    entry["S"] = number(at.S);
    entry["runs"] = at.n_runs;
    out.push_back(std::move(entry));
  }
  return out;
}

json collapse_json(const analysis::MuCollapseFit& f) {
  json out;
  put_status(out, f.fit);
  bool missing = f.fit.insufficient_data;
  put_parameter(out, "a", f.a, missing);
  put_parameter(out, "alpha", f.alpha, missing);
  json mu_c = json::array();
  for (std::size_t k = 0; k < f.S.size() && k < f.mu_c.size(); ++k)
    mu_c.push_back({{"S", number(f.S[k])}, {"mu_c", number(f.mu_c[k].value)}, {"mu_c_err", number(f.mu_c[k].error)}});
  out["mu_c_by_S"] = std::move(mu_c);
  out["excess_curve"] = curve_json(analysis::excess_curve_of(f));
  return out;
}

// The finished runs the fits and crossovers left out, each with its rule and reason.
json excluded_json(const std::vector<analysis::ExcludedRun>& excluded) {
  json out = json::array();
  for (const auto& e : excluded)
    out.push_back({{"run_id", e.run_id},
                   {"S", number(e.S)},
                   {"I", number(e.I)},
                   {"I_target", number(e.I_target)},
                   {"mu_p", number(e.mu_p)},
                   {"status", e.status},
                   {"rule", analysis::to_string(e.exclusion.rule)},
                   {"reason", e.exclusion.reason}});
  return out;
}

json line_json(const analysis::CrossoverLine& line, const char* name) {
  json points = json::array();
  for (const auto& p : line.points)
    points.push_back({{"S", number(p.S)},
                      {"I", number(p.I)},
                      {"I_err", number(p.I_error)},
                      {"interpolation_err", number(p.interpolation_error)},
                      {"I_below", number(p.I_below)},
                      {"I_above", number(p.I_above)},
                      {"along", p.along_S ? "S" : "I"},
                      {"S_err", number(p.S_error)},
                      {"S_below", number(p.S_below)},
                      {"S_above", number(p.S_above)},
                      {"error_from_bracket", p.error_from_bracket}});
  json missing = json::array();
  for (const auto& m : line.missing) missing.push_back({{"S", number(m.S)}, {"reason", m.reason}});
  json fit = power_law_json(line.fit);
  put_parameter(fit, "beta", line.beta, line.fit.fit.insufficient_data);
  json vertical = nullptr;
  if (line.S_star_points > 0)
    vertical = {{"S", number(line.S_star.value)},
                {"S_err", number(line.S_star.error)},
                {"points", line.S_star_points},
                {"I_min", number(line.S_star_I_min)},
                {"I_max", number(line.S_star_I_max)}};
  return {{"name", name},
          {"definition", line.definition},
          {"note", line.note},
          {"shape", line.shape},
          {"not_found_reason", line.not_found_reason},
          {"vertical_part", vertical},
          {"runs", line.n_runs},
          {"points", points},
          {"missing", missing},
          {"fit", fit}};
}

// {"dZ": {per_S, dZ0_vs_S}, "dZ_bulk": ..., "dZ_backbone": ...}: the δZ fits per counting rule.
json dZ_by_count_json(const std::vector<analysis::DeltaZByCount>& counts) {
  json out = json::object();
  for (const auto& c : counts)
    out[c.count] = {{"per_S", per_S_json(c.per_S, dZ_fit_json)}, {"dZ0_vs_S", power_law_json(c.minus_dZ0_vs_S)}};
  return out;
}

}  // namespace

json progress_json(const store::CampaignProgress& p) {
  // The words of store::CampaignProgress (README "Statuses"): finished = ended in a final status
  // of its own; converged is one of those.
  return {{"total", p.total},         {"pending", p.pending},         {"running", p.running},
          {"finished", p.finished()}, {"converged", p.converged},     {"unconverged", p.unconverged},
          {"failed", p.failed},       {"overlap_bound", p.overlap_bound}, {"cancelled", p.cancelled},
          // Deprecated: the old key, which meant converged; kept so that existing clients read
          // what they read before (README "HTTP API").
          {"done", p.converged}};
}

json campaign_summary_json(const store::Campaign& c) {
  return {{"id", c.id},
          {"name", c.name},
          {"status", store::to_string(c.status)},
          {"created", store::iso8601_utc(c.created_ms)},
          {"updated", store::iso8601_utc(c.updated_ms)},
          {"progress", progress_json(c.progress)},
          {"actions", campaign_actions_json(c.status)},
          // The CPU time its runs measured (null: none did), as `granular campaigns` lists it.
          {"cpu_hours", c.cpu_measured_runs > 0 ? json(c.cpu_seconds / 3600) : json(nullptr)},
          {"revision", c.revision},
          {"results_revision", c.results_revision}};
}

json campaign_json(const store::Campaign& c, const std::vector<store::SlurmJob>& jobs) {
  json out = campaign_summary_json(c);
  // The definition the sweep parser wrote; a damaged one shows as null, not as an error.
  try {
    out["definition"] = sweeps::parse_json(c.definition);
  } catch (const sweeps::JsonInputError&) {
    out["definition"] = nullptr;
  }
  json slurm = json::array();
  for (const auto& job : jobs)
    slurm.push_back({{"job_id", job.job_id},
                     {"workers", job.workers},
                     {"state", job.state},
                     {"detail", job.detail},
                     {"submitted", store::iso8601_utc(job.submitted_ms)},
                     {"updated", store::iso8601_utc(job.updated_ms)}});
  out["slurm_jobs"] = std::move(slurm);
  return out;
}

json refinement_decision_json(const std::string& why) {
  json out = {{"why", why}};
  const std::optional<analysis::Proposal> p = refinement::parse_why(why);
  if (!p) return out;
  out.update({{"target", p->target},
              {"mu_p", number(p->mu_p)},
              {"S", number(p->S)},
              {"I", number(p->I)},
              {"I_low", number(p->bracket_lo)},
              {"I_high", number(p->bracket_hi)},
              {"predicted_core_hours", number(p->predicted_core_hours)},
              {"reason", p->reason}});
  // More strain on a run the campaign had (not a new run): the max_strain it goes on to.
  if (p->max_strain > 0) out["max_strain"] = number(p->max_strain);
  return out;
}

json run_json(const store::RunRecord& run) {
  json out;
  if (run.statistics) {
    // Wall time from the store's clock (claims to result, across resumptions).
    RunCost cost;
    if (run.cpu_seconds) cost.cpu_seconds = *run.cpu_seconds;
    if (run.started_ms && run.finished_ms) cost.wall_seconds = (*run.finished_ms - *run.started_ms) / 1000.0;
    if (cost.wall_seconds > 0)
      cost.particle_steps_per_second =
          static_cast<double>(run.parameters.system.grains) * run.statistics->steps / cost.wall_seconds;
    out = results_to_json(run.parameters, *run.statistics, cost);
    out.erase("gamma_pdf");
  } else {
    put_state_point(out, run.parameters);
    out["grains"] = run.parameters.system.grains;
    out["strain"] = run.strain;
    out["message"] = run.message;
    // A running run's latest estimate (report_progress), between checkpoints.
    out["mu"] = number(run.live_mu);
    out["mu_err"] = number(run.live_mu_err);
    // Up to its latest checkpoint (null: not measured).
    out["cpu_seconds"] = run.cpu_seconds ? number(*run.cpu_seconds) : json(nullptr);
  }
  // The store's state is the run's status (pending, running, converged, ...).
  out["status"] = store::to_string(run.state);
  out["run_id"] = run.run_id;
  out["attempts"] = run.attempts;
  out["worker"] = run.worker;
  out["max_strain"] = run.parameters.convergence.max_strain;
  // max_transient_strain 0 turns the truncation off: measuring starts at transient_strain
  // whatever the flow does. Said by name, so that no reader has to know what a
  // 0 there means (the run page shows it beside the measured I).
  out["steady_test"] = run.parameters.convergence.max_transient_strain > 0;
  // Warm start along I: the run whose end state this one started from (null: a cold start).
  out["warm_start_from"] = run.warm_start_from.empty() ? json(nullptr) : json(run.warm_start_from);
  return out;
}

json run_with_series_json(const store::RunRecord& run, const std::vector<engine::Sample>& series) {
  json out = run_json(run);
  out["series"] = series_to_json(series);
  out["transient_strain"] = run.parameters.convergence.transient_strain;
  // The run page's convergence figure: from where the steady part begins (the results' decision,
  // else the configured transient), the running mean of μ with the engine's block error.
  const double from = run.statistics && std::isfinite(run.statistics->measuring_start_strain)
                          ? run.statistics->measuring_start_strain
                          : run.parameters.convergence.transient_strain;
  out["mu_running"] = running_mean_json(series, from);
  return out;
}

json gamma_pdf_json(const engine::GammaHistogram& histogram) {
  json edges = json::array(), density = json::array();
  for (double e : histogram.edges) edges.push_back(number(e));
  for (double d : histogram.density) density.push_back(number(d));
  return {{"edges", std::move(edges)}, {"density", std::move(density)}};
}

json fits_json(const analysis::CampaignAnalysis& analysis) {
  json by_mu_p = json::array();
  for (const auto& m : analysis.by_mu_p) {
    json gamma = json::array();
    for (const auto& g : m.gamma_pdf) {
      json fit;
      put_status(fit, g.fit.fit);
      bool missing = g.fit.fit.insufficient_data;
      for (auto [key, p] : {std::pair{"A", g.fit.A}, {"B", g.fit.B}, {"C", g.fit.C}, {"a", g.fit.a}, {"b", g.fit.b}})
        put_parameter(fit, key, p, missing);
      fit["tail_constrained"] = g.fit.tail_constrained;
      fit["curve"] = curve_json(analysis::curve_of(g.fit));
      // W/W_G: the tail weight beyond 3σ_core over a Gaussian's (the tails line is where it is 2).
      fit["tail_weight"] = {{"measured", g.tail.measured},
                            {"reason", g.tail.reason},
                            {"sigma_core", number(g.tail.sigma_core)},
                            {"threshold", number(g.tail.threshold)},
                            {"weight", number(g.tail.weight)},
                            {"weight_err", number(g.tail.weight_error)},
                            {"gaussian_weight", number(g.tail.gaussian_weight)}};
      fit["S"] = number(g.S);
      fit["I"] = number(g.I);
      gamma.push_back(std::move(fit));
    }
    by_mu_p.push_back({
        {"mu_p", m.mu_p},
        {"runs", m.n_runs},
        {"usable_runs", m.n_usable},
        {"excluded_runs", m.n_excluded},
        {"S_values", m.S_values},
        {"mu_I", {{"global", mu_fit_json(m.mu_global)},
                  {"collapse", collapse_json(m.mu_collapse)},
                  {"per_S", per_S_json(m.mu_per_S, mu_fit_json)}}},
        {"phi_I", {{"per_S", per_S_json(m.phi_per_S, phi_fit_json)}}},
        {"dZ_I", {{"count", analysis::fit_count().key},
                  {"count_meaning", analysis::fit_count().meaning},
                  {"per_S", per_S_json(m.dZ_per_S, dZ_fit_json)},
                  {"dZ0_vs_S", power_law_json(m.minus_dZ0_vs_S)},
                  {"by_count", dZ_by_count_json(m.dZ_by_count)}}},
        {"dEk_I", {{"global", power_law_json(m.dEk_vs_I)}}},
        {"gamma_pdf", gamma},
    });
  }
  return {{"by_mu_p", by_mu_p},
          {"runs", analysis.n_runs},
          {"skipped_runs", analysis.n_skipped},
          {"excluded", excluded_json(analysis.excluded)}};
}

json crossovers_json(const analysis::CampaignAnalysis& analysis) {
  json by_mu_p = json::array();
  for (const auto& m : analysis.by_mu_p) {
    const auto& c = m.crossovers;
    by_mu_p.push_back({{"mu_p", m.mu_p},
                       {"lines", json::array({line_json(c.isostatic, "isostatic"),
                                              line_json(c.kinetic_potential, "dEk_eq_dEp"),
                                              line_json(c.potential_geometric, "dEp_eq_dEg"),
                                              line_json(c.gamma_tails, "gamma_tails"),
                                              line_json(c.mu_doubling, "mu_eq_2muc")})},
                       {"usable_runs", m.n_usable},
                       {"excluded_runs", m.n_excluded}});
  }
  return {{"by_mu_p", by_mu_p}, {"excluded", excluded_json(analysis.excluded)}};
}

}  // namespace granular::server
