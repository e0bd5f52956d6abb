// `granular export --db F --campaign ID|NAME [--format csv|json]`: the per-run statistics of a
// campaign with the keys of `granular simulate --json` (server/results_json.hpp), plus run_id.
// Only runs that have a result are exported; how many were left out goes to stderr.
#include <iostream>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/results_json.hpp"
#include "store/store.hpp"

namespace granular::commands {
namespace {

std::string csv_cell(const nlohmann::json& value) {
  if (value.is_null()) return "";
  if (!value.is_string()) return value.dump();
  std::string text = value.get<std::string>(), quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// Wall time from the store's timestamps: first start to finish, interruptions included; the
// measured CPU time.
server::RunCost cost_of(const store::RunRecord& record, const engine::RunResults& results) {
  server::RunCost cost;
  if (record.cpu_seconds) cost.cpu_seconds = *record.cpu_seconds;
  if (record.started_ms && record.finished_ms) {
    cost.wall_seconds = static_cast<double>(*record.finished_ms - *record.started_ms) / 1000.0;
    if (cost.wall_seconds > 0)
      cost.particle_steps_per_second =
          static_cast<double>(record.parameters.system.grains) * static_cast<double>(results.steps) / cost.wall_seconds;
  }
  return cost;
}

}  // namespace

int export_(int argc, char** argv) {
  cli::Args args("granular export --db granular.db --campaign ID|NAME [--format csv|json]",
                 "Prints a campaign's per-run statistics (the keys of `granular simulate --json`, and run_id).\n"
                 "wall_seconds and particle_steps_per_second span from the run's first start to its end;\n"
                 "cpu_seconds is the thread CPU time its simulation used, over every claim (empty: not measured).");
  args.option("db", "granular.db", "SQLite database file")
      .option("campaign", "", "campaign id or name")
      .option("format", "json", "csv or json");
  if (!args.parse(argc, argv)) return 0;
  const std::string format = args.text("format");
  if (format != "csv" && format != "json") throw cli::UsageError("--format " + format + ": must be csv or json");
  if (args.text("campaign").empty()) throw cli::UsageError("--campaign: needed (an id or a name)");

  store::Store db = store::Store::open_read_only(args.text("db"));
  auto campaign = db.find_campaign(std::string_view(args.text("campaign")));
  if (!campaign) throw cli::UsageError("--campaign " + args.text("campaign") + ": no such campaign in " + args.text("db"));

  nlohmann::json rows = nlohmann::json::array();
  int skipped = 0;
  if (format == "csv") {
    std::cout << "run_id";
    for (const auto& key : server::scalar_keys()) std::cout << "," << key;
    std::cout << "\n";
  }
  for (const auto& record : db.runs_of_campaign(campaign->id)) {
    auto results = db.load_results(record.run_id);
    if (!results) {
      ++skipped;
      continue;
    }
    server::RunCost cost = cost_of(record, *results);
    if (format == "json") {
      nlohmann::json row = server::results_to_json(record.parameters, *results, cost);
      row["run_id"] = record.run_id;
      rows.push_back(std::move(row));
    } else {
      std::cout << record.run_id;
      for (const auto& [key, value] : server::scalar_fields(record.parameters, *results, cost))
        std::cout << "," << csv_cell(value);
      std::cout << "\n";
    }
  }
  if (format == "json") std::cout << rows.dump(2) << "\n";
  if (skipped > 0) std::cerr << "export: " << skipped << " runs without a result yet were left out\n";
  return 0;
}

}  // namespace granular::commands
