// `granular serve` against the faults it can meet (issue 21): a full disk, a second server on
// its port, a burst of connections, and clients asking for files that are not the dashboard.
// Each ends with a clear answer or message, and the server keeps answering.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/e2e/scratch_mount.hpp"
#include "tests/e2e/worker_harness.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;
using namespace worker_harness;

// One run that lasts far longer than any test here (max_strain 500, 60 grains).
constexpr const char* kLongSweep =
    R"({"name": "long", "grid": {"S": [1000], "I": [0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.1, "min_strain": 0.2, "max_strain": 500, "rel_tol": 0}})";

// A 1000-run sweep: far more rows than a few free pages of a full disk hold.
constexpr const char* kWideSweep =
    R"({"name": "wide", "grid": {"S": [1000], "I": {"linspace": [0.01, 0.1], "count": 250},
  "mu_p": [0, 0.1, 0.2, 0.4]}, "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.1, "min_strain": 0.2, "max_strain": 0.5, "rel_tol": 0}})";

// A `granular serve` child on a free port; stop() sends SIGTERM and returns its exit code.
class Serve {
 public:
  Serve(const Workspace& w, const std::vector<std::string>& extra, int port = free_port())
      : w_(w), port_(port) {
    std::vector<std::string> args = {"serve", "--port", std::to_string(port_)};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = spawn(args, w.path("serve.out"), w.path("serve.err"));
    httplib::Client client("127.0.0.1", port_);
    for (int poll = 0; poll < 400; ++poll) {
      if (auto health = client.Get("/api/health"); health && health->status == 200) return;
      std::this_thread::sleep_for(50ms);
    }
    ADD_FAILURE() << "the server did not come up: " << slurp(w.path("serve.err"));
  }
  ~Serve() {
    if (pid_ > 0) stop();
  }
  int stop() {
    kill(pid_, SIGTERM);
    const auto rc = wait_at_most(pid_, std::chrono::seconds(60));
    pid_ = -1;
    return rc.value_or(-1);
  }
  bool alive() const {
    int status = 0;
    return pid_ > 0 && waitpid(pid_, &status, WNOHANG) == 0;
  }
  int port() const { return port_; }
  httplib::Result get(const std::string& path) const {
    return httplib::Client("127.0.0.1", port_).Get(path);
  }
  httplib::Result post(const std::string& path, const std::string& body) const {
    return httplib::Client("127.0.0.1", port_).Post(path, body, "application/json");
  }

 private:
  const Workspace& w_;
  int port_;
  pid_t pid_ = -1;
};

json parsed(const httplib::Result& result) {
  return result ? json::parse(result->body, nullptr, false) : json();
}

// Writes zeros into `path` until the file system is full.
void fill_up(const std::string& path) {
  std::ofstream filler(path, std::ios::binary);
  // Small blocks, so that less than one of them is left free.
  const std::string block(4 * 1024, '\0');
  while (filler.write(block.data(), static_cast<std::streamsize>(block.size())) && filler.flush()) {
  }
}

