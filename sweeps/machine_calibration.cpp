#include "sweeps/machine_calibration.hpp"

#include <chrono>

#include "sweeps/rate_probe.hpp"

namespace granular::sweeps {

MachineCalibration store_calibration(store::Store& store, ProbePolicy policy) {
  const store::MachineIdentity machine = this_machine();
  std::optional<store::RateProbeRecord> probe;
  if (policy != ProbePolicy::always) probe = store.latest_rate_probe(machine);
  if (!probe && policy != ProbePolicy::stored_only) {
    store.record_rate_probe(store::RateProbeRecord{machine, 0, run_rate_probe()});
    probe = store.latest_rate_probe(machine);
  }
  const MachineCalibration base = probe ? calibration_from_probe(*probe) : compiled_in_calibration();
  const double probe_exponent = 0.5 * (base.constants.frictionless_stiffness_exponent +
                                       base.constants.frictional_stiffness_exponent);
  const auto runs = store.finished_run_timings(machine.engine_version, machine.host);
  const MachineCalibration rates = refine_with_runs(base, fit_run_rates(run_cost_points(runs), probe_exponent));
  return refine_with_strains(rates, fit_run_strains(runs, rates.constants));
}

MachineCalibration probe_calibration() {
  const auto now = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::system_clock::now().time_since_epoch());
  return calibration_from_probe(store::RateProbeRecord{this_machine(), now.count(), run_rate_probe()});
}

}  // namespace granular::sweeps
