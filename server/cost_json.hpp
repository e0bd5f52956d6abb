#pragma once
// The campaign cost estimate (sweeps/cost.hpp) as JSON, the same object for `granular plan
// --json` and POST /api/campaigns ("estimate"):
//   {"runs": n, "core_hours", "core_seconds", "particle_steps",
//    "longest": {"index", "S", "I", "mu_p", "core_hours", ...},
//    "wall_hours": {"jobs": J, "local": h, "workers": W, "slurm": h|null},
//    "calibration": {the model's constants, sweeps::CostCalibration, and "source": where its
//                    rates came from (sweeps/cost_calibration.hpp: "text", per kernel "compiled-in",
//                    "probe" or "store runs", the probe's host, time and wall/CPU ratio)},
//    "per_run": [{"S", "I", "mu_p", "grains", "dt", "steps_per_strain", "strain", "transient_strain",
//                 "slowest_statistic" (the one that decides when it stops, "" if none),
//                 "particle_steps", "preparation_particle_steps", "core_hours"}, ...]}
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/parameters.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/cost_calibration.hpp"

namespace granular::server {

struct WallTimeSlots {
  int jobs = 1;     // local cores (or runs per Slurm worker)
  int workers = 0;  // Slurm workers, each running `jobs` runs; 0 = not asked
};

// Where the calibration's rates came from: {"text", "frictionless", "frictional" (each
// "compiled-in", "probe" or "store runs"), "frictionless_runs", "frictional_runs" (the finished
// runs fitted), "frictionless_cpu_runs", "frictional_cpu_runs" (of them, those fitted by their CPU
// seconds; the others by their claim's wall time), "probe": {"host", "cpu_model", "measured_at",
// "wall_over_cpu"} or null} (the "source" above; the campaign answer's "calibration").
nlohmann::json calibration_source_json(const sweeps::CalibrationOrigin& origin);

nlohmann::json run_estimate_json(const engine::RunParameters& run, const sweeps::RunEstimate& estimate);
nlohmann::json campaign_estimate_json(const std::vector<engine::RunParameters>& runs,
                                      const sweeps::CampaignEstimate& estimate, WallTimeSlots slots,
                                      bool per_run = true,
                                      const sweeps::MachineCalibration& calibration = sweeps::compiled_in_calibration());

}  // namespace granular::server
