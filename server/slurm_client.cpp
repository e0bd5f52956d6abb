#include "server/slurm_client.hpp"

#include <system_error>

#include "server/subprocess.hpp"

namespace granular::slurm {
namespace {

std::string joined(const std::vector<std::string>& items, const char* separator) {
  std::string text;
  for (const auto& item : items) text += (text.empty() ? "" : separator) + item;
  return text;
}

// What a failed client said, for an error message: its stderr, else how it ended.
std::string failure(const std::string& command, const process::Result& result) {
  std::string what = result.standard_error;
  while (!what.empty() && (what.back() == '\n' || what.back() == '\r')) what.pop_back();
  if (result.timed_out) what = "timed out" + (what.empty() ? "" : ": " + what);
  if (what.empty())
    what = result.signal ? "killed by signal " + std::to_string(result.signal)
                         : "exit code " + std::to_string(result.exit_code);
  return command + ": " + what;
}

process::Result run(const std::vector<std::string>& argv, const std::string& input,
                    std::chrono::milliseconds timeout) {
  return process::run(process::Request{argv, input, {}, timeout});
}

}  // namespace

SlurmClient::SlurmClient(ClientOptions options) : options_(std::move(options)) {}

std::string SlurmClient::submit(const std::string& script, const std::vector<std::string>& extra_arguments) {
  std::vector<std::string> argv = {options_.sbatch, "--parsable"};
  argv.insert(argv.end(), extra_arguments.begin(), extra_arguments.end());
  process::Result result;
  try {
    result = run(argv, script, options_.command_timeout);
  } catch (const std::system_error& e) {
    throw SlurmError(options_.sbatch + ": " + e.what() + " (is Slurm installed?)");
  }
  if (!result.ok()) throw SlurmError(failure(options_.sbatch, result));
  return parse_sbatch_job_id(result.standard_output);
}

PollResult SlurmClient::poll(const std::vector<std::string>& job_ids, Backoff::Clock::time_point now) {
  PollResult answer;
  if (job_ids.empty()) return answer;
  Backoff& backoff = options_.backoff;
  if (!backoff.ready(now)) {
    answer.outcome = PollResult::Outcome::deferred;
    answer.next_attempt = backoff.next_attempt();
    return answer;
  }
  // -t all: jobs that ended within MinJobAge are listed with their final state.
  std::vector<std::string> argv = {options_.squeue, "-h", "-t", "all", "-j", joined(job_ids, ","), "-o", "%i %T"};
  try {
    process::Result result = run(argv, "", options_.command_timeout);
    // When none of the ids is known any more, squeue fails with this instead of printing
    // nothing: every job has ended and been purged (MinJobAge).
    bool all_purged = result.exit_code == 1 &&
                      result.standard_error.find("Invalid job id specified") != std::string::npos;
    if (!result.ok() && !all_purged) throw SlurmError(failure(options_.squeue, result));
    answer.jobs = summarize(all_purged ? std::vector<QueueLine>{} : parse_squeue(result.standard_output), job_ids);
    backoff.succeeded();
    return answer;
  } catch (const std::exception& e) {  // SlurmError, or squeue missing (std::system_error)
    backoff.failed(now);
    answer.outcome = PollResult::Outcome::failed;
    answer.error = e.what();
    answer.next_attempt = backoff.next_attempt();
    return answer;
  }
}

void SlurmClient::cancel(const std::vector<std::string>& job_ids) {
  if (job_ids.empty()) return;
  std::vector<std::string> argv = {options_.scancel};
  argv.insert(argv.end(), job_ids.begin(), job_ids.end());
  process::Result result;
  try {
    result = run(argv, "", options_.command_timeout);
  } catch (const std::system_error& e) {
    throw SlurmError(options_.scancel + ": " + e.what() + " (is Slurm installed?)");
  }
  if (!result.ok()) throw SlurmError(failure(options_.scancel, result));
}

}  // namespace granular::slurm
