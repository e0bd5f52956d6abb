#include "server/campaign_refinement.hpp"

#include <cstdio>
#include <iostream>
#include <limits>
#include <set>

#include "analysis/store_reader.hpp"
#include "engine/identity.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/machine_calibration.hpp"
#include "sweeps/progress_report.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::refinement {

namespace {

std::vector<analysis::RunPoint> run_points(const store::CampaignAnalysisInputs& inputs) {
  const engine::GammaHistogram none;
  std::vector<analysis::RunPoint> points;
  for (const auto& run : inputs.runs) {
    auto histogram = inputs.gamma_pdfs.find(run.run_id);
    const bool usable = run.statistics && histogram != inputs.gamma_pdfs.end() &&
                        analysis::usable_status(store::to_string(run.state));
    points.push_back(analysis::run_point(run, usable ? histogram->second : none));
  }
  return points;
}

}  // namespace

std::string why_text(const analysis::Proposal& p) {
  // The reason is appended, not formatted: a new S's is long and must not be cut.
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "target %.63s; mu_p %.6g S %.6g; I %.6g; bracket [%.6g, %.6g]; predicted %.4g "
                "core-hours; ",
                p.target.c_str(), p.mu_p, p.S, p.I, p.bracket_lo, p.bracket_hi,
                p.predicted_core_hours);
  return buffer + p.reason;
}

std::optional<analysis::Proposal> parse_why(const std::string& why) {
  analysis::Proposal p;
  char target[64] = {};
  int reason_at = -1;
  const int read = std::sscanf(
      why.c_str(),
      "target %63[^;]; mu_p %lf S %lf; I %lf; bracket [%lf, %lf]; predicted %lf core-hours; %n",
      target, &p.mu_p, &p.S, &p.I, &p.bracket_lo, &p.bracket_hi, &p.predicted_core_hours,
      &reason_at);
  if (read != 7 || reason_at < 0) return std::nullopt;
  p.target = target;
  p.reason = why.substr(static_cast<std::size_t>(reason_at));
  if (const auto max_strain = analysis::more_strain_of(p.reason)) p.max_strain = *max_strain;
  return p;
}

std::string decision_verb(const analysis::Proposal& proposal, const std::string& run_id) {
  return (proposal.continues_run.empty() ? "added run " : "more strain on run ") + run_id;
}

