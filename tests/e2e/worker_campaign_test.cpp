// `granular worker` end to end: real binaries, a real token-protected `granular serve --jobs 0`,
// real SQLite. Remote workers finish every run exactly once with statistics bit-identical to a
// local `granular run`, also when a worker is killed, stopped, or the server restarts under them.
#include "tests/e2e/worker_harness.hpp"

namespace {

using namespace worker_harness;
using granular::store::RunState;

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Stops the server and compares what the workers delivered with the local reference.
void expect_campaign_matches_reference(const Workspace& w, Server& server) {
  EXPECT_EQ(server.stop(), 0) << slurp(w.path("serve.err"));
  json rows = exported(w, server.db());
  expect_every_run_finished_once(rows);
  // Bit-identical: doubles are exported in their shortest round-trip form.
  EXPECT_EQ(rows.dump(), reference_statistics().dump());
}

TEST(WorkerAuth, WrongTokenIsRefusedWithExitTwoAndAClearMessage) {
  Workspace w;
  Server server(w, 30);
  pid_t worker = spawn({"worker", "--server", server.url(), "--token", "not-the-token", "--jobs", "2"},
                       w.path("worker.out"), w.path("worker.err"));
  auto rc = wait_at_most(worker, std::chrono::seconds(20));
  ASSERT_TRUE(rc.has_value()) << "a worker with a wrong token kept retrying";
  EXPECT_EQ(*rc, 2);
  EXPECT_NE(slurp(w.path("worker.err")).find("401 from server: wrong or missing token"), std::string::npos)
      << slurp(w.path("worker.err"));
  // It leased nothing.
  json campaign = server.get("/api/campaigns/1");
  EXPECT_EQ(campaign["progress"]["pending"], kRuns) << campaign.dump();
}

TEST(SlowWorkerCampaign, TwoWorkersFinishEveryRunExactlyOnceBitIdenticalToALocalRun) {
  Workspace w;
  reference_statistics();
  Server server(w, 30);
  pid_t first = start_worker(w, server, "first", {"--idle-exit", "3"});
  pid_t second = start_worker(w, server, "second", {"--idle-exit", "3"});
  auto first_rc = wait_at_most(first, std::chrono::seconds(240));
  auto second_rc = wait_at_most(second, std::chrono::seconds(240));
  ASSERT_EQ(first_rc, 0) << slurp(w.path("first.err"));
  ASSERT_EQ(second_rc, 0) << slurp(w.path("second.err"));
  std::string logs = slurp(w.path("first.err")) + slurp(w.path("second.err"));
  // Both took part, each run was leased once and its result accepted once.
  EXPECT_GE(count(slurp(w.path("first.err")), "leased run"), 1);
  EXPECT_GE(count(slurp(w.path("second.err")), "leased run"), 1);
  EXPECT_EQ(count(logs, "leased run"), kRuns) << logs;
  EXPECT_EQ(count(logs, ": stored"), kRuns) << logs;
  // A line per finished run (id, point, status, μ ± err, strain, time) and a closing summary
  // each, for a log file (issue 21, item 17).
  EXPECT_EQ(count(logs, " mu_p="), kRuns) << logs;
  EXPECT_EQ(count(logs, "run(s) finished here"), 2) << logs;
  json campaign = server.get("/api/campaigns/1");
  EXPECT_EQ(campaign["progress"]["converged"].get<int>() + campaign["progress"]["unconverged"].get<int>(), kRuns);
  for (const auto& run : server.get("/api/campaigns/1/runs")) {
    EXPECT_EQ(run["attempts"], 1) << run.dump();
    // The worker's thread CPU time reached the store with its checkpoints and result.
    EXPECT_TRUE(run["cpu_seconds"].is_number() && run["cpu_seconds"].get<double>() > 0)
        << run.dump();
  }
  expect_campaign_matches_reference(w, server);
}

TEST(SlowWorkerCampaign, KilledWorkersRunContinuesOnAnotherAfterTheLeaseExpires) {
  Workspace w;
  reference_statistics();
  Server server(w, 2);
  pid_t doomed = start_worker(w, server, "doomed");
  auto run_id = wait_for_checkpointed_run(server.db(), std::chrono::seconds(60));
  ASSERT_TRUE(run_id) << slurp(w.path("doomed.err"));
  kill(doomed, SIGKILL);
  ASSERT_EQ(wait_for(doomed), 128 + SIGKILL);
  double strain_at_kill = run_record(server.db(), *run_id).strain;

  pid_t survivor = start_worker(w, server, "survivor", {"--idle-exit", "4"});
  ASSERT_EQ(wait_at_most(survivor, std::chrono::seconds(240)), 0) << slurp(w.path("survivor.err"));
  std::string log = slurp(w.path("survivor.err"));
  // The lease of the dead worker expired and the run went on from its checkpoint.
  EXPECT_NE(log.find("leased run " + *run_id + " (attempt 2"), std::string::npos) << log;
  EXPECT_NE(log.find("run " + *run_id + " continued from its checkpoint"), std::string::npos) << log;
  EXPECT_EQ(run_record(server.db(), *run_id).attempts, 2);
  EXPECT_GT(strain_at_kill, 0.2);
  expect_campaign_matches_reference(w, server);
}

TEST(SlowWorkerCampaign, WorkersWaitForARestartedServerAndCarryOn) {
  Workspace w;
  reference_statistics();
  Server server(w, 20);
  pid_t first = start_worker(w, server, "first", {"--idle-exit", "6"});
  pid_t second = start_worker(w, server, "second", {"--idle-exit", "6"});
  ASSERT_TRUE(wait_for_checkpointed_run(server.db(), std::chrono::seconds(60)));
  server.kill_hard();
  // Down long enough for heartbeats, checkpoints and perhaps results to fail.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  server.start();
  ASSERT_EQ(wait_at_most(first, std::chrono::seconds(240)), 0) << slurp(w.path("first.err"));
  ASSERT_EQ(wait_at_most(second, std::chrono::seconds(240)), 0) << slurp(w.path("second.err"));
  std::string logs = slurp(w.path("first.err")) + slurp(w.path("second.err"));
  EXPECT_NE(logs.find("cannot reach the server"), std::string::npos) << logs;
  EXPECT_NE(logs.find("server answers again"), std::string::npos) << logs;
  // The restart cost no lease (shorter than the lease): every run was leased once.
  for (const auto& run : server.get("/api/campaigns/1/runs")) {
    EXPECT_EQ(run["attempts"], 1) << run.dump();
    // The worker's thread CPU time reached the store with its checkpoints and result.
    EXPECT_TRUE(run["cpu_seconds"].is_number() && run["cpu_seconds"].get<double>() > 0)
        << run.dump();
  }
  expect_campaign_matches_reference(w, server);
}

TEST(SlowWorkerCampaign, SigtermCheckpointsReleasesAndTheRunContinuesElsewhere) {
  Workspace w;
  reference_statistics();
  Server server(w, 30);
  pid_t stopped = start_worker(w, server, "stopped");
  auto run_id = wait_for_checkpointed_run(server.db(), std::chrono::seconds(60));
  ASSERT_TRUE(run_id) << slurp(w.path("stopped.err"));
  kill(stopped, SIGTERM);
  ASSERT_EQ(wait_at_most(stopped, std::chrono::seconds(30)), 0) << slurp(w.path("stopped.err"));
  EXPECT_NE(slurp(w.path("stopped.err")).find("release of run " + *run_id + ": stored"), std::string::npos)
      << slurp(w.path("stopped.err"));
  {
    // Handed back at once (no waiting for the 30 s lease), with the checkpoint taken at SIGTERM.
    auto run = run_record(server.db(), *run_id);
    EXPECT_EQ(run.state, RunState::pending);
    auto store = granular::store::Store::open_read_only(server.db());
    auto checkpoint = store.load_checkpoint(*run_id);
    ASSERT_TRUE(checkpoint);
    EXPECT_GT(checkpoint->strain, 0.2);
  }
  pid_t successor = start_worker(w, server, "successor", {"--idle-exit", "3"});
  ASSERT_EQ(wait_at_most(successor, std::chrono::seconds(240)), 0) << slurp(w.path("successor.err"));
  EXPECT_NE(slurp(w.path("successor.err")).find("run " + *run_id + " continued from its checkpoint"), std::string::npos)
      << slurp(w.path("successor.err"));
  expect_campaign_matches_reference(w, server);
}

// One run far longer than the test (max_strain 500), on a remote worker: the dashboard sees its
// strain and μ move and the worker's provenance; cancelling the campaign gives it back as
// cancelled at the next heartbeat, so no run is left `running`. A fixed transient
// (max_transient_strain 0): with the steady-state tests this 150-grain cell (a 2-d bulk) may
// never pass the φ drift test and end at strain 25 within seconds (engine 8, seed 5), before
// the test cancels it.
TEST(SlowWorkerCampaign, CancellingACampaignLeavesNoRunRunningOnARemoteWorker) {
  Workspace w;
  std::ofstream(w.sweep()) << R"({"name": "worker-test", "grid": {"S": [1000], "I": [0.1], "mu_p": [0.4]},
    "system": {"grains": 150, "height": 12, "seed": 5},
    "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.2, "max_strain": 500,
                    "rel_tol": 0}})";
  Server server(w, 30);
  pid_t worker = start_worker(w, server, "worker");
  // Live progress: two heartbeats (every 2 s) with μ, the strain moving between them.
  auto running_with_mu = [&](double past_strain) -> json {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      json runs = server.get("/api/campaigns/1/runs");
      if (runs.size() == 1 && runs[0]["status"] == "running" && runs[0]["mu"].is_number() &&
          runs[0]["strain"].get<double>() > past_strain)
        return runs[0];
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return json();
  };
  json first = running_with_mu(0);
  ASSERT_TRUE(first.is_object()) << slurp(w.path("worker.err"));
  EXPECT_GT(first["mu"].get<double>(), 0.05);  // a sheared frictional packing: μ ≈ 0.3–0.5
  EXPECT_LT(first["mu"].get<double>(), 1.0);
  json later = running_with_mu(first["strain"].get<double>());
  ASSERT_TRUE(later.is_object()) << slurp(w.path("worker.err"));
  const std::string run_id = later["run_id"].get<std::string>();
  // The provenance is the worker's own record of where it computes the run.
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  json provenance = server.get("/api/runs/" + run_id)["provenance"];
  ASSERT_EQ(provenance.size(), 1u) << provenance.dump();
  EXPECT_EQ(provenance[0]["note"], "started");
  EXPECT_EQ(provenance[0]["host"], host);

  server.post("/api/campaigns/1/cancel", "{}");
  json settled;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    settled = server.get("/api/campaigns/1/runs")[0];
  } while (settled["status"] == "running" && std::chrono::steady_clock::now() < deadline);
  EXPECT_EQ(settled["status"], "cancelled") << settled.dump();
  EXPECT_EQ(server.get("/api/campaigns/1")["progress"]["running"], 0);
  {
    // Given back with a checkpoint, should the campaign be resumed.
    auto store = granular::store::Store::open_read_only(server.db());
    auto checkpoint = store.load_checkpoint(run_id);
    ASSERT_TRUE(checkpoint);
    EXPECT_GT(checkpoint->strain, 0);
  }
  kill(worker, SIGTERM);
  ASSERT_EQ(wait_at_most(worker, std::chrono::seconds(30)), 0) << slurp(w.path("worker.err"));
  const std::string log = slurp(w.path("worker.err"));
  EXPECT_NE(log.find("no longer ours: abandoning it"), std::string::npos) << log;
  EXPECT_NE(log.find("release of run " + run_id + ": stored"), std::string::npos) << log;
}

}  // namespace
