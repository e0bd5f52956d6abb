// The local workers of `granular serve` behind the real HTTP API and store: what a user does on
// the dashboard (cancel) reaches a running run, and a running run shows its progress.
#include "server/local_workers.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "api_server.hpp"

namespace granular::server {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// One run that lasts far longer than the test (max_strain 500).
const char* kLongSweep = R"({"name": "long", "grid": {"S": [1000], "I": [0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.1, "min_strain": 0.2, "max_strain": 500, "rel_tol": 0}})";

class LocalWorkersTest : public testing::ApiTest {
 protected:
  void SetUp() override {
    start("", [this] {
      if (workers_) workers_->wake();
    });
    LocalWorkerOptions options;
    options.jobs = 1;
    options.idle_poll = 50ms;
    options.progress_interval = 100ms;
    // checkpoint_interval keeps serve's default (120 s): the test is over long before it.
    workers_ = std::make_unique<LocalWorkers>(*writer_, options);
    workers_->start();
  }
  void TearDown() override {
    workers_->stop();
    workers_.reset();
    shutdown();
  }

  json only_run() {
    json runs = get("/api/campaigns/long/runs");
    return runs.size() == 1 ? runs[0] : json::object();
  }

  // Polls the run until `done(run)` or the limit; returns the last answer.
  template <class Done>
  json wait_for_run(Done done, std::chrono::seconds limit = 30s) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    json run = only_run();
    while (!done(run) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(20ms);
      run = only_run();
    }
    return run;
  }

  // The run's strain, or -1 when the answer has none (no run yet, or a finished run's record).
  static double strain_of(const json& run) {
    return run.is_object() && run.contains("strain") && run["strain"].is_number() ? run["strain"].get<double>()
                                                                                    : -1.0;
  }

  std::unique_ptr<LocalWorkers> workers_;
};

TEST_F(LocalWorkersTest, CancellingACampaignLeavesNoRunRunning) {
  json created = post("/api/campaigns", kLongSweep, 201);
  json running = wait_for_run([](const json& run) { return run.value("status", "") == "running"; });
  ASSERT_EQ(running["status"], "running");
  post("/api/campaigns/" + created["id"].dump() + "/cancel", "{}", 200);
  json settled = wait_for_run([](const json& run) { return run.value("status", "") != "running"; }, 20s);
  EXPECT_EQ(settled["status"], "cancelled") << settled.dump();
  json campaign = get("/api/campaigns/long");
  EXPECT_EQ(campaign["status"], "cancelled");
  EXPECT_EQ(campaign["progress"]["running"], 0);
}

TEST_F(LocalWorkersTest, ARunningRunsStrainAndMuMoveBetweenCheckpoints) {
  post("/api/campaigns", kLongSweep, 201);
  // Past the transient (0.1) the run has samples, and an estimate of μ.
  json first = wait_for_run([](const json& run) {
    return run.value("status", "") == "running" && run["mu"].is_number() && strain_of(run) > 0.15;
  });
  ASSERT_TRUE(first["mu"].is_number()) << first.dump();
  EXPECT_TRUE(first["mu_err"].is_null() || std::isfinite(first["mu_err"].get<double>()));  // null: too few blocks yet
  EXPECT_GT(first["mu"].get<double>(), 0.05);  // a sheared frictional packing: μ ≈ 0.3–0.5
  EXPECT_LT(first["mu"].get<double>(), 1.0);
  const double strain = strain_of(first);
  json later = wait_for_run([&](const json& run) { return strain_of(run) > strain || run.value("status", "") != "running"; });
  EXPECT_EQ(later["status"], "running") << later.dump();
  EXPECT_GT(strain_of(later), strain) << later.dump();
  EXPECT_TRUE(get("/api/runs/" + later["run_id"].get<std::string>())["provenance"][0]["note"] == "started");
}

TEST_F(LocalWorkersTest, StopCheckpointsTheRunningRunAndGivesItBack) {
  post("/api/campaigns", kLongSweep, 201);
  json running = wait_for_run([](const json& run) { return run.value("status", "") == "running" && strain_of(run) > 0.15; });
  ASSERT_EQ(running["status"], "running") << running.dump();
  workers_->stop();  // what serve does on SIGTERM
  json released = only_run();
  EXPECT_EQ(released["status"], "pending") << released.dump();
  EXPECT_EQ(released["message"].get<std::string>().rfind("released by serve-", 0), 0u) << released.dump();
  const auto checkpoint =
      writer_->with([&](store::Store& s) { return s.load_checkpoint(released["run_id"].get<std::string>()); });
  ASSERT_TRUE(checkpoint);
  EXPECT_GE(checkpoint->strain, strain_of(running));  // taken at the stop, not an older one
}

}  // namespace
}  // namespace granular::server
