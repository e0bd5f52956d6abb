// `granular archive --db F --out A`: a copy of the store for reading and serving, without the
// runs' end states and prepared packings (store/store.hpp, write_archive).
#include <cstdio>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "store/store.hpp"

namespace granular::commands {

int archive(int argc, char** argv) {
  cli::Args args(
      "granular archive [--db granular.db] --out ARCHIVE.db [--no-series] [--resumable]",
      "Writes a copy of the store without the runs' end states (checkpoints) and prepared "
      "packings:\n"
      "campaigns, runs, statistics, series, Γ̇ p.d.f.s and provenance, for `campaigns`, `export` "
      "and\n"
      "`serve --jobs 0` (e.g. a campaign's results committed beside the page computed from them).\n"
      "Extending a campaign, warm starts and resuming need what it leaves out: an unfinished run\n"
      "would start over. --no-series leaves out the runs' sample series too (their time plots; "
      "the\n"
      "statistics, fits and crossovers do not need them). --resumable keeps the unfinished runs'\n"
      "checkpoints, the end states a pending warm start still waits for and the prepared "
      "packings:\n"
      "`run` on a copy of the archive on another machine resumes the campaign where it stopped. "
      "The store is read, not changed; ARCHIVE.db must not exist.");
  args.option("db", "granular.db", "SQLite database file to archive")
      .option("out", "", "the archive to write (a new file)")
      .flag("no-series", "leave out the runs' sample series")
      .flag("resumable",
            "keep the unfinished runs' checkpoints, the end states pending warm starts wait for "
            "and the prepared packings");
  if (!args.parse(argc, argv)) return 0;
  if (args.text("out").empty()) {
    std::fprintf(stderr, "granular archive: --out ARCHIVE.db is required\n");
    return 2;
  }
  const store::Store db = store::Store::open_read_only(args.text("db"));
  const bool resumable = args.is_set("resumable");
  const store::ArchiveSummary summary = db.write_archive(args.text("out"), !args.is_set("no-series"), resumable);
  std::printf("%s: %lld bytes; left out %lld end states, %lld prepared packings and %lld series samples\n",
              args.text("out").c_str(), static_cast<long long>(summary.bytes),
              static_cast<long long>(summary.dropped_checkpoints), static_cast<long long>(summary.dropped_packings),
              static_cast<long long>(summary.dropped_series));
  if (resumable)
    std::printf(
        "kept %lld checkpoints for the %lld unfinished runs (theirs, and the end states their warm "
        "starts wait for): `run` on the archive resumes them\n",
        static_cast<long long>(summary.kept_checkpoints),
        static_cast<long long>(summary.unfinished_runs));
  else if (summary.unfinished_runs > 0)
    std::fprintf(stderr, "granular archive: %lld runs are pending or running; from the archive they would start over\n",
                 static_cast<long long>(summary.unfinished_runs));
  return 0;
}

}  // namespace granular::commands
