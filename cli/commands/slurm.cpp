// `granular slurm submit`: starts N workers on a Slurm cluster as one job array, each pulling
// runs from a `granular serve` over HTTP. Prints the job id (or, with --dry-run, the script).
#include <httplib.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/slurm_client.hpp"
#include "server/slurm_script.hpp"

namespace granular::commands {
namespace {

using cli::UsageError;

constexpr const char* kUsage = "granular slurm submit --server URL --token T --workers N [--time HH:MM:SS] "
                               "[--partition P] [--jobs J] [--logs DIR] [--checkpoint-seconds S] "
                               "[--idle-exit S] [--dry-run]";

bool has_space(const std::string& text) {
  for (char c : text)
    if (std::isspace(static_cast<unsigned char>(c))) return true;
  return false;
}

int bounded_integer(const cli::Args& args, const std::string& name, long minimum, long maximum) {
  long value = args.integer(name);
  if (value < minimum) throw UsageError("--" + name + " " + args.text(name) + ": must be >= " + std::to_string(minimum));
  if (value > maximum) throw UsageError("--" + name + " " + args.text(name) + ": must be <= " + std::to_string(maximum));
  return static_cast<int>(value);
}

// A value that goes on an #SBATCH line as it is: one word.
std::string sbatch_word(const cli::Args& args, const std::string& name) {
  std::string value = args.text(name);
  if (has_space(value)) throw UsageError("--" + name + " '" + value + "': must not contain spaces");
  if (!value.empty() && value[0] == '-') throw UsageError("--" + name + " " + value + ": must not start with '-'");
  return value;
}

slurm::WorkerArray worker_array_from(const cli::Args& args) {
  slurm::WorkerArray array;
  array.server_url = args.text("server");
  if (array.server_url.empty()) throw UsageError("--server: required (the URL of a granular serve)");
  if ((array.server_url.rfind("http://", 0) != 0 && array.server_url.rfind("https://", 0) != 0) ||
      has_space(array.server_url))
    throw UsageError("--server " + array.server_url + ": must be an http:// or https:// URL");

  // The token may come from the environment, so it need not appear in this command's `ps` line.
  array.token = args.text("token");
  if (array.token.empty())
    if (const char* from_environment = std::getenv("GRANULAR_TOKEN")) array.token = from_environment;
  if (array.token.empty()) throw UsageError("--token: required (or set GRANULAR_TOKEN)");

  if (!args.given("workers")) throw UsageError("--workers: required");
  array.workers = bounded_integer(args, "workers", 1, 1000000);
  array.jobs = bounded_integer(args, "jobs", 1, 4096);

  array.time_limit = args.text("time");
  if (!array.time_limit.empty()) {
    auto seconds = slurm::parse_hh_mm_ss(array.time_limit);
    if (!seconds) throw UsageError("--time " + array.time_limit + ": not HH:MM:SS");
    if (*seconds <= slurm::kTermLeadSeconds)
      throw UsageError("--time " + array.time_limit + ": must be longer than " +
                       std::to_string(slurm::kTermLeadSeconds) +
                       " s (workers get SIGTERM that long before the limit)");
  }
  array.partition = sbatch_word(args, "partition");
  std::string logs = sbatch_word(args, "logs");
  if (logs.empty()) throw UsageError("--logs: must not be empty");
  array.log_directory = std::filesystem::absolute(logs).lexically_normal().string();
  if (array.log_directory.size() > 1 && array.log_directory.back() == '/') array.log_directory.pop_back();

  if (args.given("checkpoint-seconds")) array.checkpoint_seconds = args.positive("checkpoint-seconds");
  if (args.given("idle-exit")) array.idle_exit_seconds = args.non_negative("idle-exit");

  // The nodes run this very executable: clusters share the file system the binary lives on.
  array.granular_binary = std::filesystem::read_symlink("/proc/self/exe").string();
  return array;
}

// Tells the server about the job (POST /api/slurm/jobs) so that it polls it and the campaign
// page lists it. Best effort: the workers run whether or not the server heard of them.
void record_on_server(const slurm::WorkerArray& array, const std::string& job_id) {
  httplib::Client client(array.server_url);
  client.set_bearer_token_auth(array.token);
  client.set_connection_timeout(5);
  client.set_read_timeout(10);
  std::string detail = "submitted by granular slurm submit";
  if (!array.partition.empty()) detail += ", partition " + array.partition;
  if (!array.time_limit.empty()) detail += ", time " + array.time_limit;
  nlohmann::json body = {{"job_id", job_id}, {"workers", array.workers}, {"detail", detail}};
  auto result = client.Post("/api/slurm/jobs", body.dump(), "application/json");
  if (!result)
    std::cerr << "granular slurm: warning: the server at " << array.server_url << " did not answer ("
              << httplib::to_string(result.error()) << "); it will not list job " << job_id << "\n";
  else if (result->status != 201)
    std::cerr << "granular slurm: warning: the server refused to record job " << job_id << ": HTTP "
              << result->status << " " << result->body << "\n";
}

int submit(int argc, char** argv) {
  cli::Args args(kUsage,
                 "Submits N granular workers to Slurm as one job array. Each worker pulls runs from the\n"
                 "server, heartbeats checkpoints and uploads results. 60 s before --time runs out Slurm\n"
                 "sends SIGTERM: the worker checkpoints, hands its run back and exits 0; another worker\n"
                 "continues the run from that checkpoint. Prints the Slurm job id (scancel ID stops all).\n"
                 "The token reaches the workers as the environment variable GRANULAR_TOKEN.");
  args.option("server", "", "URL of the granular serve the workers pull from (http://HOST:PORT)")
      .option("token", "", "the server's token (default: the GRANULAR_TOKEN environment variable)")
      .option("workers", "", "number of workers (array tasks), >= 1")
      .option("jobs", "1", "runs each worker simulates at once (= CPUs it asks Slurm for)")
      .option("time", "", "time limit per worker, HH:MM:SS (default: the partition's)")
      .option("partition", "", "Slurm partition (default: the cluster's default)")
      .option("logs", "slurm-logs", "directory for the workers' logs (created)")
      .option("checkpoint-seconds", "", "the workers' --checkpoint-seconds (default: theirs, 120)")
      .option("idle-exit", "", "the workers' --idle-exit: end a worker after this many idle seconds")
      .flag("dry-run", "print the sbatch script instead of submitting it");
  if (!args.parse(argc, argv)) return 0;
  slurm::WorkerArray array = worker_array_from(args);
  std::string script = slurm::render_worker_script(array);
  if (args.is_set("dry-run")) {
    std::cout << script;
    return 0;
  }
  // Slurm does not create the output directory; a task whose log cannot be opened fails.
  std::filesystem::create_directories(array.log_directory);
  slurm::SlurmClient client;
  std::string job_id = client.submit(script);
  std::cerr << "granular slurm: submitted " << array.workers << " worker" << (array.workers == 1 ? "" : "s")
            << " as job " << job_id << "; logs in " << array.log_directory << "; stop with scancel "
            << job_id << "\n";
  record_on_server(array, job_id);
  std::cout << job_id << "\n";
  return 0;
}

}  // namespace

int slurm(int argc, char** argv) {
  std::string sub = argc > 0 ? argv[0] : "";
  if (sub == "submit") return submit(argc - 1, argv + 1);
  if (sub == "--help" || sub == "-h") {
    std::cout << "usage: " << kUsage << "\n\ncommands:\n  submit    submit workers to Slurm as a job array "
                                        "(granular slurm submit --help)\n";
    return 0;
  }
  throw UsageError(sub.empty() ? "missing command: submit; see --help"
                               : sub + ": unknown command (did you mean submit?); see --help");
}

}  // namespace granular::commands
