#pragma once
// Talks to Slurm through its command-line clients (sbatch, squeue, scancel), which read
// SLURM_CONF from the environment. submit() hands a batch script to sbatch on stdin; poll()
// asks about many jobs with ONE squeue call and backs off exponentially while squeue fails (a
// slurmctld that restarts must not be hammered by the service); cancel() runs scancel.
// Not thread-safe: the service polls from one thread.
#include <chrono>
#include <string>
#include <vector>

#include "server/backoff.hpp"
#include "server/slurm_squeue.hpp"

namespace granular::slurm {

struct ClientOptions {
  std::string sbatch = "sbatch", squeue = "squeue", scancel = "scancel";  // looked up in PATH
  Backoff backoff{std::chrono::seconds(2), std::chrono::minutes(5)};
  std::chrono::milliseconds command_timeout{60000};  // a hung client is killed after this
};

struct PollResult {
  enum class Outcome {
    polled,    // jobs holds one status per asked id
    failed,    // squeue failed now: error says why; next_attempt is when poll() will try again
    deferred,  // still backing off from an earlier failure; squeue was not run
  };
  Outcome outcome = Outcome::polled;
  std::vector<JobStatus> jobs;
  std::string error;
  Backoff::Clock::time_point next_attempt{};
};

class SlurmClient {
 public:
  explicit SlurmClient(ClientOptions options = {});

  // `sbatch --parsable [extra_arguments...]` with the script on stdin; returns the job id.
  // Throws SlurmError with sbatch's message if it refuses.
  std::string submit(const std::string& script, const std::vector<std::string>& extra_arguments = {});

  // `squeue -h -t all -j ID,ID,... -o '%i %T'`. An empty id list is answered without squeue.
  PollResult poll(const std::vector<std::string>& job_ids,
                  Backoff::Clock::time_point now = Backoff::Clock::now());

  // `scancel ID...` (a whole array per id). Throws SlurmError if scancel fails.
  void cancel(const std::vector<std::string>& job_ids);

  const Backoff& backoff() const { return options_.backoff; }

 private:
  ClientOptions options_;
};

}  // namespace granular::slurm
