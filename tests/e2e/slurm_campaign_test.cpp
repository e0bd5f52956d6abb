// A campaign done by `granular worker`s that real Slurm starts (scripts/slurm-start.sh; skipped
// when SLURM_CONF is not set or sinfo does not answer):
//   eval "$(scripts/slurm-start.sh)" && ctest -R SlowSlurmCampaign && scripts/slurm-stop.sh
// A token-protected server with no local workers; `granular slurm submit --workers 2` starts two
// array tasks; every run finishes exactly once, bit-identical to a local `granular run`, also
// when one task is cancelled mid-run (its run continues on the other from the checkpoint).
#include "tests/e2e/worker_harness.hpp"

#include "server/subprocess.hpp"
#include "store/store.hpp"

namespace {

using namespace worker_harness;
using namespace std::chrono_literals;
namespace process = granular::process;

bool slurm_available(std::string& why) {
  if (!std::getenv("SLURM_CONF")) {
    why = "SLURM_CONF not set: start Slurm with scripts/slurm-start.sh";
    return false;
  }
  try {
    if (!process::run({{"sinfo", "-h"}, "", {}, 20s}).ok()) {
      why = "sinfo fails: Slurm is not running";
      return false;
    }
  } catch (const std::system_error&) {
    why = "sinfo not installed";
    return false;
  }
  return true;
}

std::string squeue_of(const std::string& job_id) {
  return process::run({{"squeue", "-h", "-j", job_id, "-o", "%i %T"}, "", {}, 20s}).standard_output;
}

// The array task ("123_1") that holds the run, read from the worker name the server recorded.
std::string array_task_of(const std::string& worker) {
  auto open = worker.find('('), close = worker.find(')');
  if (open == std::string::npos || close == std::string::npos) return "";
  return worker.substr(open + 1, close - open - 1);
}

TEST(SlowSlurmCampaign, TwoArrayWorkersFinishEveryRunOnceAndACancelledTasksRunContinuesOnTheOther) {
  std::string why;
  if (!slurm_available(why)) GTEST_SKIP() << why;
  Workspace w;
  reference_statistics();
  Server server(w, 30);
  const std::string logs = w.path("slurm-logs");
  pid_t submit = spawn({"slurm", "submit", "--server", server.url(), "--token", kToken, "--workers", "2", "--jobs",
                        "1", "--checkpoint-seconds", "0.3", "--idle-exit", "5", "--logs", logs},
                       w.path("submit.out"), w.path("submit.err"));
  ASSERT_EQ(wait_for(submit), 0) << slurp(w.path("submit.err"));
  std::string job_id = slurp(w.path("submit.out"));
  while (!job_id.empty() && std::isspace(static_cast<unsigned char>(job_id.back()))) job_id.pop_back();
  ASSERT_FALSE(job_id.empty());
  EXPECT_EQ(slurp(w.path("submit.err")).find("warning"), std::string::npos) << slurp(w.path("submit.err"));

  // The service knows the job: the campaign page lists it.
  bool listed = false;
  json page = server.get("/api/campaigns/1");
  for (const auto& job : page["slurm_jobs"])
    if (job["job_id"] == job_id && job["workers"] == 2) listed = true;
  EXPECT_TRUE(listed) << page.dump();

  // Cancel the array task that holds a run past its first checkpoint.
  auto run_id = wait_for_checkpointed_run(server.db(), 120s);
  ASSERT_TRUE(run_id) << squeue_of(job_id);
  std::string task = array_task_of(run_record(server.db(), *run_id).worker);
  ASSERT_FALSE(task.empty()) << run_record(server.db(), *run_id).worker;
  ASSERT_TRUE(process::run({{"scancel", task}, "", {}, 20s}).ok());

  // Both tasks end: the cancelled one at once, the other after --idle-exit once all is done.
  auto deadline = std::chrono::steady_clock::now() + 300s;
  while (std::chrono::steady_clock::now() < deadline && !squeue_of(job_id).empty()) std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(squeue_of(job_id).empty()) << squeue_of(job_id);

  std::string cancelled_log, other_log;
  for (const auto& entry : fs::directory_iterator(logs)) {
    std::string text = slurp(entry.path().string());
    (entry.path().filename().string().find(task) != std::string::npos ? cancelled_log : other_log) += text;
  }
  // SIGTERM from scancel: the worker checkpointed and handed the run back ...
  EXPECT_NE(cancelled_log.find("release of run " + *run_id + ": stored"), std::string::npos) << cancelled_log;
  // ... and the other task continued it from that checkpoint.
  EXPECT_NE(other_log.find("run " + *run_id + " continued from its checkpoint"), std::string::npos) << other_log;
  EXPECT_EQ(run_record(server.db(), *run_id).attempts, 2);

  json campaign = server.get("/api/campaigns/1");
  EXPECT_EQ(campaign["progress"]["converged"].get<int>() + campaign["progress"]["unconverged"].get<int>(), kRuns)
      << campaign.dump();
  EXPECT_EQ(server.stop(), 0) << slurp(w.path("serve.err"));
  json rows = exported(w, server.db());
  expect_every_run_finished_once(rows);
  EXPECT_EQ(rows.dump(), reference_statistics().dump());
}

// A refined campaign served to Slurm's workers: the server's refinement round adds runs as the
// workers claim them, and the campaign ends with the decisions (the same added runs, the same
// reasons) that a local `granular run` of the same file makes: every claimer refines through the
// one planner.
constexpr const char* kRefinedSweep = R"({"name": "worker-test", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0},
  "refine": {"budget_core_hours": 1,
             "targets": [{"fit": "mu_c", "error": 1e-6}, {"line": "isostatic", "precision": 0.1}],
             "bounds": {"I": [0.02, 0.2]}}})";

