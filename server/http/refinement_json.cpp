#include "server/http/refinement_json.hpp"

#include <algorithm>

#include "server/campaign_refinement.hpp"
#include "server/http/api_json.hpp"
#include "server/results_json.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::server {

using nlohmann::json;

// The "refine" of a campaign whose sweep has the section (DESIGN, "Sweep file"): the budget, the
// core-hours spent and committed, each target (met everywhere, its worst precision or error
// now, and each column), and the runs added with why.
json refinement_json(store::Store& reader, const store::Campaign& campaign) {
  sweeps::SweepSpec spec;
  try {
    spec = sweeps::parse_sweep(campaign.definition, campaign.name);
  } catch (const sweeps::SweepError&) {
    return nullptr;
  }
  if (!spec.refine) return nullptr;
  const refinement::RoundResult round = refinement::assess(reader, campaign.id, spec);
  json targets = json::array();
  for (const sched::RefineTarget& target : spec.refine->targets) {
    const bool line = target.kind == sched::RefineTarget::Kind::line;
    json entry = line ? json{{"line", target.name}, {"precision", target.tolerance}}
                      : json{{"fit", target.name}, {"error", target.tolerance}};
    json columns = json::array();
    bool met = true;
    double worst = 0;
    for (const auto& c : round.decision.columns) {
      if (c.target != target.name) continue;
      met = met && c.met;
      worst = std::max(worst, c.now);
      json column = {{"mu_p", c.mu_p}, {"S", number(c.S)}, {"met", c.met}, {"precision_now", number(c.now)},
                     {"I_star", number(c.I_star)}, {"state", c.state}, {"reason", c.reason}};
      if (line) {  // the bracket [I_low, I_high] of a located crossing and I*'s error
        column["I_low"] = number(c.I_low);
        column["I_high"] = number(c.I_high);
        column["I_err"] = number(c.I_err);
      } else {
        column["error_now"] = number(c.now);
      }
      columns.push_back(std::move(column));
    }
    entry["met"] = met && !columns.empty();
    // precision_now as DESIGN names it for every target: I_err/I* for a line, the error for a fit
    // (also as error_now).
    entry["precision_now"] = columns.empty() ? json(nullptr) : number(worst);
    if (!line) entry["error_now"] = entry["precision_now"];
    entry["columns"] = std::move(columns);
    targets.push_back(std::move(entry));
  }
  json added = json::array();
  for (const auto& record : reader.refinements_of_campaign(campaign.id)) {
    json entry = {{"run_id", record.run_id}};
    entry.update(refinement_decision_json(record.why));
    added.push_back(std::move(entry));
  }
  return {{"budget_core_hours", spec.refine->budget_core_hours},
          {"spent_core_hours", round.spent_core_hours},
          {"committed_core_hours", round.committed_core_hours},
          {"left_core_hours", std::max(0.0, spec.refine->budget_core_hours - round.committed_core_hours)},
          {"targets", std::move(targets)},
          {"added_runs", std::move(added)}};
}

}  // namespace granular::server
