#pragma once
// A run's parameters on the wire (worker protocol): a one-run sweep file, so the worker reads it
// with the same parser and validation as every sweep (sweeps/sweep_file.hpp). Doubles survive
// the trip bit-exactly (nlohmann writes the shortest text that reads back the same).
#include <nlohmann/json.hpp>

#include "engine/parameters.hpp"

namespace granular::server {

nlohmann::json run_parameters_to_json(const engine::RunParameters& parameters);
// Throws sweeps::SweepError if the object is not a valid one-run sweep.
engine::RunParameters run_parameters_from_json(const nlohmann::json& sweep);

}  // namespace granular::server