// The campaign's decisions (added run: why), in the order made.
std::vector<std::string> decisions_of(const std::string& db) {
  auto store = granular::store::Store::open_read_only(db);
  const auto campaign = store.find_campaign("worker-test");
  std::vector<std::string> out;
  if (!campaign) return out;
  for (const auto& r : store.refinements_of_campaign(campaign->id)) out.push_back(r.run_id + ": " + r.why);
  return out;
}

TEST(SlowSlurmCampaign, ARefinedCampaignRefinesThroughTheServerAndDecidesAsALocalRun) {
  std::string why;
  if (!slurm_available(why)) GTEST_SKIP() << why;
  Workspace reference("_refined_reference");
  std::ofstream(reference.sweep()) << kRefinedSweep;
  ASSERT_EQ(wait_for(spawn({"run", reference.sweep(), "--db", reference.path("local.db"), "--jobs", "2"},
                           reference.path("run.out"), reference.path("run.err"))),
            0)
      << slurp(reference.path("run.err"));
  const auto local = decisions_of(reference.path("local.db"));
  ASSERT_GE(local.size(), 2u) << slurp(reference.path("run.err"));

  Workspace w;
  std::ofstream(w.sweep()) << kRefinedSweep;
  Server server(w, 30);
  pid_t submit = spawn({"slurm", "submit", "--server", server.url(), "--token", kToken, "--workers", "2", "--jobs",
                        "1", "--idle-exit", "10", "--logs", w.path("slurm-logs")},
                       w.path("submit.out"), w.path("submit.err"));
  ASSERT_EQ(wait_for(submit), 0) << slurp(w.path("submit.err"));
  std::string job_id = slurp(w.path("submit.out"));
  while (!job_id.empty() && std::isspace(static_cast<unsigned char>(job_id.back()))) job_id.pop_back();
  ASSERT_FALSE(job_id.empty());
  const auto deadline = std::chrono::steady_clock::now() + 300s;
  while (std::chrono::steady_clock::now() < deadline && !squeue_of(job_id).empty()) std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(squeue_of(job_id).empty()) << squeue_of(job_id);

  const json campaign = server.get("/api/campaigns/1");
  EXPECT_EQ(campaign["status"], "done") << campaign.dump();
  EXPECT_EQ(campaign["refine"]["added_runs"].size(), local.size()) << campaign["refine"].dump();
  EXPECT_EQ(server.stop(), 0) << slurp(w.path("serve.err"));
  EXPECT_EQ(decisions_of(server.db()), local);
}

}  // namespace
