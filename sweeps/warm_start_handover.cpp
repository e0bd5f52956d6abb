#include "sweeps/warm_start_handover.hpp"

#include <sstream>

namespace granular::sweeps {
namespace {

// Whether the dependent's identity names this end state (see warm_start_states).
bool offers_named_end_state(const engine::RunResults& results, const engine::RunParameters& source,
                            double named_max_strain) {
  if (results.status == engine::RunStatus::converged) return results.strain <= named_max_strain;
  if (results.status == engine::RunStatus::unconverged)
    return source.convergence.max_strain == named_max_strain;
  return false;
}

}  // namespace

std::vector<store::StartState> warm_start_states(
    const std::vector<store::WarmStartDependent>& dependents, const std::string& source_run_id,
    const engine::Simulation& finished) {
  std::vector<store::StartState> states;
  if (dependents.empty()) return states;
  const engine::RunResults results = finished.results();
  const engine::RunParameters& source = finished.parameters();
  const std::vector<std::byte> end_state = finished.checkpoint();
  for (const store::WarmStartDependent& dependent : dependents) {
    if (!offers_named_end_state(results, source, dependent.source_max_strain)) continue;
    const engine::Simulation start =
        engine::Simulation::warm_start(dependent.parameters, end_state);
    std::ostringstream note;
    note << "warm start from run " << source_run_id << " (I " << source.point.inertial_number
         << " -> " << dependent.parameters.point.inertial_number << "): its end state at strain "
         << results.strain << " (" << engine::to_string(results.status) << "), velocities x "
         << dependent.parameters.point.inertial_number / source.point.inertial_number;
    states.push_back(
        {dependent.run_id, start.checkpoint(), note.str(), dependent.parameters.system.seed});
  }
  return states;
}

int hand_over_finished_sources(store::Store& store, std::int64_t campaign_id) {
  int handed = 0;
  for (const std::string& source : store.finished_warm_start_sources(campaign_id)) {
    const auto end_state = store.load_checkpoint(source);
    if (!end_state) continue;
    try {
      const engine::Simulation finished = engine::Simulation::restore(end_state->data);
      if (!finished.done()) continue;  // an interrupted state, not an end state
      const std::vector<store::StartState> states =
          warm_start_states(store.warm_start_dependents(source), source, finished);
      store.save_start_states(states);
      handed += static_cast<int>(states.size());
    } catch (const engine::CheckpointError&) {
      // A damaged end state: its dependents keep waiting.
    }
  }
  return handed;
}

store::WriteOutcome finish_and_hand_over(store::Store& store, const store::LeaseRef& lease,
                                         const engine::Simulation& finished, double cpu_seconds) {
  const std::vector<store::StartState> states =
      warm_start_states(store.warm_start_dependents(lease.run_id), lease.run_id, finished);
  return store.finish_run(lease, finished.results(), states, cpu_seconds);
}

Submission submit_campaign(store::Store& store, const SweepSpec& spec) {
  Submission created;
  if (const auto existing = store.find_campaign(spec.name);
      existing && existing->name == spec.name && existing->definition != spec.definition)
    created.budget_changed = budget_change(existing->definition, spec.definition);
  // Only a budget change replaces the stored definition; any other is the store's conflict.
  static_cast<store::CampaignCreated&>(created) = store.create_campaign(
      spec.name, spec.definition, spec.runs, spec.priority, spec.warm_start_sources,
      created.budget_changed ? store::Store::OtherDefinition::replace
                             : store::Store::OtherDefinition::conflict);
  // Warm starts whose source an earlier campaign finished get its end state now.
  hand_over_finished_sources(store, created.id);
  return created;
}

}  // namespace granular::sweeps