RoundResult assess(store::Store& store, std::int64_t campaign_id,
                   const sweeps::SweepSpec& spec) {
  RoundResult round;
  if (!spec.refine) return round;
  const store::CampaignAnalysisInputs inputs = store.analysis_inputs_of_campaign(campaign_id);
  const analysis::CampaignAnalysis analysis = analysis::analyse_campaign(run_points(inputs));
  std::map<std::string, std::string> left_out;
  for (const auto& excluded : analysis.excluded)
    left_out[excluded.run_id] = analysis::to_string(excluded.exclusion.rule);
  // A warm start's possible sources (with warm_start) and where more strain on a run goes on
  // from: the runs that ended with their end state kept.
  std::set<std::string> checkpointed, with_end_state;
  for (std::string& id : store.campaign_runs_with_checkpoint(campaign_id))
    checkpointed.insert(std::move(id));
  if (spec.refine->warm_start) with_end_state = checkpointed;
  std::vector<analysis::ExistingPoint> existing;
  for (const auto& run : inputs.runs) {
    const auto why = left_out.find(run.run_id);
    const bool ended =
        run.state == store::RunState::converged || run.state == store::RunState::unconverged;
    const bool settled =
        run.state != store::RunState::pending && run.state != store::RunState::running;
    analysis::ExistingPoint point{
        run.parameters.point.friction,
        run.parameters.point.stiffness,
        run.parameters.point.inertial_number,
        why != left_out.end() ? why->second : "",
        run.run_id,
        ended && with_end_state.count(run.run_id) > 0,
        settled,
        run.parameters.convergence.rel_tol,
        run.state == store::RunState::unconverged || run.state == store::RunState::overlap_bound};
    point.strain = run.strain;
    point.measuring_start_strain =
        run.statistics ? run.statistics->measuring_start_strain : run.strain;
    point.max_strain = run.parameters.convergence.max_strain;
    point.continuable = run.state == store::RunState::unconverged && run.statistics;
    point.checkpointed = checkpointed.count(run.run_id) > 0;
    existing.push_back(point);
  }
  // The machine's calibration, as `plan --db` and POST /api/campaigns use it (never a probe here:
  // a decision must not spend a core's seconds), for both what is committed and what is added.
  const sweeps::CostCalibration calibration = sweeps::cached_store_calibration(store).constants;
  const sweeps::CostProgress cost = sweeps::cost_progress(inputs.runs, calibration);
  round.budget_core_hours = spec.refine->budget_core_hours;
  round.spent_core_hours = cost.spent / 3600;
  round.committed_core_hours = cost.total / 3600;
  // A run the sweep would make there, on its own (its packing prepared for it: an upper bound
  // when it shares a packing with the column).
  const analysis::RunCost run_cost = [&](double mu_p, double S, double I,
                                         std::uint64_t stopping_statistics, double rel_tol) {
    try {
      analysis::Proposal at{"", mu_p, S, I, 0, 0, 0, "", stopping_statistics};
      at.rel_tol = rel_tol;
      return sweeps::estimate_run(refined_parameters(spec, at), calibration).core_seconds / 3600;
    } catch (const sweeps::SweepError&) {
      return std::numeric_limits<double>::infinity();  // a run the sweep's rules refuse: never
                                                       // admitted
    }
  };
  // More strain on a run: its shear's cost per strain, from where it goes on (its checkpoint, or
  // the start without one) to the new max_strain.
  const analysis::ContinuationCost continuation_cost = [&](const analysis::ExistingPoint& point,
                                                           double max_strain) {
    for (const auto& run : inputs.runs)
      if (run.run_id == point.run_id) {
        engine::RunParameters longer = run.parameters;
        longer.convergence.max_strain = max_strain;
        const double per_strain =
            sweeps::estimate_run(longer, calibration).shear_core_seconds_per_strain();
        return per_strain * (max_strain - (point.checkpointed ? point.strain : 0)) / 3600;
      }
    return std::numeric_limits<double>::infinity();
  };
  // A sign-stop run: its transient and at least min_strain measured, then as much as its sign is
  // predicted to need, at the run's cost per strain (at most the full run's).
  const analysis::SignStopCost sign_cost = [&](double mu_p, double S, double I,
                                               std::uint64_t stopping_statistics, double rel_tol,
                                               double measured_strain) {
    try {
      analysis::Proposal at{"", mu_p, S, I, 0, 0, 0, "", stopping_statistics};
      at.rel_tol = rel_tol;
      const engine::RunParameters parameters = refined_parameters(spec, at);
      const sweeps::RunEstimate estimate = sweeps::estimate_run(parameters, calibration);
      const double per_strain = estimate.shear_core_seconds_per_strain();
      const double preparation = estimate.core_seconds - per_strain * estimate.strain;
      const double strain = std::min(
          estimate.strain,
          estimate.transient_strain + std::max(parameters.convergence.min_strain, measured_strain));
      return (preparation + per_strain * strain) / 3600;
    } catch (const sweeps::SweepError&) {
      return std::numeric_limits<double>::infinity();
    }
  };
  round.decision =
      analysis::decide_refinement(*spec.refine, analysis, existing, round.committed_core_hours,
                                  run_cost, continuation_cost, sign_cost);
  return round;
}

