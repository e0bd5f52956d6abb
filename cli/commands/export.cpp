// `granular export --db F --campaign ID|NAME [--format csv|json] [--decisions]`: the per-run
// statistics of a campaign with the keys of `granular simulate --json` (server/results_json.hpp),
// plus run_id and state (the run's state in the store now: a run reopened for more strain is
// pending or running while its result, and its `status`, are still the last end's). Only runs that
// have a result are exported; how many were left out goes to stderr.
// --decisions: instead, the runs its refinement added, in the order it decided them, each with
// its decision read back from its provenance (the shape of /api/campaigns/{id} refine.added_runs).
#include <iostream>
#include <iterator>
#include <map>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/http/api_json.hpp"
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

// The refinement's decisions in their order, with the added run's state now.
int export_decisions(const store::Store& db, const store::Campaign& campaign, const std::string& format) {
  std::map<std::string, std::string> status;
  for (const auto& record : db.runs_of_campaign(campaign.id)) status[record.run_id] = store::to_string(record.state);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& record : db.refinements_of_campaign(campaign.id)) {
    nlohmann::json row = {{"run_id", record.run_id}, {"decided_at", store::iso8601_utc(record.recorded_ms)},
                          {"status", status.count(record.run_id) ? status[record.run_id] : "unknown"}};
    row.update(server::refinement_decision_json(record.why));
    rows.push_back(std::move(row));
  }
  if (format == "json") {
    std::cout << rows.dump(2) << "\n";
    return 0;
  }
  const char* columns[] = {"run_id", "decided_at", "status", "target", "mu_p", "S", "I", "I_low", "I_high",
                           "predicted_core_hours", "reason", "why"};
  for (std::size_t k = 0; k < std::size(columns); ++k) std::cout << (k ? "," : "") << columns[k];
  std::cout << "\n";
  for (const auto& row : rows) {
    for (std::size_t k = 0; k < std::size(columns); ++k)
      std::cout << (k ? "," : "") << csv_cell(row.contains(columns[k]) ? row[columns[k]] : nlohmann::json());
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

int export_(int argc, char** argv) {
  cli::Args args(
      "granular export --db granular.db --campaign ID|NAME [--format csv|json] [--decisions]",
      "Prints a campaign's per-run statistics (the keys of `granular simulate --json`, run_id, and "
      "state:\n"
      "the run's state in the store now, pending or running for a run reopened by extend or for "
      "more\n"
      "strain, whose statistics and status are still those of its last end).\n"
      "wall_seconds and particle_steps_per_second span from the run's first start to its end;\n"
      "cpu_seconds is the thread CPU time its simulation used, over every claim (empty: not "
      "measured).\n"
      "--decisions prints instead the runs the campaign's refinement added, in the order it "
      "decided\n"
      "them: the target, the bracket narrowed, the predicted cost and the reason, and the run's "
      "state.");
  args.option("db", "granular.db", "SQLite database file")
      .option("campaign", "", "campaign id or name")
      .option("format", "json", "csv or json")
      .flag("decisions", "the refinement's decisions log instead of the runs' statistics");
  if (!args.parse(argc, argv)) return 0;
  const std::string format = args.text("format");
  if (format != "csv" && format != "json") throw cli::UsageError("--format " + format + ": must be csv or json");
  if (args.text("campaign").empty()) throw cli::UsageError("--campaign: needed (an id or a name)");

  store::Store db = store::Store::open_read_only(args.text("db"));
  auto campaign = db.find_campaign(std::string_view(args.text("campaign")));
  if (!campaign) throw cli::UsageError("--campaign " + args.text("campaign") + ": no such campaign in " + args.text("db"));
  if (args.is_set("decisions")) return export_decisions(db, *campaign, format);

  nlohmann::json rows = nlohmann::json::array();
  int skipped = 0;
  if (format == "csv") {
    std::cout << "run_id,state";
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
      row["state"] = store::to_string(record.state);
      rows.push_back(std::move(row));
    } else {
      std::cout << record.run_id << "," << store::to_string(record.state);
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
