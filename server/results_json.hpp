#pragma once
// The one mapping of a run's parameters and results to JSON (and to CSV columns). Every edge that
// shows per-run statistics (`granular simulate --json`, campaign export, the HTTP API) uses it,
// so the keys are the same everywhere (docs/design.md §3).
//
// Keys, in order: every parameter of engine/schema/parameter_fields.hpp under its table name
// (I and height as I_target and height_target, the gamma_pdf flag as gamma_pdf_measured, since
// the measured I, H and the histogram own those names); the outcome (status, message, steps,
// preparation_steps); every statistic of engine/schema/statistic_fields.hpp (an estimate as
// `key` and `key_err`); the cost (wall_seconds, particle_steps_per_second over the shear phase,
// cpu_seconds);
// and gamma_pdf {edges, density}. A value that was not measured (NaN) is written as null.
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/parameters.hpp"
#include "engine/results.hpp"

namespace granular::server {

// A number as JSON: NaN and ±inf have no JSON spelling, so they are null ("not measured").
nlohmann::json number(double value);

struct RunCost {
  double wall_seconds = 0;               // whole run, preparation included
  double particle_steps_per_second = 0;  // N × shear steps / wall time of the shear phase
  // The thread CPU seconds its simulation used, over every claim (store::RunRecord::cpu_seconds);
  // NaN (null): not measured.
  double cpu_seconds = std::numeric_limits<double>::quiet_NaN();
};

// The scalar columns in their display/CSV order, with their values (numbers, or strings for
// status and message).
std::vector<std::pair<std::string, nlohmann::json>> scalar_fields(
    const engine::RunParameters& parameters, const engine::RunResults& results,
    const RunCost& cost);

// The run's state point (the grid's axes: the parameter table's point fields) under the keys
// scalar_fields gives them (I as I_target): what a run without results shows of itself.
void put_state_point(nlohmann::json& out, const engine::RunParameters& parameters);

// A parameter's key in that JSON: its table name, or I_target, height_target,
// gamma_pdf_measured (above).
std::string parameter_output_key(std::string_view name);

// The ordered scalar keys (the CSV header): exactly the keys of scalar_fields.
std::vector<std::string> scalar_keys();

// Every scalar field plus "gamma_pdf": {"edges": [...], "density": [...]}.
nlohmann::json results_to_json(const engine::RunParameters& parameters,
                               const engine::RunResults& results, const RunCost& cost);

// The sampled time series (every sample after the start of shear), one array per quantity of
// engine::schema::sample_fields(), all of the same length: {"strain": [...], "mu": [...], ...}.
nlohmann::json series_to_json(const std::vector<engine::Sample>& series);

// The running mean of μ over the samples from from_strain on, with its block-averaged standard
// error (engine::statistics::block_average of each prefix, the convergence rule's estimate), at
// up to max_points prefixes spread evenly, the last one the whole series; prefixes of fewer
// than kRunningMeanMinSamples samples are left out. {"strain": [...], "mean": [...],
// "error": [...], "from_strain": from_strain}, the three arrays of one length.
inline constexpr std::size_t kRunningMeanMinSamples = 8;
nlohmann::json running_mean_json(const std::vector<engine::Sample>& series, double from_strain,
                                 std::size_t max_points = 120);

}  // namespace granular::server
