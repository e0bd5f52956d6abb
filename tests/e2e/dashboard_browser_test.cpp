// The dashboard end to end: the real `granular serve` (temp SQLite file, a token, two local
// workers) runs a real small campaign while web/tests/dashboard.test.mjs drives headless
// Chromium against it: plots render with data, the progress moves, a bad sweep pasted into the
// form shows the server's error. Then the node unit tests of the figures, then SIGTERM must stop
// the server with exit 0. Skipped only when node, Chromium or web/node_modules is missing
// (scripts/setup.sh installs them, so CI runs it).
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/synthetic_campaigns.hpp"
#include "server/campaign_refinement.hpp"
#include "server/subprocess.hpp"
#include "tests/e2e/process.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// 2 S x 5 I x 1 mu_p = 10 runs of N = 150 to strain 5: one to two minutes on 2 cores, so the
// page sees runs finish while it is open; five I per S for the mu(I), phi(I) and dZ(I) fits.
constexpr const char* kSweep = R"({
  "name": "browser-test",
  "grid": {"S": [100, 1000], "I": {"logspace": [0.005, 0.2], "count": 5}, "mu_p": [0.4]},
  "system": {"grains": 150, "height": 12, "seed": 5},
  "convergence": {"transient_strain": 0.5, "max_transient_strain": 0, "min_strain": 1, "max_strain": 5, "rel_tol": 0.001},
  "measure": {"sample_strain": 0.01, "gamma_pdf": true}
})";
constexpr const char* kToken = "browser-test-token";

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A port nobody listens on right now (the kernel's choice for port 0).
int free_port() {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  close(fd);
  return ntohs(address.sin_port);
}

// What the browser test needs besides the server; empty if all is there.
std::string missing_browser_tools(const fs::path& web) {
  if (granular::process::run({{"node", "--version"}, "", {}, 10000ms}).exit_code != 0) return "node";
  const char* chromium = std::getenv("CHROMIUM");
  if (!fs::exists(chromium ? chromium : "/usr/bin/chromium")) return "chromium";
  if (!fs::exists(web / "node_modules" / "playwright-core")) return "web/node_modules/playwright-core";
  if (!fs::exists(web / "node_modules" / "plotly.js-dist-min")) return "web/node_modules/plotly.js-dist-min";
  return "";
}

// `granular serve` as a child process, its output in files; stopped with SIGTERM.
class Server {
 public:
  Server(const fs::path& dir, int port) : dir_(dir), port_(port) {
    std::vector<std::string> args = {GRANULAR_BINARY, "serve", "--db", (dir / "test.db").string(),
                                     "--port", std::to_string(port), "--jobs", "2", "--token", kToken,
                                     "--sweep", (dir / "sweep.json").string(), "--checkpoint-seconds", "5"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, (dir / "serve.out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, (dir / "serve.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Server() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::string log() const { return slurp(dir_ / "serve.err"); }

  // True once /api/health answers 200.
  bool wait_until_healthy(std::chrono::seconds limit) const {
    httplib::Client client("127.0.0.1", port_);
    client.set_connection_timeout(1);
    for (auto end = std::chrono::steady_clock::now() + limit; std::chrono::steady_clock::now() < end;) {
      if (auto answer = client.Get("/api/health"); answer && answer->status == 200) return true;
      std::this_thread::sleep_for(200ms);
    }
    return false;
  }

  // The campaigns the server lists (with the token).
  nlohmann::json campaigns() const {
    httplib::Client client("127.0.0.1", port_);
    auto answer = client.Get("/api/campaigns", {{"Authorization", std::string("Bearer ") + kToken}});
    return answer && answer->status == 200 ? nlohmann::json::parse(answer->body) : nlohmann::json();
  }

  // SIGTERM, then the exit code (128 + signal if killed; -1 if still alive after the limit).
  int terminate(std::chrono::seconds limit) {
    kill(pid_, SIGTERM);
    for (auto end = std::chrono::steady_clock::now() + limit; std::chrono::steady_clock::now() < end;) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(100ms);
    }
    return -1;
  }

 private:
  fs::path dir_;
  int port_;
  pid_t pid_ = -1;
};

TEST(SlowDashboardBrowser, RealServerAndCampaignDrawTheFiguresLiveAndStopCleanly) {
  const fs::path source = GRANULAR_SOURCE_DIR;
  const fs::path web = source / "web";
  if (std::string missing = missing_browser_tools(web); !missing.empty())
    GTEST_SKIP() << missing << " is missing: run scripts/setup.sh";

  const fs::path dir = fs::temp_directory_path() / ("granular_dashboard_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.json") << kSweep;
  const fs::path screenshot = fs::path(GRANULAR_BINARY).parent_path().parent_path() / "dashboard.png";

  {
    Server server(dir, free_port());
    ASSERT_TRUE(server.started()) << "cannot start " << GRANULAR_BINARY;
    ASSERT_TRUE(server.wait_until_healthy(30s)) << server.log();
    nlohmann::json campaigns = server.campaigns();
    ASSERT_TRUE(campaigns.is_array() && campaigns.size() == 1) << campaigns.dump() << "\n" << server.log();
    nlohmann::json id = campaigns[0]["id"];
    std::string campaign = id.is_string() ? id.get<std::string>() : id.dump();

    auto browser = granular::process::run({{"node", (web / "tests" / "dashboard.test.mjs").string(), server.url(), kToken},
                                 "",
                                 {{"CAMPAIGN", campaign}, {"SCREENSHOT", screenshot.string()},
                                  {"TIMEOUT_S", "300"}, {"STEADY_TEST_OFF", "1"}},  // kSweep: max_transient_strain 0
                                 std::chrono::milliseconds(420s)});
    EXPECT_EQ(browser.exit_code, 0) << (browser.timed_out ? "timed out\n" : "") << browser.standard_output
                                    << browser.standard_error << "\nserver log:\n" << server.log();
    std::cout << browser.standard_output;
    EXPECT_TRUE(fs::exists(screenshot)) << screenshot;

    // The campaign the page followed moved on while it was drawn: runs finished.
    nlohmann::json after = server.campaigns();
    ASSERT_TRUE(after.is_array() && after.size() == 1) << after.dump();
    EXPECT_GT(after[0]["progress"]["converged"].get<int>() + after[0]["progress"]["unconverged"].get<int>(), 0)
        << after.dump();

    EXPECT_EQ(server.terminate(60s), 0) << server.log();
    EXPECT_NE(server.log().find("stopped cleanly"), std::string::npos) << server.log();
  }

  // The dashboard's unit tests without a browser: the figures' data reduction and the
  // refinement panel.
  for (const char* unit : {"figures.test.mjs", "refine.test.mjs"}) {
    auto figures = granular::process::run(
        {{"node", "--test", (web / "tests" / unit).string()}, "", {{"GRANULAR", GRANULAR_BINARY}}, 120000ms});
    EXPECT_EQ(figures.exit_code, 0) << unit << ": " << figures.standard_output << figures.standard_error;
  }

  fs::remove_all(dir);
}

// A refined campaign as the store holds it after two refinement rounds, written through the
// store's own API with synthetic results (bench/synthetic_campaigns.hpp: δZ = −2/√S + 4·I^0.6,
// which crosses 0 at I* ≈ 0.0068 for S 100) and decided by the real planner
// (refinement::refine_round): the grid's two runs bracket the isostatic line, the first added
// run narrows the bracket and has finished, the second is pending. Returns the campaign's id.
std::int64_t seed_refined_campaign(const std::string& db) {
  const char* sweep = R"({"name": "refined-browser", "grid": {"S": [100], "I": [0.001, 0.1], "mu_p": [0.4]},
    "system": {"grains": 150, "height": 12, "seed": 5},
    "refine": {"budget_core_hours": 100, "targets": [{"line": "isostatic", "precision": 0.001}],
               "bounds": {"I": [0.0005, 0.2]}}})";
  auto store = granular::store::Store::open(db);
  const auto spec = granular::sweeps::parse_sweep(sweep);
  const std::int64_t id = store.create_campaign(spec.name, spec.definition, spec.runs).id;
  std::mt19937_64 random(11);
  const auto finish_all = [&] {
    granular::store::ClaimRequest claim;
    claim.worker = "synthetic";
    claim.campaign = id;
    while (auto run = store.claim_next_run(claim)) {
      auto results = granular::bench::synthetic_results(run->parameters, random);
      results.status = granular::engine::RunStatus::converged;  // (no random failures here)
      results.dZ_bulk = results.dZ;                             // the count the line uses
      // I measured exactly: with its synthetic 1 % noise the planner would stall on the measured
      // I's noise (a precision of 0.001 cannot be met) instead of narrowing the bracket.
      results.I.error = 0;
      store.finish_run(run->lease, results);
    }
  };
  finish_all();
  EXPECT_EQ(granular::refinement::refine_round(store, id, spec).added.run_ids.size(), 1u);
  finish_all();
  EXPECT_EQ(granular::refinement::refine_round(store, id, spec).added.run_ids.size(), 1u);
  return id;
}

// The dashboard of a refined campaign (issue 25): Fig. 5 carries each target crossing's bracket
// and its located I*, its caption names the runs the refinement added, and the grid marks them
// with why (web/tests/refined_campaign.test.mjs), against the real `serve` with no workers (the
// campaign stays as written).
TEST(SlowDashboardBrowser, ARefinedCampaignDrawsItsBracketsAndMarksTheRunsItAdded) {
  const fs::path web = fs::path(GRANULAR_SOURCE_DIR) / "web";
  if (std::string missing = missing_browser_tools(web); !missing.empty())
    GTEST_SKIP() << missing << " is missing: run scripts/setup.sh";
  const fs::path dir = fs::temp_directory_path() / ("granular_refined_dashboard_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::int64_t id = seed_refined_campaign((dir / "refined.db").string());

  const int port = free_port();
  const pid_t server = e2e_process::spawn({"serve", "--db", (dir / "refined.db").string(), "--port", std::to_string(port),
                                           "--jobs", "0", "--token", kToken},
                                          (dir / "serve.out").string(), (dir / "serve.err").string());
  httplib::Client client("127.0.0.1", port);
  bool healthy = false;
  for (int k = 0; k < 150 && !healthy; ++k) {
    auto answer = client.Get("/api/health");
    healthy = answer && answer->status == 200;
    if (!healthy) std::this_thread::sleep_for(200ms);
  }
  ASSERT_TRUE(healthy) << e2e_process::slurp(dir / "serve.err");
  // What the page draws, as served: the column's bracket about I*, and the runs' decisions.
  const httplib::Headers auth = {{"Authorization", std::string("Bearer ") + kToken}};
  auto answer = client.Get("/api/campaigns/" + std::to_string(id), auth);
  ASSERT_TRUE(answer && answer->status == 200);
  const nlohmann::json refine = nlohmann::json::parse(answer->body)["refine"];
  const nlohmann::json& column = refine["targets"][0]["columns"][0];
  ASSERT_TRUE(column["I_low"].is_number() && column["I_high"].is_number()) << refine.dump();
  EXPECT_LT(column["I_low"].get<double>(), column["I_star"].get<double>()) << refine.dump();
  EXPECT_LT(column["I_star"].get<double>(), column["I_high"].get<double>()) << refine.dump();
  EXPECT_GT(column["I_err"].get<double>(), 0) << refine.dump();
  ASSERT_EQ(refine["added_runs"].size(), 2u) << refine.dump();
  EXPECT_EQ(refine["added_runs"][0]["target"], "isostatic") << refine.dump();

  const char* screenshot = std::getenv("REFINED_SCREENSHOT");  // e.g. for docs/results/refinement.md
  auto browser = granular::process::run(
      {{"node", (web / "tests" / "refined_campaign.test.mjs").string(), "http://127.0.0.1:" + std::to_string(port),
        kToken, std::to_string(id)},
       "",
       {{"SCREENSHOT", screenshot ? screenshot : ""}},
       std::chrono::milliseconds(120s)});
  EXPECT_EQ(browser.exit_code, 0) << (browser.timed_out ? "timed out\n" : "") << browser.standard_output
                                  << browser.standard_error;
  std::cout << browser.standard_output;
  kill(server, SIGTERM);
  EXPECT_EQ(e2e_process::wait_at_most(server, 60s), std::optional<int>(0)) << e2e_process::slurp(dir / "serve.err");
  fs::remove_all(dir);
}

}  // namespace
