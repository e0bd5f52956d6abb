// `granular worker`: pulls runs from a `granular serve` over HTTP and computes them. N threads
// each lease a run (with its latest checkpoint) and take it through the same lifecycle as a
// local run (provenance, checkpoints, live progress, settled on every outcome), in a loop. A server that goes away
// is waited for with back-off; a result is kept in memory until the server has taken it.
// SIGTERM/SIGINT: running runs are checkpointed and handed back, then exit 0.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/remote_sink.hpp"
#include "server/work_client.hpp"
#include "sweeps/run_lifecycle.hpp"

namespace granular::commands {
namespace {

using server::Reach;
using Clock = std::chrono::steady_clock;

struct WorkerSettings {
  std::string server_url, token, name;
  double checkpoint_seconds = 120;
  std::optional<double> idle_exit_seconds;
};

class Worker {
 public:
  explicit Worker(WorkerSettings settings) : settings_(std::move(settings)) {}

  void stop() { stopping_ = true; }
  bool stopping() const { return stopping_; }
  bool unauthorized() const { return unauthorized_; }
  // What this worker did so far, for a log (its campaigns' totals and ETA are the server's:
  // `granular serve` logs them, the dashboard shows them).
  std::string summary() {
    std::lock_guard<std::mutex> lock(log_mutex_);
    char line[240];
    std::snprintf(line, sizeof line,
                  "%d run(s) finished here (%d converged, %d failed), %d running; core-hours %.3g "
                  "spent (CPU time;"
                  " %.3g h of wall time in its slots)",
                  finished_, converged_, failed_, running_.load(), cpu_seconds_ / 3600,
                  core_seconds_ / 3600);
    return line;
  }
  // Why an --idle-exit happened with the server unreachable ("" if it answered): a worker that
  // never heard "nothing to do" must not exit as if it had (issue 21, item 18).
  std::string unreachable() {
    std::lock_guard<std::mutex> lock(log_mutex_);
    return unreachable_;
  }

  // One thread's loop; `slot` names it in the logs and on the server.
  void run_slot(int slot) {
    std::string name = settings_.name + "/" + std::to_string(slot);
    server::WorkClient client(settings_.server_url, settings_.token, name);
    try {
      while (!stopping_) {
        auto lease = next_lease(client, name);
        if (!lease) break;
        work_on(client, *lease, name);
      }
    } catch (const server::UnauthorizedError& e) {
      log(name, e.what());
      unauthorized_ = true;
      stopping_ = true;
    }
  }

 private:
  void log(const std::string& who, const std::string& message) {
    std::lock_guard<std::mutex> lock(log_mutex_);
    std::time_t now = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%H:%M:%S", std::gmtime(&now));
    std::cerr << stamp << " worker " << who << ": " << message << std::endl;
  }

  // The next run, or none when stopping or idle for longer than --idle-exit.
  std::optional<server::WorkLease> next_lease(server::WorkClient& client, const std::string& name) {
    Backoff backoff(std::chrono::milliseconds(500), std::chrono::seconds(30));
    Clock::time_point idle_since = Clock::now();
    bool reported_unreachable = false;
    std::string last_error;
    while (!stopping_) {
      if (backoff.ready(Clock::now())) {
        auto reply = client.lease();
        if (reply.reach == Reach::answered && reply.value) {
          if (reported_unreachable) log(name, "server answers again");
          return reply.value;
        }
        if (reply.reach == Reach::answered) {
          backoff.succeeded();
          if (reported_unreachable) log(name, "server answers again");
          reported_unreachable = false;
        } else {
          last_error = reply.error;
          if (!reported_unreachable || reply.reach == Reach::refused)
            log(name, reply.error + "; retrying with back-off");
          reported_unreachable = true;
          backoff.failed(Clock::now());
        }
      }
      double idle = std::chrono::duration<double>(Clock::now() - idle_since).count();
      if (settings_.idle_exit_seconds && idle >= *settings_.idle_exit_seconds) {
        if (reported_unreachable) {
          log(name, "server unreachable for " + std::to_string(static_cast<int>(idle)) + " s: exiting (--idle-exit)");
          std::lock_guard<std::mutex> lock(log_mutex_);
          unreachable_ = last_error;
          return std::nullopt;
        }
        log(name, "nothing to lease for " + std::to_string(static_cast<int>(idle)) + " s: exiting (--idle-exit)");
        return std::nullopt;
      }
      // Nothing ready: ask again soon (the poll interval stays short so new work starts quickly).
      std::this_thread::sleep_for(std::chrono::milliseconds(backoff.consecutive_failures() ? 50 : 500));
    }
    return std::nullopt;
  }