engine::RunParameters refined_parameters(const sweeps::SweepSpec& spec,
                                         const analysis::Proposal& proposal) {
  engine::RunParameters parameters = spec.run_at(proposal.S, proposal.I, proposal.mu_p);
  parameters.convergence.stopping_statistics = proposal.stopping_statistics;
  if (proposal.rel_tol > 0) parameters.convergence.rel_tol = proposal.rel_tol;
  parameters.convergence.sign_stop = proposal.sign_stop;
  return parameters;
}

RoundResult refine_round(store::Store& store, std::int64_t campaign_id,
                         const sweeps::SweepSpec& spec) {
  RoundResult round = assess(store, campaign_id, spec);
  std::vector<store::RefinedRun> runs;
  for (const auto& proposal : round.decision.runs) {
    if (!proposal.continues_run.empty()) {  // more strain on a run the campaign has
      store::RefinedRun run{{}, why_text(proposal)};
      run.continue_run_id = proposal.continues_run;
      run.max_strain = proposal.max_strain;
      runs.push_back(std::move(run));
      continue;
    }
    store::RefinedRun run{refined_parameters(spec, proposal), why_text(proposal)};
    if (!proposal.warm_start_from.empty())
      if (const auto source = store.find_run(proposal.warm_start_from);
          source && engine::preparation_text(source->parameters) ==
                        engine::preparation_text(run.parameters)) {
        run.warm_start_from = proposal.warm_start_from;
        run.source_max_strain = source->parameters.convergence.max_strain;
      }  // else its cell differs (an override by I): it starts cold
    runs.push_back(std::move(run));
  }
  if (!runs.empty()) round.added = store.add_refined_runs(campaign_id, runs, spec.priority);
  // The warm starts' starting states, also those decided before a crash that came before this.
  if (spec.refine->warm_start) sweeps::hand_over_finished_sources(store, campaign_id);
  for (const std::string& id : round.added.run_ids)
    for (std::size_t k = 0; k < runs.size(); ++k)
      if (store::refined_run_identity(runs[k]) == id) {
        round.added_proposals.push_back(round.decision.runs[k]);
        break;
      }
  return round;
}

bool refine_idle_campaigns(store::SharedStore& shared,
                           std::map<std::int64_t, std::int64_t>& decided) {
  bool added = false;
  try {
    // Cheap: no join over the runs, no parse of a campaign without the section.
    const auto refinable =
        shared.with([](store::Store& s) { return s.refinable_campaigns_mentioning("\"refine\""); });
    for (const store::Store::RefinableCampaign& campaign : refinable) {
      if (auto it = decided.find(campaign.id);
          it != decided.end() && it->second == campaign.results_revision)
        continue;
      decided[campaign.id] = campaign.results_revision;
      sweeps::SweepSpec spec;
      try {
        spec = sweeps::parse_sweep(campaign.definition, campaign.name);
      } catch (const sweeps::SweepError&) {
        continue;  // a definition this build does not read: nothing to refine by
      }
      if (!spec.refine) continue;
      const RoundResult round =
          shared.with([&](store::Store& s) { return refine_round(s, campaign.id, spec); });
      for (std::size_t k = 0; k < round.added.run_ids.size(); ++k)
        std::cerr << "serve: campaign " << campaign.id << " '" << campaign.name << "': refine: "
                  << decision_verb(round.added_proposals[k], round.added.run_ids[k]) << ": "
                  << why_text(round.added_proposals[k]) << "\n";
      if (round.finished() && round.settled())
        std::cerr << "serve: campaign " << campaign.id << " '" << campaign.name << "': refine: "
                  << (round.decision.all_met() ? "every target met" : "nothing more to add")
                  << "; committed " << round.committed_core_hours << " of "
                  << round.budget_core_hours << " core-hours\n";
      added = added || !round.finished();
    }
  } catch (const std::exception& e) {
    static thread_local std::string last;
    if (last != e.what()) std::cerr << "serve: refinement: " << e.what() << "\n";
    last = e.what();
  }
  return added;
}

}  // namespace granular::refinement
