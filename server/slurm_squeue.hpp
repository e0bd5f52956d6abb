#pragma once
// Reading what Slurm's commands print: the job id of `sbatch --parsable` and the lines of
// `squeue -h -t all -j ID,ID,... -o '%i %T'`, summarised per submitted job id.
//
// squeue prints one line per running or finished array task ("123_4 RUNNING") and one line per
// group of pending tasks ("123_[5-9%2] PENDING", "123_[0,3,7-9] PENDING"); a plain job is
// "124 RUNNING". With -t all, ended jobs stay listed (COMPLETED, FAILED, CANCELLED, TIMEOUT, ...)
// for MinJobAge seconds, then vanish: Slurm's own history is short (and there is no sacct here),
// so the service keeps final states itself from what workers report.
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace granular::slurm {

class SlurmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "123\n" or "123;cluster\n" -> "123". Throws SlurmError (quoting the output) otherwise.
std::string parse_sbatch_job_id(std::string_view sbatch_output);

// One squeue line.
struct QueueLine {
  std::string job_id;  // the id sbatch printed: "123" for "123_4", "123_[5-9]" and "123"
  int tasks = 1;       // how many array tasks the line stands for ("123_[5-9%2]": 5)
  std::string state;   // %T, e.g. PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT
};

// Parses `squeue -h -o '%i %T'` output. Blank lines are skipped; any other line that is not
// "<id> <STATE>" throws SlurmError naming it.
std::vector<QueueLine> parse_squeue(std::string_view squeue_output);

// Still queued or running: the job may yet do work (PENDING, RUNNING, COMPLETING, REQUEUED, ...).
bool is_active_state(std::string_view state);

// Is a JobStatus::state() word final (squeue has nothing more to say about that job)? True for
// "gone", "ended" and Slurm's final states ("completed", "failed", "cancelled", "timeout",
// "node_fail", "out_of_memory", "preempted", ...); false for active ones and unknown words
// (e.g. the service's own "submitted").
bool is_final_state(std::string_view state_word);

// What squeue says about one submitted job (all its array tasks).
struct JobStatus {
  std::string job_id;
  std::map<std::string, int> tasks_by_state;  // "RUNNING" -> 2; empty: squeue no longer lists it

  bool listed() const { return !tasks_by_state.empty(); }
  bool active() const;  // some task is active (see is_active_state)
  // One word for the store and the campaign page: "running" if any task runs, else "pending"
  // (or another active state) if any waits, else the common final state in lower case
  // ("completed", "failed", "cancelled", "timeout", ...), "ended" if they differ, and "gone"
  // when squeue no longer lists the job.
  std::string state() const;
  // The task counts, e.g. "2 running, 3 pending"; "" when not listed.
  std::string detail() const;
};

// One JobStatus per id in job_ids, in that order; lines of other jobs are ignored.
std::vector<JobStatus> summarize(const std::vector<QueueLine>& lines,
                                 const std::vector<std::string>& job_ids);

}  // namespace granular::slurm
