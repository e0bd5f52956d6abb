#pragma once
// A campaign's refinement round (issue 25): the store's state in, the policy's decision
// (analysis/refinement.hpp) out, the runs it proposes recorded in the store (one transaction,
// with the provenance saying why: store::Store::add_refined_runs). Here because it joins the
// three layers that may not use one another: the store, the analysis and the sweep (its
// cost model and the run it makes at a point). Every claimer refines through it: `granular run`
// whenever a core is free and its plan has nothing ready (the columns whose runs have all
// ended are decided; the others wait, analysis/refinement.hpp) and once its plan is done;
// serve whenever a worker finds nothing to claim; the decision is derived from the store alone, so
// a round replayed after a crash proposes the same runs and adds none twice.
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "analysis/refinement.hpp"
#include "store/store.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::refinement {

struct RoundResult {
  analysis::RefinementDecision decision;
  store::RefinedRunsAdded added;
  std::vector<analysis::Proposal>
      added_proposals;  // the proposals behind added.run_ids, in its order
  double budget_core_hours = 0;
  double spent_core_hours = 0;  // the campaign's runs up to the strain they reached (cost model)
  double committed_core_hours = 0;  // spent + what its open runs are predicted to cost still
  // No run added: every target met, the budget spent, no proposal added a run, or (unless
  // settled) the columns that could add one still wait for their runs.
  bool finished() const { return added.run_ids.empty(); }
  // Every column was decided: none had a run still to end.
  bool settled() const { return decision.waiting == 0; }
};

// Decides from the campaign's stored runs, without writing (what /api/campaigns/{id} reports).
RoundResult assess(store::Store& store, std::int64_t campaign_id,
                   const sweeps::SweepSpec& spec);

// The run a proposal adds: the sweep's run at its point (overrides included), stopping on what
// its target needs (proposal.stopping_statistics). A grid run's parameters are spec.runs'.
engine::RunParameters refined_parameters(const sweeps::SweepSpec& spec,
                                         const analysis::Proposal& proposal);

// Decides and records the proposed runs, each warm start (the section's warm_start) from its
// source when that run's cell is the added run's, then hands the sources' end states over.
// `spec.refine` must be set.
RoundResult refine_round(store::Store& store, std::int64_t campaign_id,
                         const sweeps::SweepSpec& spec);

// `serve`'s round (LocalWorkerOptions::when_idle): every active or done campaign with a "refine"
// section whose results changed since it was last decided (its columns whose runs have all
// ended are decided, analysis/refinement.hpp) (`decided`: campaign
// id -> results_revision) gets a round; each run added is said on stderr. True if any was added.
// A store fault is said once and adds nothing (the next idle poll tries again).
bool refine_idle_campaigns(store::SharedStore& store,
                           std::map<std::int64_t, std::int64_t>& decided);

// refine_idle_campaigns with its memory, for every idle claimer of one service: serve's local
// workers (LocalWorkerOptions::when_idle) and a remote worker's lease that finds nothing ready
// (server::ApiOptions::when_idle), so `worker` and Slurm campaigns refine too. Thread-safe.
class IdleRefinement {
 public:
  explicit IdleRefinement(store::SharedStore& store) : store_(store) {}
  bool operator()() {
    std::lock_guard<std::mutex> lock(mutex_);
    return refine_idle_campaigns(store_, decided_);
  }

 private:
  store::SharedStore& store_;
  std::mutex mutex_;
  std::map<std::int64_t, std::int64_t> decided_;
};

// The provenance note of a proposal: target, column, bracket, predicted cost and reason.
std::string why_text(const analysis::Proposal& proposal);
// A note why_text wrote, read back (the dashboard marks the added runs with it); nullopt for a
// note of another form.
std::optional<analysis::Proposal> parse_why(const std::string& why);

// How a log names a decision: "added run ID" for a new run, "more strain on run ID" for a run
// the campaign had, taken on to a larger max_strain.
std::string decision_verb(const analysis::Proposal& proposal, const std::string& run_id);

}  // namespace granular::refinement
