// Against the real single-node Slurm of scripts/slurm-start.sh (skipped when SLURM_CONF is not
// set or sinfo does not answer):
//   eval "$(scripts/slurm-start.sh)" && ctest -L slow -R Slurm && scripts/slurm-stop.sh
// The worker array script is submitted as `granular slurm submit` renders it, with a stand-in
// executable in place of `granular worker` (which needs a server), and watched with the client.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "server/slurm_client.hpp"
#include "server/slurm_script.hpp"
#include "server/subprocess.hpp"

namespace granular {
namespace {

using namespace std::chrono_literals;

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class SlowSlurmSubmit : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::getenv("SLURM_CONF")) GTEST_SKIP() << "SLURM_CONF not set: start Slurm with scripts/slurm-start.sh";
    try {
      if (!process::run({{"sinfo", "-h"}, "", {}, 20s}).ok()) GTEST_SKIP() << "sinfo fails: Slurm is not running";
    } catch (const std::system_error&) {
      GTEST_SKIP() << "sinfo not installed";
    }
    dir_ = std::filesystem::temp_directory_path() /
           ("granular-slurm-e2e-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_ / "logs");
  }
  void TearDown() override {
    if (!submitted_.empty()) client_.cancel(submitted_);
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  // An executable standing in for `granular worker`: runs `body` (bash).
  std::string stand_in(const std::string& body) {
    std::filesystem::path path = dir_ / "worker-stand-in";
    std::ofstream(path) << "#!/bin/bash\n" << body;
    ::chmod(path.c_str(), 0755);
    return path.string();
  }

  std::string submit(const std::string& binary, int workers, const std::string& token = "e2e-token") {
    slurm::WorkerArray array;
    array.granular_binary = binary;
    array.server_url = "http://127.0.0.1:9";
    array.token = token;
    array.workers = workers;
    array.jobs = 1;
    array.time_limit = "00:10:00";
    array.log_directory = (dir_ / "logs").string();
    std::string id = client_.submit(slurm::render_worker_script(array));
    submitted_.push_back(id);
    return id;
  }

  // Polls (one squeue per round) until `done` holds for the job's status; fails after a minute.
  slurm::JobStatus wait_for(const std::string& id, const std::function<bool(const slurm::JobStatus&)>& done) {
    auto deadline = std::chrono::steady_clock::now() + 60s;
    slurm::JobStatus last;
    while (std::chrono::steady_clock::now() < deadline) {
      slurm::PollResult result = client_.poll({id});
      if (result.outcome == slurm::PollResult::Outcome::polled) {
        last = result.jobs.at(0);
        if (done(last)) return last;
      }
      std::this_thread::sleep_for(300ms);
    }
    ADD_FAILURE() << "job " << id << " still '" << last.state() << "' (" << last.detail() << ") after 60 s";
    return last;
  }

  std::string log_of(const std::string& id, int task) {
    return read_file(dir_ / "logs" / ("granular-worker-" + id + "_" + std::to_string(task) + ".out"));
  }

  slurm::SlurmClient client_;
  std::filesystem::path dir_;
  std::vector<std::string> submitted_;
};

TEST_F(SlowSlurmSubmit, EveryArrayTaskRunsTheWorkerWithTheTokenFromItsEnvironment) {
  std::string binary = stand_in("sleep 1\necho \"task=$SLURM_ARRAY_TASK_ID token=$GRANULAR_TOKEN args=$*\"\n");
  std::string id = submit(binary, 2);
  slurm::JobStatus status = wait_for(id, [](const slurm::JobStatus& s) { return !s.active(); });
  EXPECT_TRUE(status.state() == "completed" || status.state() == "gone") << status.detail();
  if (status.listed()) {
    EXPECT_EQ(status.detail(), "2 completed");
  }
  for (int task : {0, 1})
    EXPECT_EQ(log_of(id, task), "task=" + std::to_string(task) +
                                    " token=e2e-token args=worker --server http://127.0.0.1:9 --jobs 1\n");
}

TEST_F(SlowSlurmSubmit, TheTimeLimitSignalReachesTheWorkerWhichEndsCleanly) {
  // What --signal=B:TERM@60 does before the time limit, sent now: TERM to the batch shell only.
  std::string binary = stand_in(
      "trap 'echo checkpointed; exit 0' TERM\n"
      "echo started\n"
      "sleep 300 & wait\n");
  std::string id = submit(binary, 2, "never-in-ps-9f8e7d");
  wait_for(id, [](const slurm::JobStatus& s) { return s.tasks_by_state.count("RUNNING") && s.tasks_by_state.at("RUNNING") == 2; });
  for (int task : {0, 1}) {  // the trap is set once "started" is logged
    auto deadline = std::chrono::steady_clock::now() + 30s;
    while (log_of(id, task).find("started") == std::string::npos && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(100ms);
  }
  // The token is in the workers' environment, not on any command line.
  process::Result ps = process::run({{"ps", "-eo", "args"}, "", {}, 20s});
  ASSERT_TRUE(ps.ok());
  EXPECT_NE(ps.standard_output.find("worker-stand-in worker --server"), std::string::npos) << ps.standard_output;
  EXPECT_EQ(ps.standard_output.find("never-in-ps-9f8e7d"), std::string::npos);

  ASSERT_TRUE(process::run({{"scancel", "--batch", "--signal=TERM", id}, "", {}, 20s}).ok());
  slurm::JobStatus status = wait_for(id, [](const slurm::JobStatus& s) { return !s.active(); });
  EXPECT_TRUE(status.state() == "completed" || status.state() == "gone") << status.detail();
  // Exit 0 after the trap; slurmstepd logs a "*** JOB ... CANCELLED ***" banner when it
  // delivers the signal, but the task ends COMPLETED.
  for (int task : {0, 1}) {
    std::string log = log_of(id, task);
    EXPECT_EQ(log.rfind("started\n", 0), 0u) << log;
    EXPECT_TRUE(log.ends_with("\ncheckpointed\n")) << log;
  }
}

TEST_F(SlowSlurmSubmit, CancelEndsAWholeArray) {
  std::string id = submit(stand_in("sleep 300\n"), 3);
  wait_for(id, [](const slurm::JobStatus& s) { return s.tasks_by_state.count("RUNNING") > 0; });
  client_.cancel({id});
  slurm::JobStatus status = wait_for(id, [](const slurm::JobStatus& s) { return !s.active(); });
  EXPECT_TRUE(status.state() == "cancelled" || status.state() == "gone") << status.detail();
}

TEST_F(SlowSlurmSubmit, OneSqueueCallAnswersForKnownAndForgottenJobs) {
  std::string id = submit(stand_in("sleep 300\n"), 1);
  // 999999 was never submitted: squeue alone would fail with "Invalid job id specified".
  slurm::PollResult alone = client_.poll({"999999"});
  ASSERT_EQ(alone.outcome, slurm::PollResult::Outcome::polled) << alone.error;
  EXPECT_EQ(alone.jobs.at(0).state(), "gone");
  slurm::PollResult both = client_.poll({id, "999999"});
  ASSERT_EQ(both.outcome, slurm::PollResult::Outcome::polled) << both.error;
  EXPECT_TRUE(both.jobs.at(0).active()) << both.jobs.at(0).detail();
  EXPECT_EQ(both.jobs.at(1).state(), "gone");
}

TEST_F(SlowSlurmSubmit, TheCommandSubmitsAndPrintsTheJobId) {
  process::Result result = process::run(
      {{GRANULAR_BINARY, "slurm", "submit", "--server", "http://127.0.0.1:9", "--workers", "2", "--time",
        "00:05:00", "--logs", (dir_ / "cli-logs").string()},
       "",
       {{"GRANULAR_TOKEN", "from-env"}},
       60s});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  std::string id = slurm::parse_sbatch_job_id(result.standard_output);
  submitted_.push_back(id);
  EXPECT_TRUE(std::filesystem::is_directory(dir_ / "cli-logs"));
  process::Result job = process::run({{"scontrol", "show", "job", id + "_0"}, "", {}, 20s});
  // Either still queued/running, or already ended (the worker cannot reach port 9): both listed.
  ASSERT_TRUE(job.ok()) << job.standard_error;
  EXPECT_NE(job.standard_output.find("JobName=granular-worker"), std::string::npos) << job.standard_output;
  EXPECT_NE(job.standard_output.find("TimeLimit=00:05:00"), std::string::npos) << job.standard_output;
  EXPECT_NE(job.standard_output.find("Requeue=1"), std::string::npos) << job.standard_output;
  EXPECT_EQ(job.standard_output.find("from-env"), std::string::npos) << "the token leaked into scontrol";
}

}  // namespace
}  // namespace granular
