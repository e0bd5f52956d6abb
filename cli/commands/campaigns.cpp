// `granular campaigns [--db F]`: the store's campaigns with their progress and measured CPU hours.
#include <cstdio>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "store/store.hpp"

namespace granular::commands {

int campaigns(int argc, char** argv) {
  cli::Args args("granular campaigns [--db granular.db]", "Lists the campaigns of a database with their progress and the CPU hours their runs measured.");
  args.option("db", "granular.db", "SQLite database file");
  if (!args.parse(argc, argv)) return 0;
  store::Store db = store::Store::open_read_only(args.text("db"));
  // The words of store::CampaignProgress, as in the API and on the dashboard: finished = ended
  // in a final status of its own, of which converged, unconverged, overlap_bound and failed.
  // cpu_hours: the CPU time its runs measured (RunRecord::cpu_seconds), "-" when none did (runs of
  // an older build or worker); the plan's model of what is left is `granular plan --db`'s.
  std::printf("%-4s %-24s %-9s %6s %8s %9s %11s %13s %6s %7s %7s %9s %9s  %s\n", "id", "name",
              "status", "total", "finished", "converged", "unconverged", "overlap_bound", "failed",
              "running", "pending", "cancelled", "cpu_hours", "updated");
  for (const auto& c : db.list_campaigns()) {
    const auto& p = c.progress;
    char cpu_hours[32] = "-";
    if (c.cpu_measured_runs > 0)
      std::snprintf(cpu_hours, sizeof cpu_hours, "%.3g", c.cpu_seconds / 3600);
    std::printf("%-4lld %-24s %-9s %6d %8d %9d %11d %13d %6d %7d %7d %9d %9s  %s\n",
                static_cast<long long>(c.id), c.name.c_str(), store::to_string(c.status), p.total,
                p.finished(), p.converged, p.unconverged, p.overlap_bound, p.failed, p.running,
                p.pending, p.cancelled, cpu_hours, store::iso8601_utc(c.updated_ms).c_str());
  }
  return 0;
}

}  // namespace granular::commands
