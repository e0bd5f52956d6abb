// Progress for people not at a terminal (issue 21, item 17) and a worker that cannot reach its
// server (item 18): the real binary with its output in files, as on a cluster.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "server/subprocess.hpp"

namespace {

namespace fs = std::filesystem;

// Two cheap runs (a few seconds in all).
constexpr const char* kTinySweep =
    R"({"name": "logged", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0}})";

class ProgressLog : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() /
                 ("granular-progress-" + std::to_string(::getpid()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  static std::string slurp(const std::string& file) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  // A shell line with stdout and stderr in files (not a terminal, as a batch job's log).
  granular::process::Result shell(const std::string& line) {
    granular::process::Request request;
    request.argv = {"/bin/sh", "-c", line};
    request.timeout = std::chrono::minutes(3);
    return granular::process::run(request);
  }
  // A port nothing listens on: bound, then closed.
  static int free_port() {
    const int probe = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(probe, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    socklen_t length = sizeof address;
    ::getsockname(probe, reinterpret_cast<sockaddr*>(&address), &length);
    ::close(probe);
    return ntohs(address.sin_port);
  }
  fs::path directory_;
};

// `granular run` with its output in files: a line per finished run (id, point, status, μ ± err,
// strain, wall and CPU time) and a summary with core-hours spent (measured) and left and the ETA.
TEST_F(ProgressLog, RunLogsEachFinishedRunAndASummaryWhenNotATerminal) {
  std::ofstream(path("sweep.json")) << kTinySweep;
  const auto result =
      shell(std::string(GRANULAR_BINARY) + " run " + path("sweep.json") + " --db " + path("g.db") +
            " --jobs 2 > " + path("out.txt") + " 2> " + path("err.txt"));
  const std::string err = slurp(path("err.txt"));
  ASSERT_EQ(result.exit_code, 0) << err;
  const std::regex run_line(
      R"(logged: run [0-9a-f]{12} S=1000 I=0\.(05|1) mu_p=0\.4 (converged|unconverged) mu -?[0-9.e-]+ \+- [0-9.e-]+ strain [0-9.]+ in [0-9]+s \(CPU [0-9]+s\))");
  int lines = 0;
  for (auto it = std::sregex_iterator(err.begin(), err.end(), run_line);
       it != std::sregex_iterator(); ++it)
    ++lines;
  EXPECT_EQ(lines, 2) << err;
  const std::regex summary(
      R"(logged: 2/2 finished \([0-9]+ converged, 0 failed\), 0 running, 0 pending; core-hours [0-9.e-]+ spent \(CPU time of 2 runs\), 0 left; ETA 0s)");
  EXPECT_TRUE(std::regex_search(err, summary)) << err;
  EXPECT_EQ(err.find("\x1b["), std::string::npos) << "terminal escapes in a log file";
  EXPECT_NE(slurp(path("out.txt")).find("mu +- err"), std::string::npos);  // the summary table
}

// `granular serve` with its output in a file: each run its local workers finish, and the
// campaign's summary when it is done (the poll shortened by GRANULAR_PROGRESS_LOG_MS).
TEST_F(ProgressLog, ServeLogsEachFinishedRunAndTheCampaignSummary) {
  std::ofstream(path("sweep.json")) << kTinySweep;
  const std::string port = std::to_string(free_port());
  const std::string serve = "GRANULAR_PROGRESS_LOG_MS=200 " + std::string(GRANULAR_BINARY) +
                            " serve --db " + path("s.db") + " --port " + port +
                            " --jobs 2 --sweep " + path("sweep.json");
  // In the background; its pid in a file, so that the test stops exactly that process.
  ASSERT_EQ(shell(serve + " > " + path("out.txt") + " 2> " + path("err.txt") + " & echo $! > " +
                  path("pid"))
                .exit_code,
            0);
  std::string err;
  for (int k = 0; k < 600 && err.find("logged (done): 2/2 finished") == std::string::npos; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    err = slurp(path("err.txt"));
  }
  const pid_t pid = std::stoi(slurp(path("pid")));
  ::kill(pid, SIGTERM);
  for (int k = 0; k < 100 && ::kill(pid, 0) == 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::regex run_line(
      R"(serve: logged: run [0-9a-f]{12} S=1000 I=0\.(05|1) mu_p=0\.4 (converged|unconverged) mu )");
  int lines = 0;
  for (auto it = std::sregex_iterator(err.begin(), err.end(), run_line);
       it != std::sregex_iterator(); ++it)
    ++lines;
  EXPECT_EQ(lines, 2) << err;
  EXPECT_NE(
      err.find(
          "logged (done): 2/2 finished (0 converged, 0 failed), 0 running, 0 pending; core-hours "),
      std::string::npos)
      << err;
}

// A worker whose server never answers does not pretend there was nothing to do.
TEST_F(ProgressLog, WorkerWithIdleExitAgainstADeadServerExitsOne) {
  const std::string url = "http://127.0.0.1:" + std::to_string(free_port());
  granular::process::Request request;
  request.argv = {GRANULAR_BINARY, "worker", "--server", url, "--jobs", "1", "--idle-exit", "1"};
  request.timeout = std::chrono::seconds(30);
  const auto result = granular::process::run(request);
  EXPECT_EQ(result.exit_code, 1) << result.standard_error;
  EXPECT_NE(result.standard_error.find("cannot reach server " + url + ": "), std::string::npos)
      << result.standard_error;
}

}  // namespace
