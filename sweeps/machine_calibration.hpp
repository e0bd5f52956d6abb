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

// A probe now, not recorded (`plan --recalibrate` without a store).
MachineCalibration probe_calibration();

}  // namespace granular::sweeps
