// The worker array script: what it asks Slurm for, and what it does when a node runs it.
#include "server/slurm_script.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "server/subprocess.hpp"

namespace granular::slurm {
namespace {

WorkerArray example() {
  WorkerArray array;
  array.granular_binary = "/opt/granular/bin/granular";
  array.server_url = "http://login1:8080";
  array.token = "s3cret";
  array.workers = 3;
  array.jobs = 2;
  array.time_limit = "12:00:00";
  array.partition = "short";
  array.log_directory = "/scratch/logs";
  return array;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool has_line(const std::string& script, const std::string& line) {
  for (const auto& l : lines_of(script))
    if (l == line) return true;
  return false;
}

TEST(WorkerScript, AsksSlurmForAnArrayThatCheckpointsBeforeTheLimit) {
  std::string script = render_worker_script(example());
  EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_TRUE(has_line(script, "#SBATCH --array=0-2"));
  EXPECT_TRUE(has_line(script, "#SBATCH --cpus-per-task=2"));
  EXPECT_TRUE(has_line(script, "#SBATCH --time=12:00:00"));
  EXPECT_TRUE(has_line(script, "#SBATCH --partition=short"));
  EXPECT_TRUE(has_line(script, "#SBATCH --signal=B:TERM@60"));
  EXPECT_TRUE(has_line(script, "#SBATCH --requeue"));
  EXPECT_TRUE(has_line(script, "#SBATCH --output=/scratch/logs/granular-worker-%A_%a.out"));
  // sbatch stops reading #SBATCH lines at the first command: all must come before it.
  auto lines = lines_of(script);
  bool seen_command = false;
  for (const auto& line : lines) {
    if (!line.empty() && line[0] != '#') seen_command = true;
    if (line.rfind("#SBATCH", 0) == 0) {
      EXPECT_FALSE(seen_command) << line;
    }
  }
  EXPECT_EQ(lines.back(), "exec '/opt/granular/bin/granular' worker --server 'http://login1:8080' --jobs 2");
}

TEST(WorkerScript, DefaultsLeaveTimeAndPartitionToTheCluster) {
  WorkerArray array = example();
  array.time_limit.clear();
  array.partition.clear();
  std::string script = render_worker_script(array);
  EXPECT_EQ(script.find("--time"), std::string::npos);
  EXPECT_EQ(script.find("--partition"), std::string::npos);
}

TEST(WorkerScript, TheTokenIsExportedNotPassedOnTheCommandLine) {
  std::string script = render_worker_script(example());
  EXPECT_TRUE(has_line(script, "export GRANULAR_TOKEN='s3cret'"));
  EXPECT_EQ(lines_of(script).back().find("s3cret"), std::string::npos);
}

TEST(ShellQuote, SingleQuotesSurviveAsOneWord) {
  EXPECT_EQ(shell_quote("plain"), "'plain'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
}

TEST(HhMmSs, AcceptsHoursMinutesSecondsOnly) {
  EXPECT_EQ(parse_hh_mm_ss("00:02:00"), 120);
  EXPECT_EQ(parse_hh_mm_ss("48:30:15"), 48 * 3600 + 30 * 60 + 15);
  EXPECT_EQ(parse_hh_mm_ss("1:00:00"), 3600);
  for (const char* bad : {"25:61:00", "01:00:60", "01:00", "1-00:00:00", "aa:00:00", "01:0:00", "", "::",
                          "01:00:00:00", " 01:00:00"})
    EXPECT_FALSE(parse_hh_mm_ss(bad).has_value()) << bad;
}

// Runs the rendered script the way slurmd does (bash SCRIPT), with a stand-in executable that
// reports what it received, to check quoting, the token's route and that the worker replaces
// the batch shell (so --signal=B:TERM reaches the worker itself).
class WorkerScriptRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("granular-slurm-script-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    stand_in_ = dir_ / "granular with space";
    std::ofstream(stand_in_) << "#!/bin/bash\n"
                                "echo \"parent=$PPID\"\n"
                                "echo \"token=$GRANULAR_TOKEN\"\n"
                                "for a in \"$@\"; do echo \"arg=$a\"; done\n";
    ::chmod(stand_in_.c_str(), 0755);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_, stand_in_;
};

TEST_F(WorkerScriptRun, TheWorkerGetsItsArgumentsAndTokenIntactAndReplacesTheShell) {
  WorkerArray array = example();
  array.granular_binary = stand_in_.string();
  array.token = "a'b\"c $(touch pwned) `x` \\";
  array.server_url = "http://h:1/?q=$HOME&x='y'";
  std::filesystem::path script = dir_ / "job.sh";
  std::ofstream(script) << render_worker_script(array);

  process::Result result = process::run({{"bash", script.string()}, "", {}, std::chrono::seconds(30)});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  std::vector<std::string> expected = {"parent=" + std::to_string(::getpid()),
                                       "token=" + array.token,
                                       "arg=worker",
                                       "arg=--server",
                                       "arg=" + array.server_url,
                                       "arg=--jobs",
                                       "arg=2"};
  EXPECT_EQ(lines_of(result.standard_output), expected);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "pwned"));
  EXPECT_FALSE(std::filesystem::exists("pwned"));
}

}  // namespace
}  // namespace granular::slurm
