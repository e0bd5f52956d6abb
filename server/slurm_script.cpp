#include "server/slurm_script.hpp"

#include <cctype>
#include <sstream>

namespace granular::slurm {

std::string shell_quote(std::string_view text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::optional<long> parse_hh_mm_ss(std::string_view text) {
  auto first_colon = text.find(':');
  auto second_colon = first_colon == std::string_view::npos ? first_colon : text.find(':', first_colon + 1);
  if (second_colon == std::string_view::npos) return std::nullopt;
  std::string_view parts[3] = {text.substr(0, first_colon),
                               text.substr(first_colon + 1, second_colon - first_colon - 1),
                               text.substr(second_colon + 1)};
  long values[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    // Hours: 1 to 6 digits; minutes and seconds: exactly 2.
    bool length_ok = i == 0 ? !parts[i].empty() && parts[i].size() <= 6 : parts[i].size() == 2;
    if (!length_ok) return std::nullopt;
    for (char c : parts[i]) {
      if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
      values[i] = values[i] * 10 + (c - '0');
    }
  }
  if (values[1] >= 60 || values[2] >= 60) return std::nullopt;
  return values[0] * 3600 + values[1] * 60 + values[2];
}

std::string render_worker_script(const WorkerArray& array) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
       "# granular workers as a Slurm job array, written by `granular slurm submit`.\n"
       "#SBATCH --job-name=granular-worker\n"
    << "#SBATCH --array=0-" << array.workers - 1 << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << array.jobs << "\n";
  if (!array.time_limit.empty()) s << "#SBATCH --time=" << array.time_limit << "\n";
  if (!array.partition.empty()) s << "#SBATCH --partition=" << array.partition << "\n";
  s << "#SBATCH --output=" << array.log_directory << "/granular-worker-%A_%a.out\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --signal=B:TERM@" << kTermLeadSeconds << "\n"
    << "#\n"
       "# " << kTermLeadSeconds << " s before the time limit Slurm sends SIGTERM to this batch shell, which by\n"
       "# then is the worker (exec below): it checkpoints its run, hands the lease back and exits 0,\n"
       "# and the run continues from that checkpoint on the next worker that leases it.\n"
       "# --requeue: after a node failure or preemption Slurm starts the task again.\n"
       "# The token travels in the environment, never on a command line (visible in ps).\n"
    << "export GRANULAR_TOKEN=" << shell_quote(array.token) << "\n"
    << "exec " << shell_quote(array.granular_binary) << " worker --server " << shell_quote(array.server_url)
    << " --jobs " << array.jobs;
  if (array.checkpoint_seconds) s << " --checkpoint-seconds " << *array.checkpoint_seconds;
  if (array.idle_exit_seconds) s << " --idle-exit " << *array.idle_exit_seconds;
  s << "\n";
  return s.str();
}

}  // namespace granular::slurm
