#include "sweeps/machine_calibration.hpp"

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "sweeps/rate_probe.hpp"

namespace granular::sweeps {

namespace {

// The probe (or the compiled-in constants) refined by the store's finished runs on this machine.
MachineCalibration refined_by_store_runs(const store::Store& store,
                                         const store::MachineIdentity& machine,
                                         const std::optional<store::RateProbeRecord>& probe) {
  const MachineCalibration base =
      probe ? calibration_from_probe(*probe) : compiled_in_calibration();
  const double probe_exponent = 0.5 * (base.constants.frictionless_stiffness_exponent +
                                       base.constants.frictional_stiffness_exponent);
  const auto runs = store.finished_run_timings(machine.engine_version, machine.host);
  const MachineCalibration rates =
      refine_with_runs(base, fit_run_rates(run_cost_points(runs), probe_exponent));
  return refine_with_strains(rates, fit_run_strains(runs, rates.constants));
}

}  // namespace

MachineCalibration store_calibration(store::Store& store, ProbePolicy policy) {
  const store::MachineIdentity machine = this_machine();
  std::optional<store::RateProbeRecord> probe;
  if (policy != ProbePolicy::always) probe = store.latest_rate_probe(machine);
  if (!probe && policy != ProbePolicy::stored_only) {
    store.record_rate_probe(store::RateProbeRecord{machine, 0, run_rate_probe()});
    probe = store.latest_rate_probe(machine);
  }
  return refined_by_store_runs(store, machine, probe);
}

MachineCalibration cached_store_calibration(const store::Store& store) {
  struct Cached {
    store::CalibrationStamp stamp;
    MachineCalibration calibration;
  };
  static std::mutex mutex;
  static std::map<std::string, Cached> by_path;
  static const store::MachineIdentity machine = this_machine();
  const store::CalibrationStamp stamp = store.calibration_stamp(machine);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (const auto found = by_path.find(store.path());
        found != by_path.end() && found->second.stamp == stamp)
      return found->second.calibration;
  }
  // Computed outside the lock (another thread may compute the same meanwhile: the same result).
  MachineCalibration calibration =
      refined_by_store_runs(store, machine, store.latest_rate_probe(machine));
  std::lock_guard<std::mutex> lock(mutex);
  by_path[store.path()] = Cached{stamp, calibration};
  return calibration;
}

MachineCalibration probe_calibration() {
  const auto now = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::system_clock::now().time_since_epoch());
  return calibration_from_probe(store::RateProbeRecord{this_machine(), now.count(), run_rate_probe()});
}

}  // namespace granular::sweeps
