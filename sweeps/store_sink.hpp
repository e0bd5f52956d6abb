#pragma once
// A RunSink that writes straight into the store: the local runs of `granular run` and
// `granular serve`. Every write carries the run's lease, so a run handed to someone else in the
// meantime is not overwritten.
#include <chrono>
#include <functional>
#include <string>

#include "store/store.hpp"
#include "sweeps/run_executor.hpp"

namespace granular::sweeps {

class StoreSink : public RunSink {
 public:
  StoreSink(store::SharedStore& store, store::LeaseRef lease, engine::RunParameters parameters);

  std::optional<std::vector<std::byte>> prepared_packing() override;
  void packing_prepared(std::span<const std::byte> packing) override;
  bool checkpoint(double strain, std::span<const std::byte> state) override;
  bool progress(const engine::Progress& progress) override;
  void checkpoint_unusable(const std::string& why) override;
  void finished(const engine::Simulation& simulation) override;
  void failed(const std::string& message) override;

  // Called with every progress report (e.g. the live display of `granular run`).
  std::function<void(const engine::Progress&)> on_progress;
  // Stores the samples taken since the last checkpoint with each checkpoint (run page).
  bool live_series = true;
  // How often the run's strain and μ go to the store (one row update, for the dashboard) and
  // the sink asks whether the run is still wanted.
  std::chrono::duration<double> store_progress_interval{2};

 private:
  store::SharedStore& store_;
  store::LeaseRef lease_;
  engine::RunParameters parameters_;
  std::chrono::steady_clock::time_point last_stored_progress_{};
};

}  // namespace granular::sweeps
