#pragma once
// The calibration `granular plan --db` and POST /api/campaigns use (sweeps/cost_calibration.hpp
// for the arithmetic): the store's newest rate probe of this machine and engine, refined by the
// store's finished runs of this engine on this host; the compiled-in one when the store has
// neither.
#include "store/store.hpp"
#include "sweeps/cost_calibration.hpp"

namespace granular::sweeps {

enum class ProbePolicy {
  stored_only,    // never probe (an HTTP request must not spend seconds of a core)
  when_missing,   // probe and record when this machine and engine have no probe yet
  always,         // probe again and record (`plan --recalibrate`)
};

MachineCalibration store_calibration(store::Store& store, ProbePolicy policy);

// store_calibration(store, stored_only) (never probing), computed again only when what it reads
// changed (Store::calibration_stamp: a new probe, a run finished), per store file: what the live
// cost reports use (the campaign answer's core-hours and ETA, the logs of `run` and `serve`, the
// refinement's budget), so they price what is left as `plan --db` does without fitting the store's
// runs again every few seconds. Safe from any thread.
MachineCalibration cached_store_calibration(const store::Store& store);

// A probe now, not recorded (`plan --recalibrate` without a store).
MachineCalibration probe_calibration();

}  // namespace granular::sweeps
