// `granular serve`: the HTTP API and dashboard, local workers, and the Slurm job poller, all on
// one SQLite file of which this process is the only writer.
#include <httplib.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "cli/progress_log.hpp"
#include "server/campaign_refinement.hpp"
#include "server/http/api.hpp"
#include "server/listen_socket.hpp"
#include "server/local_workers.hpp"
#include "server/slurm_poller.hpp"
#include "server/web_root.hpp"
#include "store/runner_lock.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/sweep_file.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::commands {
namespace {

bool is_loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

int serve(int argc, char** argv) {
  cli::Args args("granular serve [--db granular.db] [--host 127.0.0.1] [--port 8080] [--jobs N] [--token T] [--sweep FILE]\n"
                 "                      [--web DIR] [--checkpoint-seconds S] [--lease-seconds S]",
                 "Serves the HTTP API (docs/design.md §3) and the dashboard, runs campaigns with local workers, hands\n"
                 "runs to remote workers (granular worker), and resumes unfinished campaigns on start.\n"
                 "SIGINT/SIGTERM: running runs are checkpointed, then the server exits 0.");
  unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  args.option("db", "granular.db", "SQLite file (created if missing)")
      .option("host", "127.0.0.1", "address to bind; any non-loopback address requires --token")
      .option("port", "8080", "TCP port")
      .option("jobs", std::to_string(cores), "local workers (one run each); 0: only remote workers")
      .option("token", "", "bearer token required on every /api/ route but /api/health (or env GRANULAR_TOKEN)")
      .option("sweep", "", "a sweep file to submit at start (resumed if already there), e.g. sweeps/examples/demo.json")
      .option("web", server::default_web_root(), "the dashboard's folder")
      .option("checkpoint-seconds", "120", "wall seconds between checkpoints of a running run")
      .option("lease-seconds", "180", "a remote worker's lease expires unless renewed within this");
  if (!args.parse(argc, argv)) return 0;

  std::string host = args.text("host");
  std::int64_t port = args.integer("port");
  if (port < 1 || port > 65535) throw cli::UsageError("--port " + args.text("port") + ": must be in 1..65535");
  std::int64_t jobs = args.integer("jobs");
  if (jobs < 0) throw cli::UsageError("--jobs " + args.text("jobs") + ": must be >= 0");
  std::string token = args.text("token");
  if (token.empty())
    if (const char* env = std::getenv("GRANULAR_TOKEN")) token = env;
  if (!is_loopback(host) && token.empty())
    throw cli::UsageError("--host " + host + ": binding a non-loopback address requires --token");
  double checkpoint_seconds = args.positive("checkpoint-seconds");
  double lease_seconds = args.positive("lease-seconds");
  // Before anything starts: a wrong --web is a typo, not a missing plotting library.
  const std::string web = args.text("web");
  if (std::error_code error; !std::filesystem::is_directory(web, error))
    throw cli::UsageError("--web " + web + ": no such directory (the dashboard's folder, with index.html)");
  if (std::error_code error; !std::filesystem::exists(std::filesystem::path(web) / "index.html", error))
    throw cli::UsageError("--web " + web + ": has no index.html, so it is not the dashboard's folder");

  // Signals are taken by one thread (sigwait), so no handler runs inside SQLite or httplib.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  // The port first: a serve that cannot have it touches no database.
  httplib::Server http;
  const server::ListenSocket listen_socket(http);
  if (!http.bind_to_port(host, static_cast<int>(port))) {
    std::cerr << "serve: " << server::ListenSocket::bind_failure(host, static_cast<int>(port)) << "\n";
    return 1;
  }
  if (!listen_socket.widen_backlog())
    std::cerr << "serve: cannot raise the listen backlog to " << server::kListenBacklog
              << ": a burst of connections may see resets\n";

  const store::RunnerLock runner_lock = store::RunnerLock::acquire(args.text("db"), "granular serve");
  store::StoreOptions store_options;
  store_options.run_cost = sweeps::scheduling_cost;  // the claim order's cost policy
  store::SharedStore writer(store::Store::open(args.text("db"), store_options));
  int interrupted = writer.with([](store::Store& s) { return s.reset_interrupted_runs(); });
  if (interrupted > 0) std::cerr << "serve: resuming " << interrupted << " interrupted run(s) from their checkpoints\n";
  if (!args.text("sweep").empty()) {
    sweeps::SweepSpec spec = sweeps::load_sweep_file(args.text("sweep"));
    auto created = writer.with([&](store::Store& s) { return sweeps::submit_campaign(s, spec); });
    std::cerr << "serve: campaign " << created.id << " '" << spec.name << "' "
              << (created.resumed ? "resumed" : "created") << ", " << created.runs << " runs";
    if (created.budget_changed)
      std::cerr << "; " << sweeps::describe(*created.budget_changed);
    std::cerr << "\n";
  }

  LocalWorkerOptions worker_options;
  worker_options.jobs = static_cast<int>(jobs);
  worker_options.checkpoint_interval = std::chrono::duration<double>(checkpoint_seconds);
  // Campaigns with a "refine" section get their next runs once their runs have all ended, found
  // by an idle local worker or a remote worker's lease.
  refinement::IdleRefinement refine_idle(writer);
  worker_options.when_idle = [&refine_idle] { return refine_idle(); };
  LocalWorkers workers(writer, worker_options);

  server::ApiOptions api_options;
  api_options.db_path = args.text("db");
  api_options.token = token;
  api_options.web_root = web;
  api_options.lease = std::chrono::seconds(static_cast<std::int64_t>(lease_seconds));
  api_options.when_idle = [&refine_idle] { return refine_idle(); };
  server::Api api(api_options, writer, [&workers] { workers.wake(); });
  api.mount(http);

  // A build made with cmake alone (no npm install) serves a dashboard without its plotting
  // library: the page says so too, but the operator reads this first.
  const std::string plotly = api_options.web_root + "/node_modules/plotly.js-dist-min/plotly.min.js";
  if (!std::filesystem::exists(plotly))
    std::cerr << "serve: the dashboard's plotting library is missing (" << plotly
              << "): its figures stay empty until you run `npm install` in " << api_options.web_root << "\n";

  SlurmPoller slurm_poller(writer);
  // Not at a terminal (a log file): finished runs and campaign summaries go to the log.
  ProgressLogOptions log_options;
  if (const char* poll = std::getenv("GRANULAR_PROGRESS_LOG_MS")) {  // tests: see it sooner
    log_options.poll = std::chrono::milliseconds(std::max(100L, std::atol(poll)));
    log_options.summary = 3 * log_options.poll;
  }
  ProgressLog progress_log(args.text("db"), log_options);
  const bool log_progress = isatty(STDERR_FILENO) != 1;
  if (log_progress) progress_log.start();
  workers.start();
  slurm_poller.start();
  std::thread http_thread([&http] { http.listen_after_bind(); });
  std::cerr << "serve: dashboard and API on http://" << host << ":" << port << "/ with " << jobs
            << " local worker(s)" << (token.empty() ? "" : ", token required") << "\n";

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  std::cerr << "serve: " << (signal_number == SIGINT ? "SIGINT" : "SIGTERM")
            << ": checkpointing running runs and stopping\n";
  slurm_poller.stop();
  progress_log.stop();
  workers.stop();
  http.stop();
  http_thread.join();
  std::cerr << "serve: stopped cleanly\n";
  return 0;
}

}  // namespace granular::commands
