#include "sweeps/store_sink.hpp"

#include "sweeps/warm_start_handover.hpp"

namespace granular::sweeps {

StoreSink::StoreSink(store::SharedStore& store, store::LeaseRef lease,
                     engine::RunParameters parameters)
    : store_(store), lease_(std::move(lease)), parameters_(std::move(parameters)) {}

void StoreSink::record_provenance(const std::string& note) {
  store_.with([&](store::Store& s) {
    s.add_provenance(lease_.run_id, store::local_provenance(parameters_.system.seed, note));
  });
}

void StoreSink::release() {
  store_.with([&](store::Store& s) { return s.release_run(lease_); });
}

std::optional<std::vector<std::byte>> StoreSink::prepared_packing() {
  auto packing =
      store_.with([&](store::Store& s) { return s.load_packing(store::packing_key(parameters_)); });
  if (packing) record_provenance("started from a cached packing");
  return packing;
}

void StoreSink::packing_prepared(std::span<const std::byte> packing) {
  store_.with([&](store::Store& s) { s.save_packing(store::packing_key(parameters_), packing); });
}

bool StoreSink::checkpoint(double strain, std::span<const std::byte> state) {
  store::WriteOutcome outcome = store_.with([&](store::Store& s) {
    store::WriteOutcome saved = s.save_checkpoint(lease_, strain, state, cpu_used_ - cpu_recorded_);
    if (saved == store::WriteOutcome::stored) cpu_recorded_ = cpu_used_;
    if (live_series && saved == store::WriteOutcome::stored) {
      // Restoring the blob we just wrote gives the samples so far without touching the
      // running simulation.
      engine::RunResults so_far = engine::Simulation::restore(state).results();
      s.append_series(lease_, 0, so_far.series);
    }
    return saved;
  });
  if (outcome == store::WriteOutcome::stale_lease || outcome == store::WriteOutcome::run_finished)
    return false;
  return store_.with([&](store::Store& s) { return s.run_wanted(lease_.run_id); });
}

bool StoreSink::progress(const engine::Progress& progress) {
  return store_.with([&](store::Store& s) {
    const store::WriteOutcome outcome =
        s.report_progress(lease_, progress.strain, progress.mu, progress.mu_err);
    if (outcome == store::WriteOutcome::stale_lease || outcome == store::WriteOutcome::run_finished)
      return false;
    return s.run_wanted(lease_.run_id);
  });
}

void StoreSink::checkpoint_unusable(const std::string& why) {
  store_.with([&](store::Store& s) {
    // Dropped, or the checkpoints of the new start would be refused until they pass its strain.
    s.discard_checkpoint(lease_);
  });
  record_provenance("checkpoint did not restore (" + why + "); started over");
}

void StoreSink::finished(const engine::Simulation& simulation) {
  // With the result, the starting states of the runs that warm-start from this one.
  store_.with([&](store::Store& s) {
    finish_and_hand_over(s, lease_, simulation, cpu_used_ - cpu_recorded_);
  });
  cpu_recorded_ = cpu_used_;
}

void StoreSink::failed(const std::string& message) {
  store_.with([&](store::Store& s) { s.fail_run(lease_, message); });
}

}  // namespace granular::sweeps
