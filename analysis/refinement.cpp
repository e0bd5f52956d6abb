#include "analysis/refinement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <tuple>

#include "analysis/refinement_extension.hpp"
#include "analysis/refinement_new_S.hpp"
#include "analysis/refinement_proposal.hpp"
#include "analysis/refinement_steps.hpp"

namespace granular::analysis {

using namespace refinement_steps;

namespace {

const CrossoverLine* line_of(const Crossovers& c, std::string_view name) {
  if (name == "isostatic") return &c.isostatic;
  if (name == "dEk_eq_dEp") return &c.kinetic_potential;
  if (name == "dEp_eq_dEg") return &c.potential_geometric;
  if (name == "gamma_tails") return &c.gamma_tails;
  if (name == "mu_eq_2muc") return &c.mu_doubling;
  return nullptr;
}

std::vector<double> existing_at(const std::vector<ExistingPoint>& existing, double mu_p, double S) {
  std::vector<double> I;
  for (const auto& point : existing)
    if (same_S(point.mu_p, mu_p) && same_S(point.S, S)) I.push_back(point.I_target);
  std::sort(I.begin(), I.end());
  return I;
}

// A step that stalls on a run the column has, told why that run did not help when the analysis
// left it out (e.g. its flow localized).
ColumnStep explained(ColumnStep step, const std::vector<ExistingPoint>& existing, double mu_p,
                     double S) {
  if (step.repeated_I <= 0) return step;
  for (const auto& point : existing)
    if (same_S(point.mu_p, mu_p) && same_S(point.S, S) && !point.left_out.empty() &&
        std::abs(point.I_target - step.repeated_I) <= kSameRun * step.repeated_I)
      step.reason += " (left out of the analysis: " + point.left_out + ")";
  return step;
}

// One column's step for one target, as the decision records it.
struct Candidate {
  std::size_t target_index = 0;
  TargetColumn column;
  ColumnStep step;
  double S_run = 0;  // where the run goes (column.S, except for α: NaN there)
};

// The candidate of one column: the target's state there and the run its step asks for at S.
Candidate column_candidate(const sched::RefineTarget& target, std::size_t index, double mu_p, double S,
                           const ColumnStep& step,
                           double I_star = std::numeric_limits<double>::quiet_NaN()) {  // a fit's: none
  TargetColumn column;
  column.target = target.name;
  column.mu_p = mu_p;
  column.S = S;
  column.met = step.kind == ColumnStep::Kind::met;
  column.now = step.now;
  column.I_star = I_star;
  column.reason = step.reason;
  if (std::isfinite(I_star)) {  // a located crossing: its bracket and I*'s error
    column.I_low = step.bracket_lo;
    column.I_high = step.bracket_hi;
    if (std::isfinite(step.now)) column.I_err = step.now * I_star;
  }
  return {index, column, step, S};
}

void crossing_columns(const sched::RefineTarget& target, std::size_t index, const MuPAnalysis& a,
                      const std::vector<double>& S_values,
                      const std::vector<ExistingPoint>& existing, IRange bounds,
                      const RunCost& cost, double max_strain_cap, std::vector<Candidate>& out) {
  const CrossoverLine* line = line_of(a.crossovers, target.name);
  for (double S : S_values) {
    std::vector<CrossingSample> samples;
    double common_error = 0;
    for (const GridSample& g : line->samples)
      if (same_S(g.S, S) && std::isfinite(g.g) && g.I > 0) {
        samples.push_back({g.I, g.g, g.g_error, g.I_error, g.I_target});
        common_error = g.common_error;
      }
    const double rel_tol = sched::rel_tol_for(target.name, target.tolerance);
    auto cost_of_I = [&](double I) {
      return cost(a.mu_p, S, I, sched::stopping_statistics_for(target.name), rel_tol);
    };
    ColumnStep step =
        samples.empty()
            ? stalled(line == &a.crossovers.mu_doubling ? "no fitted mu_c at this S"
                                                        : "no run with g at this S")
            : explained(
                  crossing_step(S, samples, common_error, target.tolerance, bounds, cost_of_I,
                                existing_at(existing, a.mu_p, S), shape_exponent_of(target.name)),
                  existing, a.mu_p, S);
    // Its error the runs' noise: more strain on the noisiest, where runs may be continued.
    if (max_strain_cap > 0) step = more_strain_on_run(step, existing, a.mu_p, S, max_strain_cap);
    if (step.kind == ColumnStep::Kind::add && step.continue_run.empty()) step.rel_tol = rel_tol;
    // Only a line with a sign rule stops on its sign.
    step.sign_only = step.sign_only && sched::sign_stop_for(target.name) != engine::kSignStopNone;
    out.push_back(column_candidate(target, index, a.mu_p, S, step, step.I_star));
  }
}

template <class Fit>
void error_columns(const sched::RefineTarget& target, std::size_t index, const MuPAnalysis& a,
                   const std::vector<AtS<Fit>>& per_S, Parameter Fit::*quantity,
                   const std::vector<double>& S_values, const std::vector<ExistingPoint>& existing,
                   IRange bounds, double max_strain_cap, std::vector<Candidate>& out) {
  for (double S : S_values) {
    double error = std::numeric_limits<double>::infinity();  // no fit at this S yet
    for (const auto& at : per_S)
      if (same_S(at.S, S) && !at.fit.fit.insufficient_data) error = (at.fit.*quantity).error;
    ColumnStep step =
        explained(error_step(error, target.tolerance, bounds, existing_at(existing, a.mu_p, S)),
                  existing, a.mu_p, S);
    if (step.at_lower_bound) step = more_strain_at_bound(step, existing, a.mu_p, S);
    // No new run there would help: more strain on the column's lowest run that can go on.
    step = more_strain_for_fit(step, existing, a.mu_p, S, target.tolerance, max_strain_cap);
    out.push_back(column_candidate(target, index, a.mu_p, S, step));
  }
}

// α is shared by the S values of a μp: one lower-I run, at the S where it is cheapest.
void alpha_column(const sched::RefineTarget& target, std::size_t index, const MuPAnalysis& a,
                  const std::vector<double>& S_values, const std::vector<ExistingPoint>& existing,
                  IRange bounds, const RunCost& cost, std::vector<Candidate>& out) {
  const double error = a.mu_collapse.fit.insufficient_data ? std::numeric_limits<double>::infinity()
                                                           : a.mu_collapse.alpha.error;
  std::optional<Candidate> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (double S : S_values) {
    ColumnStep step = error_step(error, target.tolerance, bounds, existing_at(existing, a.mu_p, S));
    const double c =
        step.kind == ColumnStep::Kind::add
            ? cost(a.mu_p, S, step.I_next, sched::stopping_statistics_for(target.name), 0)
            : std::numeric_limits<double>::infinity();
    if (!best || c < best_cost) {
      best_cost = c;
      best = column_candidate(target, index, a.mu_p, S, step);
    }
  }
  if (best) {
    best->column.S = std::numeric_limits<double>::quiet_NaN();
    out.push_back(*best);
  }
}

// The new S values a line target asks for at one μp, from its columns' candidates.
struct NewSCandidate {
  std::size_t target_index = 0;
  double mu_p = 0;
  NewSStep step;
};
void new_S_candidates(const sched::RefineSpec& spec, std::size_t index, double mu_p,
                      const std::vector<Candidate>& candidates, std::size_t first,
                      std::vector<NewSCandidate>& out) {
  if (!spec.S_bounds) return;
  std::vector<LineColumn> columns;
  for (std::size_t k = first; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    columns.push_back(
        {c.column.S, c.step.I_star, c.step.now, c.step.kind != ColumnStep::Kind::add});
  }
  for (NewSStep& step : new_S_steps(columns, spec.targets[index].tolerance, spec.max_S_ratio,
                                    {spec.S_bounds->first, spec.S_bounds->second},
                                    {spec.I_bounds.first, spec.I_bounds.second}))
    out.push_back({index, mu_p, std::move(step)});
}

// The run at candidate k's point serves every target that asks for it: it stops on the union
// of their statistics, at the tightest of their rel_tol (0, the sweep's, where one asks for it),
// and on a sign only where every one of them needs only that sign.
struct Stopping {
  std::uint64_t statistics = 0;  // 0: every statistic
  double rel_tol = 0;            // 0: the sweep's
  int sign_stop = 0;             // ConvergenceParameters::sign_stop
};
Stopping stopping_at(const std::vector<Candidate>& candidates, std::size_t k,
                     const sched::RefineSpec& spec) {
  const Candidate& of = candidates[k];
  Stopping stopping{0, of.step.rel_tol, sched::sign_stop_for(spec.targets[of.target_index].name)};
  bool every_statistic = false;
  for (const Candidate& c : candidates)
    if (c.step.kind == ColumnStep::Kind::add && same_S(c.column.mu_p, of.column.mu_p) &&
        same_S(c.S_run, of.S_run) &&
        std::abs(c.step.I_next - of.step.I_next) <= kSameRun * of.step.I_next) {
      const std::uint64_t needed =
          sched::stopping_statistics_for(spec.targets[c.target_index].name);
      every_statistic = every_statistic || needed == 0;
      stopping.statistics |= needed;
      if (!c.step.sign_only ||
          sched::sign_stop_for(spec.targets[c.target_index].name) != stopping.sign_stop)
        stopping.sign_stop = engine::kSignStopNone;
      if (c.step.rel_tol == 0 || stopping.rel_tol == 0)
        stopping.rel_tol = 0;
      else
        stopping.rel_tol = std::min(stopping.rel_tol, c.step.rel_tol);
    }
  if (every_statistic) stopping.statistics = 0;
  return stopping;
}

// A sign-stop run priced at the strain its sign is predicted to need (the end run's measured
// strain times the step's factor) where that is below the full run's price `full`;
// measured_strain 0: priced as the full run.
struct SignPrice {
  double core_hours = 0;
  double measured_strain = 0;
};
SignPrice sign_stop_price(const Candidate& c, const Stopping& stopping, double full,
                          const std::vector<ExistingPoint>& existing,
                          const SignStopCost& sign_cost) {
  if (stopping.sign_stop == engine::kSignStopNone || !sign_cost || !(c.step.sign_strain_factor > 0))
    return {full};
  for (const ExistingPoint& end : existing)
    if (same_S(end.mu_p, c.column.mu_p) && same_S(end.S, c.S_run) &&
        std::abs(end.I_target - c.step.sign_end_I) <= kSameRun * end.I_target &&
        end.strain - end.measuring_start_strain > 0) {
      const double measured = c.step.sign_strain_factor * (end.strain - end.measuring_start_strain);
      const double at_sign = sign_cost(c.column.mu_p, c.S_run, c.step.I_next, stopping.statistics,
                                       stopping.rel_tol, measured);
      return at_sign < full ? SignPrice{at_sign, measured} : SignPrice{full};
    }
  return {full};
}

}  // namespace

RefinementDecision decide_refinement(const sched::RefineSpec& spec,
                                     const CampaignAnalysis& analysis,
                                     const std::vector<ExistingPoint>& existing,
                                     double committed_core_hours, const RunCost& cost,
                                     const ContinuationCost& continuation,
                                     const SignStopCost& sign_cost) {
  const IRange bounds{spec.I_bounds.first, spec.I_bounds.second};
  // No continuation priced: no run is continued (its column stalls on its noise, as it says).
  const double max_strain_cap = continuation ? spec.max_strain : 0;
  // The columns are the campaign's (μp, S), whether or not the analysis could use their runs:
  // a target is not met where nothing was measured.
  std::vector<std::pair<double, double>> points;
  for (const auto& p : existing) points.push_back({p.mu_p, p.S});
  std::sort(points.begin(), points.end());
  std::vector<MuPAnalysis> by_mu_p;
  std::vector<std::vector<double>> S_of;
  for (const auto& [mu_p, S] : points) {
    if (by_mu_p.empty() || !same_S(by_mu_p.back().mu_p, mu_p)) {
      MuPAnalysis none;
      none.mu_p = mu_p;
      const auto found = std::find_if(analysis.by_mu_p.begin(), analysis.by_mu_p.end(),
                                      [&](const MuPAnalysis& a) { return same_S(a.mu_p, mu_p); });
      by_mu_p.push_back(found != analysis.by_mu_p.end() ? *found : none);
      S_of.emplace_back();
    }
    if (S_of.back().empty() || !same_S(S_of.back().back(), S)) S_of.back().push_back(S);
  }
  std::vector<std::pair<double, double>> busy;  // columns with a run still to end
  for (const auto& p : existing)
    if (!p.settled) busy.push_back({p.mu_p, p.S});
  const auto waits = [&](double mu_p, double S) {  // S NaN: a target over every S of the μp
    return std::any_of(busy.begin(), busy.end(), [&](const auto& b) {
      return same_S(b.first, mu_p) && (std::isnan(S) || same_S(b.second, S));
    });
  };
  std::vector<Candidate> candidates;
  std::vector<NewSCandidate> new_S;
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    const sched::RefineTarget& target = spec.targets[t];
    for (std::size_t m = 0; m < by_mu_p.size(); ++m) {
      const MuPAnalysis& a = by_mu_p[m];
      const std::size_t first = candidates.size();
      if (target.kind == sched::RefineTarget::Kind::line) {
        crossing_columns(target, t, a, S_of[m], existing, bounds, cost, max_strain_cap, candidates);
        if (busy.empty()) new_S_candidates(spec, t, a.mu_p, candidates, first, new_S);
      } else if (target.name == "mu_c")
        error_columns(target, t, a, a.mu_per_S, &MuFit::mu_c, S_of[m], existing, bounds,
                      max_strain_cap, candidates);
      else if (target.name == "dZ0")
        error_columns(target, t, a, a.dZ_per_S, &DeltaZFit::dZ0, S_of[m], existing, bounds,
                      max_strain_cap, candidates);
      else if (target.name == "alpha")
        alpha_column(target, t, a, S_of[m], existing, bounds, cost, candidates);
    }
  }
  for (Candidate& c : candidates)
    if (c.step.kind != ColumnStep::Kind::met && waits(c.column.mu_p, c.column.S)) {
      c.step.kind = ColumnStep::Kind::stalled;  // not added; its state says why
      c.column.state = "waiting";
      c.column.reason = "a run of this column is still to end";
    }

