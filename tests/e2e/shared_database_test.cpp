// `granular run` and `granular serve` on one database file at once: the second one refuses,
// naming the first, and takes over none of its runs (each run is executed by one process).
#include <gtest/gtest.h>

#include <csignal>

#include "tests/e2e/stored_runs.hpp"
#include "tests/e2e/worker_harness.hpp"

namespace {

using namespace worker_harness;

TEST(SharedDatabase, RunNextToServeOnTheSameFileRefusesAndTakesNothing) {
  Workspace w;
  Server server(w, 60);  // --jobs 0: the campaign's runs stay pending
  const int rc = wait_for(spawn({"run", w.sweep(), "--db", server.db(), "--jobs", "1"}, w.path("run.out"), w.path("run.err")));
  EXPECT_EQ(rc, 1);
  const std::string error = slurp(w.path("run.err"));
  EXPECT_NE(error.find("is in use by granular serve (pid "), std::string::npos) << error;
  EXPECT_NE(error.find("granular worker --server"), std::string::npos) << error;
  auto store = granular::store::Store::open_read_only(server.db());
  EXPECT_EQ(e2e_store::runs_in_state(store, granular::store::RunState::pending).size(), std::size_t{kRuns});
  EXPECT_EQ(server.get("/api/campaigns/worker-test")["progress"]["pending"], kRuns);
}

// The refused serve must reset nothing: the run `run` holds is still running under its lease
// and the others were never claimed. Then SIGTERM ends `run` cleanly (it checkpoints and
// releases); waiting for the whole campaign instead cost 10 s in Release and up to 270 s under
// the sanitizers.
TEST(SharedDatabase, ServeNextToRunOnTheSameFileRefusesAndTakesNoneOfItsRuns) {
  Workspace w;
  const std::string db = w.path("shared.db");
  const pid_t run = spawn({"run", w.sweep(), "--db", db, "--jobs", "1", "--checkpoint-seconds", "0.3"},
                          w.path("run.out"), w.path("run.err"));
  const auto held = wait_for_checkpointed_run(db, std::chrono::seconds(120));
  ASSERT_TRUE(held) << slurp(w.path("run.err"));
  const auto serve = wait_at_most(spawn({"serve", "--db", db, "--port", std::to_string(free_port()), "--jobs", "1"},
                                        w.path("serve.out"), w.path("serve.err")),
                                  std::chrono::seconds(30));
  ASSERT_TRUE(serve.has_value()) << "serve did not refuse: " << slurp(w.path("serve.err"));
  EXPECT_EQ(*serve, 1);
  const std::string error = slurp(w.path("serve.err"));
  EXPECT_NE(error.find("is in use by granular run worker-test (pid " + std::to_string(run) + ")"), std::string::npos)
      << error;
  {
    auto store = granular::store::Store::open_read_only(db);
    const auto campaign = store.find_campaign(std::string_view("worker-test"));
    ASSERT_TRUE(campaign);
    const auto runs = store.runs_of_campaign(campaign->id);
    ASSERT_EQ(runs.size(), std::size_t{kRuns});
    const std::string runs_worker = "run-" + std::to_string(run) + "/";
    for (const auto& r : runs) {
      if (r.run_id == *held) {
        // `run` may have finished it meanwhile; it was never taken from `run`.
        EXPECT_TRUE(r.state == granular::store::RunState::running || granular::store::is_terminal(r.state))
            << r.run_id;
        EXPECT_EQ(r.attempts, 1) << r.run_id;
      }
      EXPECT_LE(r.attempts, 1) << r.run_id;
      if (r.attempts > 0) {
        EXPECT_EQ(r.worker.rfind(runs_worker, 0), 0u) << r.worker;
      }
    }
  }
  ASSERT_EQ(kill(run, SIGTERM), 0);
  const auto finished = wait_at_most(run, std::chrono::seconds(120));
  ASSERT_TRUE(finished.has_value()) << slurp(w.path("run.err"));
  EXPECT_EQ(*finished, 0) << slurp(w.path("run.err"));
}

}  // namespace
