#include "server/results_json.hpp"

#include <cmath>

namespace granular::server {
namespace {

// NaN and ±inf have no JSON spelling: null means "not measured".
nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace

std::vector<std::pair<std::string, nlohmann::json>> scalar_fields(
    const engine::RunParameters& parameters, const engine::RunResults& results,
    const RunCost& cost) {
  std::vector<std::pair<std::string, nlohmann::json>> fields;
  auto scalar = [&](const char* key, double value) { fields.emplace_back(key, number(value)); };
  auto estimate = [&](const std::string& key, const engine::Estimate& e) {
    fields.emplace_back(key, number(e.mean));
    fields.emplace_back(key + "_err", number(e.error));
  };
  const auto& point = parameters.point;
  const auto& system = parameters.system;
  scalar("S", point.stiffness);
  scalar("I_target", point.inertial_number);
  scalar("mu_p", point.friction);
  fields.emplace_back("grains", system.grains);
  scalar("height_target", system.height);
  fields.emplace_back("seed", system.seed);
  fields.emplace_back("status", engine::to_string(results.status));
  fields.emplace_back("message", results.message);
  scalar("strain", results.strain);
  scalar("transient_strain", parameters.convergence.transient_strain);
  scalar("max_transient_strain", parameters.convergence.max_transient_strain);
  scalar("measuring_start_strain", results.measuring_start_strain);
  fields.emplace_back("steps", results.steps);
  fields.emplace_back("preparation_steps", results.preparation_steps);
  scalar("dt", results.dt);
  scalar("wall_mass", results.wall_mass);
  estimate("I", results.I);
  estimate("I_lower", results.I_lower);
  estimate("I_upper", results.I_upper);
  estimate("mu", results.mu);
  estimate("mu_top", results.mu_top);
  estimate("mu_bot", results.mu_bot);
  estimate("mu_bulk", results.mu_bulk);
  estimate("phi", results.phi);
  estimate("Z", results.Z);
  estimate("Z_nr", results.Z_nr);
  estimate("non_rattler_fraction", results.non_rattler_fraction);
  estimate("zeta", results.zeta);
  estimate("dZ", results.dZ);
  estimate("dEk", results.dEk);
  estimate("Ep", results.Ep);
  scalar("dEp", results.dEp);
  scalar("dEp_err", results.dEp_err);
  estimate("H", results.H);
  scalar("dH", results.dH);
  scalar("dH_err", results.dH_err);
  scalar("dEg", results.dEg);
  scalar("dGamma", results.dGamma);
  // slip = slip_bottom + slip_top: γ̇_bulk H = V (1 − slip) for a linear bulk profile
  scalar("slip", results.slip_bottom + results.slip_top);
  scalar("slip_bottom", results.slip_bottom);
  scalar("slip_top", results.slip_top);
  scalar("wall_pressure_ratio", results.wall_pressure_ratio);
  scalar("energy_balance_residual", results.energy_balance_residual);
  // μ_top − μ_bot and its error: |wall_imbalance| > ~3 wall_imbalance_err means the flow was
  // still accelerating (the walls' momentum balance fails).
  scalar("wall_imbalance", results.wall_imbalance);
  scalar("wall_imbalance_err", results.wall_imbalance_err);
  scalar("overlap_max", results.overlap_max);
  scalar("overlap_mean", results.overlap_mean);
  scalar("wall_seconds", cost.wall_seconds);
  scalar("particle_steps_per_second", cost.particle_steps_per_second);
  return fields;
}

std::vector<std::string> scalar_keys() {
  std::vector<std::string> keys;
  for (auto& [key, value] : scalar_fields(engine::RunParameters{}, engine::RunResults{}, RunCost{}))
    keys.push_back(key);
  return keys;
}

nlohmann::json results_to_json(const engine::RunParameters& parameters,
                               const engine::RunResults& results, const RunCost& cost) {
  nlohmann::json object = nlohmann::json::object();
  for (auto& [key, value] : scalar_fields(parameters, results, cost))
    object[key] = std::move(value);
  nlohmann::json edges = nlohmann::json::array(), density = nlohmann::json::array();
  for (double e : results.gamma_pdf.edges) edges.push_back(number(e));
  for (double d : results.gamma_pdf.density) density.push_back(number(d));
  object["gamma_pdf"] = {{"edges", std::move(edges)}, {"density", std::move(density)}};
  return object;
}

nlohmann::json series_to_json(const engine::RunResults& results) {
  nlohmann::json series = nlohmann::json::object();
  auto column = [&](const char* key, double engine::Sample::*member) {
    nlohmann::json values = nlohmann::json::array();
    for (const engine::Sample& sample : results.series) values.push_back(number(sample.*member));
    series[key] = std::move(values);
  };
  column("strain", &engine::Sample::strain);
  column("mu", &engine::Sample::mu);
  column("mu_bulk", &engine::Sample::mu_bulk);
  column("phi", &engine::Sample::phi);
  column("Z", &engine::Sample::Z);
  column("H", &engine::Sample::H);
  column("Ek", &engine::Sample::Ek);
  column("Ep", &engine::Sample::Ep);
  return series;
}

}  // namespace granular::server
