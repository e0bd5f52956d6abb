#pragma once
// Warm start along I, at the end of a source run: its end state becomes the starting state of
// the runs that warm-start from it (engine::Simulation::warm_start), stored with its result in
// one transaction. Used wherever a result is stored: the local sink and the server's /result.
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "store/store.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::sweeps {

// The starting states `finished` (a run that ended) gives its waiting dependents. A dependent
// gets one only if the end state is the one its identity names: the source converged (its end
// state is then the same for any max_strain at or above its strain) within the dependent's
// source_max_strain, or ended unconverged at exactly that max_strain. An unstable source gives
// none (its dependents then start cold); any other mismatch gives none (the dependent waits).
std::vector<store::StartState> warm_start_states(
    const std::vector<store::WarmStartDependent>& dependents, const std::string& source_run_id,
    const engine::Simulation& finished);

// Hands the end states of the campaign's finished sources (their last checkpoints) to the runs
// that wait for them: for a line whose head (or any run) was finished by an earlier campaign
// before its dependents existed. Returns how many runs got a starting state. Called when a
// campaign is created or resumed (`run`, `serve --sweep`, POST /api/campaigns).
int hand_over_finished_sources(store::Store& store, std::int64_t campaign_id);

// Creates the sweep's campaign, or resumes it (the same name and definition), then hands it the
// end states of its finished sources (hand_over_finished_sources): what `run`, `serve --sweep`,
// POST /api/campaigns and its /resume all do on submitting a sweep. A refined campaign given
// again with only its refine.budget_core_hours changed resumes with the new budget (its stored
// definition takes it in the same transaction, `budget_changed` says from what); any other
// change is the store's ConflictError.
struct Submission : store::CampaignCreated {
  std::optional<BudgetChange> budget_changed;
};
Submission submit_campaign(store::Store& store, const SweepSpec& spec);

// store.finish_run(lease, results, the start states of the run's dependents, cpu_seconds).
store::WriteOutcome finish_and_hand_over(store::Store& store, const store::LeaseRef& lease,
                                         const engine::Simulation& finished,
                                         double cpu_seconds = 0);

}  // namespace granular::sweeps