  // Cheapest first, then the target's order, μp and S: the same inputs, the same order.
  struct Adding {
    double cost = 0;
    std::size_t k = 0;
    Stopping stopping;
    double sign_strain = 0;  // priced for this measured strain, its sign's predicted need
  };
  std::vector<Adding> adding;
  const auto continued = [&](const ColumnStep& step) {
    return std::find_if(existing.begin(), existing.end(),
                        [&](const ExistingPoint& p) { return p.run_id == step.continue_run; });
  };
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (const Candidate& c = candidates[k]; c.step.kind == ColumnStep::Kind::add) {
      if (!c.step.continue_run.empty()) {  // more strain on a run: it keeps its own stopping
        adding.push_back({continuation(*continued(c.step), c.step.continue_to_max_strain), k, {}});
        continue;
      }
      const Stopping stopping = stopping_at(candidates, k, spec);
      const double full =
          cost(c.column.mu_p, c.S_run, c.step.I_next, stopping.statistics, stopping.rel_tol);
      const SignPrice at_sign = sign_stop_price(c, stopping, full, existing, sign_cost);
      adding.push_back({at_sign.core_hours, k, stopping, at_sign.measured_strain});
    }
  std::stable_sort(adding.begin(), adding.end(), [&](const Adding& l, const Adding& r) {
    const Candidate &a = candidates[l.k], &b = candidates[r.k];
    return std::tie(l.cost, a.target_index, a.column.mu_p, a.S_run) <
           std::tie(r.cost, b.target_index, b.column.mu_p, b.S_run);
  });
  RefinementDecision decision;
  double committed = committed_core_hours;
  std::vector<ExistingPoint> proposed;
  for (const auto& [run_cost, k, stopping, sign_strain] : adding) {
    Candidate& c = candidates[k];
    const bool twice = std::any_of(proposed.begin(), proposed.end(), [&](const ExistingPoint& p) {
      return same_S(p.mu_p, c.column.mu_p) && same_S(p.S, c.S_run) &&
             std::abs(p.I_target - c.step.I_next) <= kSameRun * p.I_target;
    });
    if (twice) {
      c.column.state = "add";  // another target's run at the same point serves it too
      continue;
    }
    if (!std::isfinite(run_cost)) {
      c.column.state = "stalled";  // the sweep's rules refuse a run there (RunCost's infinity)
      c.column.reason += ": the sweep refuses a run at I " + text(c.step.I_next);
      continue;
    }
    if (committed + run_cost > spec.budget_core_hours) {
      c.column.state = "budget";
      decision.budget_exhausted = true;
      continue;
    }
    committed += run_cost;
    proposed.push_back({c.column.mu_p, c.S_run, c.step.I_next});
    Proposal proposal{c.column.target, c.column.mu_p,     c.S_run,
                      c.step.I_next,   c.step.bracket_lo, c.step.bracket_hi,
                      run_cost,        c.step.reason,     stopping.statistics};
    proposal.rel_tol = stopping.rel_tol;
    proposal.sign_stop = stopping.sign_stop;
    if (!c.step.continue_run.empty()) {  // the run as it is, with more strain
      const ExistingPoint& run = *continued(c.step);
      proposal.continues_run = run.run_id;
      proposal.max_strain = c.step.continue_to_max_strain;
      proposal.rel_tol = run.rel_tol;
      // The decision's own words say it continues a run (parse_why reads the max_strain back).
      proposal.reason = more_strain_prefix(proposal.max_strain) + proposal.reason;
      decision.runs.push_back(proposal);
      continue;
    }
    decision.runs.push_back(with_stopping_and_start(proposal, spec.warm_start, existing));
    if (sign_strain > 0)
      decision.runs.back().reason += "; priced for its sign: " + text(sign_strain) +
                                     " measured strain for 3 errors (the end run's noise, g on the "
                                     "extension's rule; min_strain if more)";
  }
  for (auto& c : candidates) {
    if (c.column.state.empty()) c.column.state = to_string(c.step.kind);
    if (c.column.state == "waiting") ++decision.waiting;
    decision.columns.push_back(c.column);
  }
  // New S values after every column's own step, each S's runs together or none of them; an S
  // another line added already is a column next round, where this line refines its own way.
  for (const NewSCandidate& n : new_S) {
    if (std::any_of(decision.runs.begin(), decision.runs.end(), [&](const Proposal& p) {
          return same_S(p.mu_p, n.mu_p) && same_S(p.S, n.step.S_mid);
        }))
      continue;
    const sched::RefineTarget& target = spec.targets[n.target_index];
    const std::uint64_t statistics = sched::stopping_statistics_for(target.name);
    const double rel_tol = sched::rel_tol_for(target.name, target.tolerance);
    double S_cost = 0;
    for (double I : n.step.I_runs) S_cost += cost(n.mu_p, n.step.S_mid, I, statistics, rel_tol);
    if (!std::isfinite(S_cost)) continue;  // the sweep refuses a run there
    if (committed + S_cost > spec.budget_core_hours) {
      decision.budget_exhausted = true;
      continue;
    }
    committed += S_cost;
    for (double I : n.step.I_runs) {
      Proposal proposal{target.name,
                        n.mu_p,
                        n.step.S_mid,
                        I,
                        n.step.I_runs.front(),
                        n.step.I_runs.back(),
                        cost(n.mu_p, n.step.S_mid, I, statistics, rel_tol),
                        n.step.reason,
                        statistics};
      proposal.rel_tol = rel_tol;
      decision.runs.push_back(with_stopping_and_start(proposal, spec.warm_start, existing));
    }
  }
  return decision;
}

}  // namespace granular::analysis
