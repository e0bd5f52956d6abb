// `granular schema [--json]`: the tables the code follows (parameters with their sweep defaults,
// statistics, run and campaign statuses, the sweep file's keys), exactly as GET /api/schema
// serves them, so that scripts (bench/cost_model.py) read them without a running server.
#include <cstdio>
#include <iostream>
#include <string>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/schema_json.hpp"

namespace granular::commands {
namespace {

std::string text_of(const nlohmann::json& value) { return value.is_string() ? value.get<std::string>() : value.dump(); }

void print_table(const nlohmann::json& rows, const char* title, const char* key, const char* second,
                 const char* meaning) {
  std::printf("%s:\n", title);
  for (const auto& row : rows)
    std::printf("  %-26s %-22s %s\n", text_of(row.at(key)).c_str(), text_of(row.at(second)).c_str(),
                text_of(row.at(meaning)).c_str());
  std::printf("\n");
}

}  // namespace

int schema(int argc, char** argv) {
  cli::Args args("granular schema [--json]",
                 "Prints the tables the code follows: the run parameters with their sweep-file defaults, the "
                 "statistics\nwith their units and meanings, the run and campaign statuses and the sweep file's keys. "
                 "With --json:\nexactly the body of GET /api/schema (web/API_SHAPES.md).");
  args.flag("json", "print the JSON object of GET /api/schema instead of the tables");
  if (!args.parse(argc, argv)) return 0;
  if (args.is_set("json")) {
    std::cout << server::schema_text() << "\n";
    return 0;
  }
  const nlohmann::json schema = server::schema_json();
  print_table(schema.at("parameters"), "parameters (name, sweep default, meaning)", "name", "default", "help");
  print_table(schema.at("statistics"), "statistics (key, unit, meaning)", "key", "unit", "meaning");
  print_table(schema.at("run_statuses"), "run statuses (name, kind, meaning)", "name", "kind", "meaning");
  print_table(schema.at("campaign_statuses"), "campaign statuses (name, actions, meaning)", "name", "actions",
              "meaning");
  print_table(schema.at("sweep_file").at("keys"), "sweep file keys (key, parameters, meaning)", "key", "parameters",
              "meaning");
  return 0;
}

}  // namespace granular::commands
