#pragma once
// The sbatch script of `granular slurm submit`: an array of N workers, each of which execs
// `<granular> worker --server URL --jobs J` with the token in the environment variable
// GRANULAR_TOKEN (so it is in neither `ps` output nor the job's log). A pure function of its
// inputs; `granular slurm submit --dry-run` prints exactly what is submitted.
#include <optional>
#include <string>
#include <string_view>

namespace granular::slurm {

// Slurm sends SIGTERM this many seconds before the time limit (#SBATCH --signal=B:TERM@60):
// time for the worker to checkpoint and release its run.
inline constexpr int kTermLeadSeconds = 60;

struct WorkerArray {
  std::string granular_binary;  // absolute path of the granular executable on the nodes
  std::string server_url;       // e.g. http://login1:8080
  std::string token;            // the server's bearer token
  int workers = 1;              // array tasks, >= 1
  int jobs = 1;                 // runs each worker simulates at once = cores it asks for, >= 1
  std::string time_limit;       // "HH:MM:SS", or empty for the partition's default
  std::string partition;        // empty: the cluster's default partition
  std::string log_directory;    // absolute; one log per task, granular-worker-<job>_<task>.out
  std::optional<double> checkpoint_seconds;  // worker --checkpoint-seconds (none: its default)
  std::optional<double> idle_exit_seconds;   // worker --idle-exit (none: workers wait for work)
};

// The script. Preconditions (checked by the command line): workers, jobs >= 1; partition,
// log_directory and time_limit hold no whitespace (they go on #SBATCH lines, which sbatch
// does not unquote).
std::string render_worker_script(const WorkerArray& array);

// `text` as one word for a POSIX shell: 'it'\''s' for "it's".
std::string shell_quote(std::string_view text);

// Seconds in "HH:MM:SS" (hours any number of digits, minutes and seconds below 60), or nullopt.
std::optional<long> parse_hh_mm_ss(std::string_view text);

}  // namespace granular::slurm
