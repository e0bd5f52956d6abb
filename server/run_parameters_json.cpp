#include "server/run_parameters_json.hpp"

#include "sweeps/json_input.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::server {

nlohmann::json run_parameters_to_json(const engine::RunParameters& parameters) {
  return sweeps::parse_json(sweeps::single_run_sweep(parameters));
}

engine::RunParameters run_parameters_from_json(const nlohmann::json& sweep) {
  sweeps::SweepSpec spec = sweeps::parse_sweep(sweep.dump(), "run");
  if (spec.runs.size() != 1)
    throw sweeps::SweepError("/points", std::to_string(spec.runs.size()) + " runs", "must describe exactly one run");
  return spec.runs.front();
}

}  // namespace granular::server
