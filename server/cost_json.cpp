#include "server/cost_json.hpp"

namespace granular::server {
namespace {
constexpr double kSecondsPerHour = 3600.0;
}  // namespace

nlohmann::json calibration_source_json(const sweeps::CalibrationOrigin& origin) {
  const bool probed = origin.probe_ms != 0;
  return {{"text", origin.text()},
          {"frictionless", sweeps::to_string(origin.frictionless)},
          {"frictional", sweeps::to_string(origin.frictional)},
          {"frictionless_runs", origin.frictionless_runs},
          {"frictional_runs", origin.frictional_runs},
          {"frictionless_cpu_runs", origin.frictionless_cpu_runs},
          {"frictional_cpu_runs", origin.frictional_cpu_runs},
          {"probe", probed ? nlohmann::json{{"host", origin.host},
                                            {"cpu_model", origin.cpu_model},
                                            {"measured_at", store::iso8601_utc(origin.probe_ms)},
                                            {"wall_over_cpu", origin.probe_wall_over_cpu}}
                           : nlohmann::json(nullptr)}};
}

nlohmann::json run_estimate_json(const engine::RunParameters& run, const sweeps::RunEstimate& e) {
  return {{"S", run.point.stiffness},
          {"I", run.point.inertial_number},
          {"mu_p", run.point.friction},
          {"grains", run.system.grains},
          {"dt", e.dt},
          {"steps_per_strain", e.steps_per_strain},
          {"strain", e.strain},
          {"transient_strain", e.transient_strain},
          {"slowest_statistic", e.slowest},
          {"particle_steps", e.particle_steps},
          {"preparation_particle_steps", e.preparation_particle_steps},
          {"core_hours", e.core_seconds / kSecondsPerHour}};
}

nlohmann::json campaign_estimate_json(const std::vector<engine::RunParameters>& runs,
                                      const sweeps::CampaignEstimate& estimate, WallTimeSlots slots, bool per_run,
                                      const sweeps::MachineCalibration& calibration) {
  nlohmann::json out = {{"runs", runs.size()},
                        {"core_hours", estimate.core_seconds / kSecondsPerHour},
                        {"core_seconds", estimate.core_seconds},
                        {"particle_steps", estimate.particle_steps}};
  if (!runs.empty()) {
    nlohmann::json longest = run_estimate_json(runs[estimate.longest], estimate.runs[estimate.longest]);
    longest["index"] = estimate.longest;
    out["longest"] = longest;
  }
  out["wall_hours"] = {
      {"jobs", slots.jobs},
      {"local", sweeps::wall_seconds(estimate, slots.jobs, calibration.constants.claim_over_cpu) /
                    kSecondsPerHour},
      {"workers", slots.workers},
      {"slurm", slots.workers > 0 ? nlohmann::json(sweeps::wall_seconds(estimate, slots.workers * slots.jobs) / kSecondsPerHour)
                                  : nlohmann::json(nullptr)}};
  const sweeps::CostCalibration& c = calibration.constants;
  nlohmann::json variance = nlohmann::json::object();
  for (std::size_t k = 0; k < c.variance.size(); ++k)
    variance[std::string(engine::statistics::kStoppingStatistics[k].name)] = {
        {"frictionless", c.variance[k].frictionless},
        {"frictional", c.variance[k].frictional},
        {"exponent", c.variance[k].exponent},
        {"tolerance_factor", engine::statistics::kStoppingStatistics[k].tolerance_factor}};
  // steps per strain over 1/(I dt): f(I) = at_reference (I/0.01)^exponent, per kernel
  const nlohmann::json steps_factor = {{"frictionless",
                                        {{"at_reference", c.frictionless_steps.at_reference},
                                         {"exponent", c.frictionless_steps.exponent}}},
                                       {"frictional",
                                        {{"at_reference", c.frictional_steps.at_reference},
                                         {"exponent", c.frictional_steps.exponent}}}};
  out["calibration"] = {
      {"frictionless_rate", c.frictionless_rate},
      {"frictional_rate", c.frictional_rate},
      {"sample_seconds_per_grain", c.sample_seconds_per_grain},
      {"gamma_pdf_sample_seconds_per_grain", c.gamma_pdf_sample_seconds_per_grain},
      {"variance", variance},
      {"steady_start_after_transient", c.steady_start_after_transient},
      {"preparation_time_per_height", c.preparation_time_per_height},
      {"rate_reference_stiffness", c.rate_reference_stiffness},
      {"frictionless_stiffness_exponent", c.frictionless_stiffness_exponent},
      {"frictional_stiffness_exponent", c.frictional_stiffness_exponent},
      {"run_overhead_seconds", c.run_overhead_seconds},
      {"claim_over_cpu", c.claim_over_cpu},
      {"variance_reference_grains", c.variance_reference_grains},
      {"variance_grains_exponent", c.variance_grains_exponent},
      {"steps_factor", steps_factor},
      {"source", calibration_source_json(calibration.origin)}};
  if (per_run) {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t k = 0; k < runs.size(); ++k) list.push_back(run_estimate_json(runs[k], estimate.runs[k]));
    out["per_run"] = list;
  }
  return out;
}

}  // namespace granular::server
