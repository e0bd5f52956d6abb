// The campaign page of a 720-run campaign in headless Chromium against the real `granular
// serve` (no workers, so the campaign stays as written): the page draws every run, and an idle
// poll is one conditional request answered 304 without a body (web/tests/campaign_page.test.mjs).
// The store is filled through its own API with bench/synthetic_campaigns.hpp. Skipped only when
// node, Chromium or web/node_modules is missing (scripts/setup.sh installs them).
#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "bench/synthetic_campaigns.hpp"
#include "process.hpp"
#include "server/subprocess.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr const char* kToken = "campaign-page-token";

TEST(SlowCampaignPageBrowser, A720RunCampaignPaintsAndItsIdlePollIsOne304) {
  const fs::path web = fs::path(GRANULAR_SOURCE_DIR) / "web";
  if (granular::process::run({{"node", "--version"}, "", {}, 10000ms}).exit_code != 0) GTEST_SKIP() << "node is missing";
  const char* chromium = std::getenv("CHROMIUM");
  if (!fs::exists(chromium ? chromium : "/usr/bin/chromium")) GTEST_SKIP() << "chromium is missing";
  if (!fs::exists(web / "node_modules" / "playwright-core") || !fs::exists(web / "node_modules" / "plotly.js-dist-min"))
    GTEST_SKIP() << "web/node_modules is missing: run scripts/setup.sh";

  const fs::path dir = fs::temp_directory_path() / ("granular_campaign_page_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db = (dir / "synthetic.db").string();
  std::int64_t id = 0;
  {
    auto store = granular::store::Store::open(db);
    std::mt19937_64 random(7);
    id = granular::bench::fill_synthetic_campaign(store, {6, 20, 6, "synthetic-720"}, random);
    ASSERT_EQ(store.find_campaign(id)->progress.total, 720);
  }

  const int port = 20000 + getpid() % 20000;
  pid_t server = e2e_process::spawn({"serve", "--db", db, "--port", std::to_string(port), "--jobs", "0", "--token", kToken},
                                    (dir / "serve.out").string(), (dir / "serve.err").string());
  bool healthy = false;
  {
    httplib::Client client("127.0.0.1", port);
    for (int k = 0; k < 150 && !healthy; ++k) {
      auto answer = client.Get("/api/health");
      healthy = answer && answer->status == 200;
      if (!healthy) std::this_thread::sleep_for(200ms);
    }
  }
  ASSERT_TRUE(healthy) << e2e_process::slurp(dir / "serve.err");

  auto browser = granular::process::run(
      {{"node", (web / "tests" / "campaign_page.test.mjs").string(), "http://127.0.0.1:" + std::to_string(port), kToken,
        std::to_string(id)},
       "",
       {},
       std::chrono::milliseconds(180s)});
  EXPECT_EQ(browser.exit_code, 0) << (browser.timed_out ? "timed out\n" : "") << browser.standard_output
                                  << browser.standard_error;
  std::cout << browser.standard_output;

  kill(server, SIGTERM);
  EXPECT_EQ(e2e_process::wait_at_most(server, 60s), std::optional<int>(0)) << e2e_process::slurp(dir / "serve.err");
  fs::remove_all(dir);
}

}  // namespace
