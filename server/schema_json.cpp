// The schema as JSON (schema_json.hpp), from engine/schema/, store/transitions.hpp and the sweep
// parser's defaults.
#include "server/schema_json.hpp"

#include <array>
#include <cmath>
#include <string_view>

#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/run_statuses.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "server/results_json.hpp"
#include "store/transitions.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// A range's end: null where there is none (JSON has no infinity).
json bound(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json parameters_json() {
  // The defaults a sweep file gets for what it leaves out (sweeps/sweep_file.hpp).
  const engine::RunParameters defaults = sweeps::default_sweep_run();
  json rows = json::array();
  for (const engine::schema::ParameterField& field : engine::schema::parameter_fields()) {
    json row = {{"name", std::string(field.name)},
                {"key", parameter_output_key(field.name)},  // in a run's JSON and CSV
                {"section", std::string(engine::schema::section_name(field.section))},
                {"unit", std::string(field.unit)},
                {"help", std::string(field.help)},
                {"minimum", bound(field.minimum)},
                {"minimum_inclusive", field.minimum_inclusive},
                {"maximum", bound(field.maximum)},
                {"maximum_inclusive", field.maximum_inclusive},
                {"real", engine::schema::is_real(field)},
                {"default", engine::schema::value_of(field, defaults)},
                {"preparation", field.preparation},
                {"identity", field.identity}};
    // A named field (wall_control): its values' names, value k the k-th; sweep files take them.
    if (!field.value_names.empty()) {
      json names = json::array();
      for (std::string_view name : field.value_names) names.push_back(std::string(name));
      row["values"] = names;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

json statistics_json() {
  json rows = json::array();
  for (const engine::schema::StatisticField& field : engine::schema::statistic_fields())
    rows.push_back({{"key", std::string(field.key)},
                    {"unit", std::string(field.unit)},
                    {"meaning", std::string(field.meaning)},
                    // an estimate (mean_with_block_error, finite_mean_with_block_error) comes with
                    // key + "_err", its block-averaged error; "series" is the recorded sample
                    // column it reduces ("" for one the run computes itself)
                    {"reducer", std::string(engine::schema::reducer_name(field.reducer))},
                    {"series", std::string(field.series)},
                    {"with_error", field.estimate != nullptr}});
  return rows;
}

json run_statuses_json() {
  json rows = json::array();
  for (const engine::schema::RunStatusRow& row : engine::schema::run_statuses())
    rows.push_back({{"name", row.name},
                    {"meaning", std::string(row.meaning)},
                    {"terminal", row.terminal},
                    {"finished", row.finished},
                    {"measured", row.measured},
                    {"failure", row.failure},
                    {"counted_as", engine::schema::run_status(row.counted_as).name},
                    {"kind", std::string(row.kind)}});
  return rows;
}

json campaign_statuses_json() {
  json rows = json::array();
  for (const store::CampaignStatusRow& row : store::campaign_statuses())
    rows.push_back({{"name", row.name},
                    {"meaning", std::string(row.meaning)},
                    {"open", row.open},
                    {"follows_runs", row.follows_runs},
                    {"actions", campaign_actions_json(row.status)}});
  return rows;
}

// The top-level keys of a sweep file (docs/design.md §3, README "Sweep file"), what each holds
// and, for the sections of parameters, the parameter table's section it holds.
struct SweepKey {
  std::string_view key;
  std::string_view meaning;
  std::string_view parameters;  // a section_name(), or "" for a key that holds no parameters
};
constexpr std::array kSweepKeys = {
    SweepKey{"name", "the campaign's name (the file's stem when left out on the command line)", ""},
    SweepKey{"comment", "free text, e.g. the cost in core-hours", ""},
    SweepKey{"priority", "higher runs first when the scheduler orders by it (default 0)", ""},
    SweepKey{"grid",
             "the axes S, I, mu_p: a list of values, or {\"logspace\"|\"linspace\": [a, b], "
             "\"count\": n}",
             "point"},
    SweepKey{"points", "single state points {\"S\", \"I\", \"mu_p\"}, added to the grid", "point"},
    SweepKey{"system", "the cell and its grains", "system"},
    SweepKey{"convergence", "when a run measures and when it stops", "convergence"},
    SweepKey{"measure", "what a run samples", "measure"},
    SweepKey{"warm_start",
             "none, from_high_I or from_low_I: a run starts from its neighbour's sheared end state",
             ""},
    SweepKey{
        "overrides",
        "a list of {\"where\": {axis: {\"min\", \"max\"}}, section: {...}} changing the sections' "
        "values for some runs",
        ""},
    SweepKey{
        "refine",
        "{\"budget_core_hours\", \"targets\": [{\"line\", \"precision\"} | {\"fit\", \"error\"}], "
        "\"bounds\": {\"I\": [lo, hi], \"S\": [lo, hi]}, \"max_S_ratio\", \"warm_start\", "
        "\"max_strain\"}: runs "
        "added after the grid (and at new S within bounds.S) until every target is met or the "
        "budget is spent",
        ""},
};

// The example the docs and the dashboard's "Insert example" show: a 2 x 3 x 2 grid with every
// section as the parser fills it in (its defaults, in the file's own spelling).
constexpr const char* kExampleSweep =
    R"({"name": "demo", "grid": {"S": [100, 1000], "I": {"logspace": [0.001, 0.1], "count": 3}, "mu_p": [0.0, 0.4]}})";

json sweep_file_json() {
  json keys = json::array();
  for (const SweepKey& key : kSweepKeys)
    keys.push_back({{"key", std::string(key.key)},
                    {"meaning", std::string(key.meaning)},
                    {"parameters", key.parameters.empty() ? json(nullptr) : json(std::string(key.parameters))}});
  json example = json::parse(sweeps::parse_sweep(kExampleSweep).definition);
  json defaults = json::object();
  for (const SweepKey& key : kSweepKeys)
    if (!key.parameters.empty() && example.contains(key.key) && key.parameters != "point")
      defaults[std::string(key.key)] = example[std::string(key.key)];
  return {{"keys", keys}, {"defaults", defaults}, {"example", example}};
}

}  // namespace

json campaign_actions_json(store::CampaignStatus status) {
  json out = json::object();
  for (const auto& edge : store::campaign_edges()) {
    if (edge.from != status) continue;
    const char* route = edge.action == store::CampaignAction::submit         ? "resume"
                        : edge.action == store::CampaignAction::retry_failed ? "retry"
                                                                             : store::to_string(edge.action);
    out[route] = edge.refusal ? json(edge.refusal) : json(true);
  }
  return out;
}

json schema_json() {
  return {{"parameters", parameters_json()},
          {"statistics", statistics_json()},
          {"run_statuses", run_statuses_json()},
          {"campaign_statuses", campaign_statuses_json()},
          {"sweep_file", sweep_file_json()}};
}

const std::string& schema_text() {
  static const std::string text = schema_json().dump();
  return text;
}

}  // namespace granular::server