// A full disk under a running run and a submitted sweep: the sweep gets a 503 with the reason,
// every read still answers, the process stays up, and once space is back the interrupted run is
// marked failed with the reason (to be retried), not lost and not left running.
TEST(ServerFaults, AFullDiskGives503AndTheServiceKeepsAnsweringReads) {
  Workspace w;
  scratch_mount::Tmpfs disk(w.path("disk"), "16m");
  if (!disk.mounted()) GTEST_SKIP() << disk.why_not();
  std::ofstream(w.path("long.json")) << kLongSweep;
  Serve serve(w, {"--db", disk.path("full.db"), "--jobs", "1", "--checkpoint-seconds", "0.3",
                  "--sweep", w.path("long.json")});
  const auto run_status = [&] {
    const json runs = parsed(serve.get("/api/campaigns/long/runs"));
    return runs.is_array() && runs.size() == 1 ? runs[0].value("status", "") : "";
  };
  for (int poll = 0; poll < 600 && run_status() != "running"; ++poll)
    std::this_thread::sleep_for(50ms);
  ASSERT_EQ(run_status(), "running") << slurp(w.path("serve.err"));
  std::this_thread::sleep_for(1s);  // a checkpoint or two

  fill_up(disk.path("filler"));
  // The first sweeps may still fit: SQLite reuses the pages of a WAL it has checkpointed, which
  // the running run's checkpoints have grown. Each is a new campaign of 1000 runs; within a few
  // the WAL has to grow, and cannot.
  int status = 0;
  std::string body, retry_after;
  for (int attempt = 0; attempt < 20 && (status == 0 || status == 201); ++attempt) {
    std::string sweep = kWideSweep;
    sweep.replace(sweep.find("\"wide\""), 6, "\"wide" + std::to_string(attempt) + "\"");
    const auto posted = serve.post("/api/campaigns", sweep);
    ASSERT_TRUE(posted) << "no answer: " << httplib::to_string(posted.error());
    status = posted->status, body = posted->body, retry_after = posted->get_header_value("Retry-After");
  }
  EXPECT_EQ(status, 503) << body;
  const json error = json::parse(body, nullptr, false);
  EXPECT_NE((error.is_object() ? error.value("error", "") : "").find("disk is full"), std::string::npos) << body;
  EXPECT_EQ(retry_after, "30");

  std::this_thread::sleep_for(
      3s);  // the running run's progress and checkpoint writes fail meanwhile
  ASSERT_TRUE(serve.alive()) << slurp(w.path("serve.err"));
  for (const char* path :
       {"/api/health", "/api/campaigns", "/api/campaigns/long", "/api/campaigns/long/runs"}) {
    const auto read = serve.get(path);
    ASSERT_TRUE(read) << path;
    EXPECT_EQ(read->status, 200) << path << ": " << read->body;
  }

  fs::remove(disk.path("filler"));
  json run;
  for (int poll = 0; poll < 200; ++poll) {
    const json runs = parsed(serve.get("/api/campaigns/long/runs"));
    if (runs.is_array() && runs.size() == 1 && runs[0].value("status", "") == "failed") {
      run = runs[0];
      break;
    }
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(run.value("status", ""), "failed") << slurp(w.path("serve.err"));
  EXPECT_NE(run.value("message", "").find("disk is full"), std::string::npos) << run.dump();
  // With space again, the same sweep is accepted (once the failed run's last writes are done:
  // within a few seconds).
  int again = 503;
  for (int poll = 0; poll < 100 && again == 503; ++poll) {
    if (poll > 0) std::this_thread::sleep_for(100ms);
    const auto posted = serve.post("/api/campaigns", kWideSweep);
    ASSERT_TRUE(posted);
    again = posted->status, body = posted->body;
  }
  EXPECT_TRUE(again == 201 || again == 200) << again << " " << body;
  EXPECT_EQ(serve.stop(), 0) << slurp(w.path("serve.err"));
}

// Two servers, two databases, one port: the second refuses before it touches its database
// (requests would otherwise be split between the two files).
TEST(ServerFaults, ASecondServeOnAPortInUseExitsNonzeroAndSaysSo) {
  Workspace w;
  Serve first(w, {"--db", w.path("first.db"), "--jobs", "0"});
  const pid_t second = spawn(
      {"serve", "--db", w.path("second.db"), "--port", std::to_string(first.port()), "--jobs", "0"},
      w.path("second.out"), w.path("second.err"));
  const auto rc = wait_at_most(second, std::chrono::seconds(30));
  ASSERT_TRUE(rc.has_value()) << "the second serve is listening too: "
                              << slurp(w.path("second.err"));
  EXPECT_EQ(*rc, 1);
  EXPECT_NE(slurp(w.path("second.err"))
                .find("port " + std::to_string(first.port()) + " is in use by another process"),
            std::string::npos)
      << slurp(w.path("second.err"));
  EXPECT_FALSE(fs::exists(w.path("second.db")));
  EXPECT_TRUE(first.alive());
  EXPECT_EQ(first.get("/api/health")->status, 200);
}

// A burst of 300 connections at once, each one POST (invalid sweeps and lease requests): every
// one gets an HTTP answer (no reset, no timeout) and none is a 5xx.
TEST(ServerFaults, ThreeHundredParallelPostsEachGetAnAnswer) {
  Workspace w;
  Serve serve(w, {"--db", w.path("burst.db"), "--jobs", "0"});
  constexpr int kClients = 300;
  std::atomic<bool> go{false};
  std::vector<int> statuses(kClients, 0);
  std::vector<std::string> errors(kClients);
  std::vector<std::thread> clients;
  for (int k = 0; k < kClients; ++k)
    clients.emplace_back([&, k] {
      httplib::Client client("127.0.0.1", serve.port());
      client.set_connection_timeout(30);
      client.set_read_timeout(60);
      while (!go) std::this_thread::yield();
      const auto result =
          k % 2 ? client.Post("/api/work/lease", "{}", "application/json")
                : client.Post("/api/campaigns", R"({"grid": {"S": [-5]}})", "application/json");
      if (result)
        statuses[k] = result->status;
      else
        errors[k] = httplib::to_string(result.error());
    });
  go = true;
  for (auto& client : clients) client.join();
  std::map<std::string, int> failures;
  for (int k = 0; k < kClients; ++k) {
    if (!errors[k].empty())
      ++failures[errors[k]];
    else if (statuses[k] >= 500)
      ++failures["HTTP " + std::to_string(statuses[k])];
  }
  std::string list;
  for (const auto& [what, count] : failures) list += what + ": " + std::to_string(count) + "; ";
  EXPECT_TRUE(failures.empty()) << list;
  for (int k = 0; k < kClients; ++k)
    if (errors[k].empty()) {
      EXPECT_EQ(statuses[k], k % 2 ? 204 : 400) << k;
    }
  EXPECT_EQ(serve.get("/api/health")->status, 200);
}

// Only the dashboard's own files: not its tests, tooling, package files or node_modules (but
// the plotting library at its /vendor URL), and no symlink out of the web root.
TEST(ServerFaults, OnlyTheDashboardsFilesAreServed) {
  Workspace w;
  const fs::path web = w.path("web");
  const auto write = [&](const fs::path& relative, const std::string& text) {
    fs::create_directories((web / relative).parent_path());
    std::ofstream(web / relative) << text;
  };
  write("index.html", "<!doctype html><title>granular</title>");
  write("app.js", "export const app = 1;");
  write("style.css", "body {}");
  write("views/list.js", "export const list = 1;");
  write("node_modules/plotly.js-dist-min/plotly.min.js", "var Plotly = {};");
  write("node_modules/plotly.js-dist-min/package.json", "{}");
  write("node_modules/playwright-core/index.js", "module.exports = {};");
  write("tests/dashboard.test.mjs", "// a test");
  write("views/list.test.js", "// a test");
  write("package.json", "{}");
  write("README.md", "# web");
  write(".secret.js", "hidden");
  std::ofstream(w.path("outside.js")) << "outside the web root";
  fs::create_symlink("/etc/passwd", web / "passwd.js");
  fs::create_symlink("/etc", web / "views" / "etc");
  fs::create_symlink(w.path("outside.js"), web / "views" / "outside.js");
  fs::create_symlink(web / "app.js", web / "alias.js");  // inside: fine
  Serve serve(w, {"--db", w.path("web.db"), "--jobs", "0", "--web", web.string()});

  const std::map<std::string, std::string> served = {
      {"/", "text/html; charset=utf-8"},
      {"/index.html", "text/html; charset=utf-8"},
      {"/app.js", "application/javascript; charset=utf-8"},
      {"/alias.js", "application/javascript; charset=utf-8"},
      {"/style.css", "text/css; charset=utf-8"},
      {"/views/list.js", "application/javascript; charset=utf-8"},
      {"/vendor/plotly/plotly.min.js", "application/javascript; charset=utf-8"}};
  for (const auto& [path, type] : served) {
    const auto answer = serve.get(path);
    ASSERT_TRUE(answer) << path;
    EXPECT_EQ(answer->status, 200) << path;
    EXPECT_EQ(answer->get_header_value("Content-Type"), type) << path;
  }
  EXPECT_EQ(serve.get("/app.js")->body, "export const app = 1;");
  for (const char* path :
       {"/passwd.js", "/views/outside.js", "/views/etc/passwd", "/etc/passwd",
        "/tests/dashboard.test.mjs", "/views/list.test.js", "/package.json", "/README.md",
        "/.secret.js", "/node_modules/playwright-core/index.js",
        "/node_modules/plotly.js-dist-min/plotly.min.js",
        "/node_modules/plotly.js-dist-min/package.json", "/vendor/plotly/package.json",
        "/views/../package.json", "/%2e%2e/outside.js", "/views", "/views/", "/nosuch.js"}) {
    const auto answer = serve.get(path);
    ASSERT_TRUE(answer) << path;
    EXPECT_EQ(answer->status, 404) << path << ": " << answer->body.substr(0, 80);
    EXPECT_EQ(answer->body.find("root:"), std::string::npos) << path;
  }
}

}  // namespace