  void work_on(server::WorkClient& client, const server::WorkLease& lease, const std::string& name) {
    log(name, "leased run " + lease.run_id + " (attempt " + std::to_string(lease.attempts) + ", lease " +
                  std::to_string(lease.lease_length.count()) + " s)");
    Backoff backoff(std::chrono::milliseconds(500), std::chrono::seconds(30));
    std::optional<store::Checkpoint> checkpoint;
    if (lease.has_checkpoint) {
      auto reply = server::call_until_reached([&] { return client.checkpoint_of(lease.run_id); }, backoff,
                                              [&] { return !stopping_.load(); });
      if (reply.reach != Reach::answered) {
        // Stopping before the checkpoint came: hand the run back (if the server listens).
        client.release(lease);
        return;
      }
      checkpoint = std::move(reply.value);
    }

    // The run's lifecycle is a local run's (sweeps/run_lifecycle.hpp), held over HTTP: SIGTERM
    // is its stop flag, and the sink settles it with the server on every outcome.
    const bool resumes = checkpoint.has_value();
    server::RemoteSink sink(client, lease, stopping_, [this, name](const std::string& m) { log(name, m); });
    sweeps::LifecycleOptions lifecycle;
    lifecycle.checkpoint_interval = std::chrono::duration<double>(settings_.checkpoint_seconds);
    lifecycle.live_progress_interval = sink.report_interval(lifecycle.live_progress_interval);
    ++running_;
    const auto started = Clock::now();
    sweeps::execute_claimed_run(lease.parameters, std::move(checkpoint), sink, stopping_, lifecycle);
    --running_;
    {
      std::lock_guard<std::mutex> lock(log_mutex_);
      core_seconds_ += std::chrono::duration<double>(Clock::now() - started).count();
      cpu_seconds_ += sink.cpu_seconds();
      if (auto outcome = sink.outcome()) {
        ++finished_;
        if (*outcome == store::RunState::converged) ++converged_;
        if (*outcome == store::RunState::failed || *outcome == store::RunState::unstable) ++failed_;
      }
    }
    if (resumes && !sink.checkpoint_refused()) log(name, "run " + lease.run_id + " continued from its checkpoint");
  }

