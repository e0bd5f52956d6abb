#pragma once
// The RunHolder of a run claimed from the store by this process: the local runs of `granular
// run` and `granular serve`. Every write carries the run's lease, so a run handed to someone
// else in the meantime is not overwritten.
#include <string>

#include "store/store.hpp"
#include "sweeps/run_lifecycle.hpp"

namespace granular::sweeps {

class StoreSink : public RunHolder {
 public:
  StoreSink(store::SharedStore& store, store::LeaseRef lease, engine::RunParameters parameters);

  void record_provenance(const std::string& note) override;
  void release() override;
  std::optional<std::vector<std::byte>> prepared_packing() override;
  void packing_prepared(std::span<const std::byte> packing) override;
  void cpu_time_used(double seconds) override { cpu_used_ = seconds; }
  bool checkpoint(double strain, std::span<const std::byte> state) override;
  bool progress(const engine::Progress& progress) override;
  void checkpoint_unusable(const std::string& why) override;
  void finished(const engine::Simulation& simulation) override;
  void failed(const std::string& message) override;

  // Stores the samples taken since the last checkpoint with each checkpoint (run page).
  bool live_series = true;

 private:
  store::SharedStore& store_;
  store::LeaseRef lease_;
  engine::RunParameters parameters_;
  // This execution's CPU seconds (cpu_time_used) and how many of them the store has: each
  // stored write carries the difference.
  double cpu_used_ = 0, cpu_recorded_ = 0;
};

}  // namespace granular::sweeps
