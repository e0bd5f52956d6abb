// The schema route (routes.hpp): the tables the code follows, served, so that the dashboard, the
// Python in bench/ and docs can read names, units, meanings, ranges and defaults instead of
// spelling them (issue 23).
#include <cmath>
#include <string>

#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/run_statuses.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"
#include "sweeps/sweep_spec.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// A range's end: null where there is none (JSON has no infinity).
json bound(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json parameters_json() {
  // The defaults a sweep file gets for what it leaves out (sweeps/sweep_spec.hpp).
  const engine::RunParameters defaults = sweeps::default_sweep_run();
  json rows = json::array();
  for (const engine::schema::ParameterField& field : engine::schema::parameter_fields())
    rows.push_back({{"name", std::string(field.name)},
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
                    {"identity", field.identity}});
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
                    {"failure", row.failure}});
  return rows;
}

void get_schema(const httplib::Request& request, httplib::Response& response) {
  // The tables are compiled in: one body for the server's life.
  static const std::string body =
      json{{"parameters", parameters_json()}, {"statistics", statistics_json()}, {"run_statuses", run_statuses_json()}}
          .dump();
  if (!answered_not_modified(request, response, body_tag(body))) send_json_text(response, body);
}

}  // namespace

void mount_schema_routes(httplib::Server& server) { server.Get("/api/schema", route(get_schema)); }

}  // namespace granular::server