  WorkerSettings settings_;
  std::atomic<int> running_ = 0;
  int finished_ = 0, converged_ = 0, failed_ = 0;  // guarded by log_mutex_
  double core_seconds_ = 0;                        // of finished or handed-back runs; guarded by log_mutex_
  double cpu_seconds_ = 0;                         // their simulations' thread CPU time; the same
  std::atomic<bool> stopping_ = false;
  std::atomic<bool> unauthorized_ = false;
  std::mutex log_mutex_;
  std::string unreachable_;  // guarded by log_mutex_
};

std::string worker_name() {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  // append(), not operator+ chains: GCC 12 -O3 warns falsely about those (PR 105651).
  std::string name = host;
  name.append(":").append(std::to_string(getpid()));
  if (const char* job = std::getenv("SLURM_JOB_ID")) {
    name.append(":slurm-").append(job);
    if (const char* array_job = std::getenv("SLURM_ARRAY_JOB_ID"))
      if (const char* task = std::getenv("SLURM_ARRAY_TASK_ID"))
        name.append("(").append(array_job).append("_").append(task).append(")");
  }
  return name;
}

}  // namespace

int worker(int argc, char** argv) {
  cli::Args args("granular worker --server URL [--token T] [--jobs N] [--checkpoint-seconds S] [--idle-exit SECONDS]",
                 "Pulls runs from a granular serve over HTTP and computes them, N at a time: leases a run\n"
                 "with its latest checkpoint, checkpoints to the server (renewing the lease, with heartbeats\n"
                 "in between), uploads the finished state, and asks for the next. If the server goes away it\n"
                 "keeps computing and retries with back-off. SIGINT/SIGTERM: checkpoints running runs, hands\n"
                 "them back to the server (another worker continues them) and exits 0. Exit 2 on a wrong token,\n"
                 "1 if --idle-exit ran out with the server unreachable (it never said there is nothing to do).");
  unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  args.option("server", "", "URL of the granular serve (http://HOST:PORT)")
      .option("token", "", "the server's token (or env GRANULAR_TOKEN)")
      .option("jobs", std::to_string(cores), "runs computed at once (one thread each)")
      .option("checkpoint-seconds", "120", "wall seconds between checkpoints sent to the server")
      .option("idle-exit", "", "exit 0 after this many seconds with nothing to lease (default: never); "
                                 "exit 1 if the server was unreachable all that time");
  if (!args.parse(argc, argv)) return 0;

  WorkerSettings settings;
  settings.server_url = args.text("server");
  if (settings.server_url.empty()) throw cli::UsageError("--server: required (the URL of a granular serve)");
  if (settings.server_url.rfind("http://", 0) != 0 && settings.server_url.rfind("https://", 0) != 0)
    throw cli::UsageError("--server " + settings.server_url + ": must be an http:// or https:// URL");
  while (settings.server_url.size() > 8 && settings.server_url.back() == '/') settings.server_url.pop_back();
  settings.token = args.text("token");
  if (settings.token.empty())
    if (const char* env = std::getenv("GRANULAR_TOKEN")) settings.token = env;
  std::int64_t jobs = args.integer("jobs");
  if (jobs < 1) throw cli::UsageError("--jobs " + args.text("jobs") + ": must be >= 1");
  settings.checkpoint_seconds = args.positive("checkpoint-seconds");
  if (args.given("idle-exit")) settings.idle_exit_seconds = args.non_negative("idle-exit");
  settings.name = worker_name();

  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  Worker worker(settings);
  std::cerr << "worker " << settings.name << ": " << jobs << " slot(s) pulling from " << settings.server_url << "\n";
  std::atomic<int> slots_running = static_cast<int>(jobs);
  std::vector<std::thread> slots;
  for (int slot = 0; slot < jobs; ++slot)
    slots.emplace_back([&worker, &slots_running, slot] {
      worker.run_slot(slot);
      --slots_running;
    });

  // Signals are taken here (sigtimedwait), so the loop also notices the slots ending on their own
  // (--idle-exit, wrong token).
  timespec poll{0, 200'000'000};
  // Not at a terminal (a batch job's log): a summary every minute and at the end.
  const bool log_summaries = isatty(STDERR_FILENO) != 1;
  auto last_summary = Clock::now();
  while (slots_running > 0) {
    if (log_summaries && Clock::now() - last_summary > std::chrono::seconds(60)) {
      last_summary = Clock::now();
      std::cerr << "worker " << settings.name << ": " << worker.summary() << std::endl;
    }
    int signal_number = sigtimedwait(&stop_signals, nullptr, &poll);
    if (signal_number == SIGINT || signal_number == SIGTERM) {
      std::cerr << "worker " << settings.name << ": " << (signal_number == SIGINT ? "SIGINT" : "SIGTERM")
                << ": checkpointing and handing runs back\n";
      worker.stop();
      break;
    }
  }
  for (auto& slot : slots) slot.join();
  if (log_summaries) std::cerr << "worker " << settings.name << ": " << worker.summary() << std::endl;
  if (worker.unauthorized()) {
    std::cerr << "granular worker: 401 from server: wrong or missing token\n";
    return 2;
  }
  if (const std::string error = worker.unreachable(); !error.empty()) {
    const std::string prefix = "cannot reach the server: ";
    std::cerr << "granular worker: cannot reach server " << settings.server_url << ": "
              << (error.rfind(prefix, 0) == 0 ? error.substr(prefix.size()) : error)
              << " (--idle-exit: gave up; is `granular serve` running there?)\n";
    return 1;
  }
  std::cerr << "worker " << settings.name << ": stopped\n";
  return 0;
}

}  // namespace granular::commands
