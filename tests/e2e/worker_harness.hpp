#pragma once
// What the remote-worker end-to-end tests share: a scratch folder with a small sweep, the real
// `granular` binary started as a child process, a token-protected `granular serve --jobs 0` on a
// free port, and the reference statistics of the same sweep run locally with `granular run`.
#include <fcntl.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "store/store.hpp"
#include "tests/e2e/process.hpp"
#include "tests/e2e/stored_runs.hpp"

namespace worker_harness {

namespace fs = std::filesystem;
using nlohmann::json;
using e2e_process::slurp;
using e2e_process::spawn;
using e2e_process::wait_at_most;
using e2e_process::wait_for;

// Four small runs (N = 150, height 12, strain 15) of a few seconds each, so that checkpoints every 0.3 s
// land mid-run.
constexpr const char* kSweep = R"({
  "name": "worker-test",
  "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0, 0.4]},
  "system": {"grains": 150, "height": 12, "seed": 5},
  "convergence": {"transient_strain": 0.5, "min_strain": 0.5, "max_strain": 15, "rel_tol": 0.001},
  "measure": {"sample_strain": 0.01, "gamma_pdf": true}
})";
constexpr int kRuns = 4;
constexpr const char* kToken = "s3cret-token";

class Workspace {
 public:
  explicit Workspace(const std::string& suffix = "") {
    dir_ = fs::temp_directory_path() / ("granular_worker_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name() + suffix);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(this->sweep()) << kSweep;
  }
  ~Workspace() {
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_);
  }
  std::string sweep() const { return (dir_ / "sweep.json").string(); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

inline int free_port() {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  socklen_t length = sizeof address;
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  close(fd);
  return ntohs(address.sin_port);
}

// A token-protected `granular serve --jobs 0` holding the test sweep.
class Server {
 public:
  Server(const Workspace& w, int lease_seconds, const std::string& host = "127.0.0.1")
      : w_(w), port_(free_port()), lease_seconds_(lease_seconds), host_(host) {
    start();
  }
  ~Server() {
    if (pid_ > 0) stop();
  }
  void start() {
    pid_ = spawn({"serve", "--db", db(), "--host", host_, "--port", std::to_string(port_), "--jobs", "0", "--token",
                  kToken, "--sweep", w_.sweep(), "--lease-seconds", std::to_string(lease_seconds_)},
                 w_.path("serve.out"), w_.path("serve.err"));
    httplib::Client client("127.0.0.1", port_);
    for (int poll = 0; poll < 200; ++poll) {
      if (auto health = client.Get("/api/health"); health && health->status == 200) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "the server did not come up: " << slurp(w_.path("serve.err"));
  }
  void kill_hard() {
    kill(pid_, SIGKILL);
    wait_for(pid_);
    pid_ = -1;
  }
  int stop() {
    kill(pid_, SIGTERM);
    int rc = wait_for(pid_);
    pid_ = -1;
    return rc;
  }
  // POST with the token; the parsed JSON body.
  json post(const std::string& path, const std::string& body) const {
    httplib::Client client("127.0.0.1", port_);
    client.set_bearer_token_auth(kToken);
    auto result = client.Post(path, body, "application/json");
    if (!result || result->status != 200) {
      ADD_FAILURE() << "POST " << path << " failed";
      return json();
    }
    return json::parse(result->body);
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::string db() const { return w_.path("served.db"); }
  // GET with the token; the parsed JSON body.
  json get(const std::string& path) const {
    httplib::Client client("127.0.0.1", port_);
    client.set_bearer_token_auth(kToken);
    auto result = client.Get(path);
    if (!result || result->status != 200) {
      ADD_FAILURE() << "GET " << path << " failed";
      return json();
    }
    return json::parse(result->body);
  }

 private:
  const Workspace& w_;
  int port_;
  int lease_seconds_;
  std::string host_;
  pid_t pid_ = -1;
};

inline pid_t start_worker(const Workspace& w, const Server& server, const std::string& name,
                          const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"worker", "--server", server.url(), "--token", kToken, "--jobs", "1",
                                   "--checkpoint-seconds", "0.3"};
  args.insert(args.end(), extra.begin(), extra.end());
  return spawn(args, w.path(name + ".out"), w.path(name + ".err"));
}

// One CSV line split into fields ("" inside quotes is a quote).
inline std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// The exported statistics (CSV: doubles in their shortest round-trip text) as rows of
// column -> text, without the wall-clock fields (they differ from run to run).
inline json exported(const Workspace& w, const std::string& db) {
  std::string out = w.path("export-" + fs::path(db).stem().string() + ".csv");
  fs::remove(out);
  int rc = wait_for(spawn({"export", "--db", db, "--campaign", "worker-test", "--format", "csv"}, out,
                          w.path("export.err")));
  EXPECT_EQ(rc, 0) << slurp(w.path("export.err"));
  std::istringstream lines(slurp(out));
  std::string line;
  std::getline(lines, line);
  std::vector<std::string> header = csv_fields(line);
  json rows = json::array();
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    std::vector<std::string> fields = csv_fields(line);
    json row = json::object();
    for (std::size_t k = 0; k < header.size() && k < fields.size(); ++k)
      if (header[k] != "wall_seconds" && header[k] != "particle_steps_per_second" &&
          header[k] != "cpu_seconds")
        row[header[k]] = fields[k];
    rows.push_back(std::move(row));
  }
  return rows;
}

// The same sweep run locally by `granular run`, once per test program.
inline const json& reference_statistics() {
  static json reference = [] {
    Workspace w("_reference");
    int rc = wait_for(spawn({"run", w.sweep(), "--db", w.path("reference.db"), "--jobs", "2"}, w.path("run.out"),
                            w.path("run.err")));
    EXPECT_EQ(rc, 0) << slurp(w.path("run.err"));
    return exported(w, w.path("reference.db"));
  }();
  return reference;
}

// Polls the store until some run is running with a checkpoint past strain 0; returns its id.
inline std::optional<std::string> wait_for_checkpointed_run(const std::string& db, std::chrono::seconds limit) {
  auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    try {
      auto store = granular::store::Store::open_read_only(db);
      for (const auto& run : e2e_store::runs_in_state(store, granular::store::RunState::running))
        if (auto checkpoint = store.load_checkpoint(run.run_id); checkpoint && checkpoint->strain > 0.2)
          return run.run_id;
    } catch (const std::exception&) {
      // The server may still be creating the schema.
    }
  }
  return std::nullopt;
}

// Every run of the campaign finished (converged or unconverged) and recorded exactly once.
inline void expect_every_run_finished_once(const json& rows) {
  std::set<std::string> ids;
  for (const auto& row : rows) ids.insert(row["run_id"].get<std::string>());
  EXPECT_EQ(rows.size(), static_cast<std::size_t>(kRuns));
  EXPECT_EQ(ids.size(), rows.size());
  for (const auto& row : rows) EXPECT_TRUE(row["status"] == "converged" || row["status"] == "unconverged") << row.dump();
}

inline granular::store::RunRecord run_record(const std::string& db, const std::string& run_id) {
  auto store = granular::store::Store::open_read_only(db);
  auto run = store.find_run(run_id);
  EXPECT_TRUE(run.has_value());
  return run ? *run : granular::store::RunRecord{};
}

}  // namespace worker_harness
