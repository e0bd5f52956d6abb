// `granular analyse` as the results pages use it: on a committed store (the δH campaigns,
// docs/results/data/dH_wall_mass/dh.db.gz), its fits and crossovers are exactly what the real
// server answers on GET /fits and /crossovers; a seed reading changes the fits of its statistic
// and nothing else; --with joins a second campaign's runs; bad flags exit 2 naming the flag.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "server/subprocess.hpp"
#include "tests/e2e/process.hpp"
#include "tests/e2e/worker_harness.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

granular::process::Result granular_run(std::vector<std::string> arguments) {
  granular::process::Request request;
  request.argv = {GRANULAR_BINARY};
  request.argv.insert(request.argv.end(), arguments.begin(), arguments.end());
  request.timeout = std::chrono::minutes(2);
  return granular::process::run(request);
}

class AnalyseCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("granular_analyse_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    db_ = (dir_ / "dh.db").string();
    granular::process::Request gunzip;
    gunzip.argv = {"/bin/sh", "-c",
                   "gzip -dc '" GRANULAR_SOURCE_DIR
                   "/docs/results/data/dH_wall_mass/dh.db.gz' > '" +
                       db_ + "'"};
    ASSERT_EQ(granular::process::run(gunzip).exit_code, 0);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  json analyse(std::vector<std::string> extra) {
    std::vector<std::string> arguments{"analyse", "--db", db_, "--campaign", "dH_wall_mass_1"};
    arguments.insert(arguments.end(), extra.begin(), extra.end());
    const auto result = granular_run(arguments);
    EXPECT_EQ(result.exit_code, 0) << result.standard_error;
    return result.exit_code == 0 ? json::parse(result.standard_output) : json();
  }
  fs::path dir_;
  std::string db_;
};

TEST_F(AnalyseCommand, GivesExactlyWhatTheServerAnswers) {
  const int port = worker_harness::free_port();
  const pid_t server =
      e2e_process::spawn({"serve", "--db", db_, "--port", std::to_string(port), "--jobs", "0"},
                         (dir_ / "serve.out").string(), (dir_ / "serve.err").string());
  httplib::Client client("127.0.0.1", port);
  bool up = false;
  for (int poll = 0; poll < 200 && !up; ++poll) {
    auto health = client.Get("/api/health");
    up = health && health->status == 200;
    if (!up) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(up) << e2e_process::slurp((dir_ / "serve.err").string());
  auto fits = client.Get("/api/campaigns/dH_wall_mass_1/fits");
  auto crossovers = client.Get("/api/campaigns/dH_wall_mass_1/crossovers");
  kill(server, SIGTERM);
  e2e_process::wait_for(server);
  ASSERT_TRUE(fits && fits->status == 200 && crossovers && crossovers->status == 200);

  const json ours = analyse({});
  EXPECT_EQ(ours["fits"], json::parse(fits->body));
  EXPECT_EQ(ours["crossovers"], json::parse(crossovers->body));
  ASSERT_EQ(ours["sources"].size(), 1u);
  EXPECT_GT(ours["sources"][0]["runs"].get<int>(), 0);
}

TEST_F(AnalyseCommand, AReadingChangesItsStatisticsFitsAndNothingElse) {
  const json ours = analyse({});
  const json cell = analyse({"--reading", "phi=phi_cell"});
  EXPECT_EQ(cell["readings"], json::array({"phi=phi_cell"}));
  const json& a = ours["fits"]["by_mu_p"][0];
  const json& b = cell["fits"]["by_mu_p"][0];
  EXPECT_EQ(a["mu_I"], b["mu_I"]);
  EXPECT_EQ(a["dZ_I"], b["dZ_I"]);
  EXPECT_NE(a["phi_I"], b["phi_I"]) << "the whole cell's phi gave the bulk's fits";
}

TEST_F(AnalyseCommand, WithJoinsAnotherCampaignsRunsOnce) {
  const json one = analyse({});
  const json two = analyse({"--with", db_ + ":dH_wall_mass_10," + db_ + ":dH_wall_mass_1"});
  ASSERT_EQ(two["sources"].size(), 3u);
  const int first = two["sources"][0]["runs"].get<int>();
  EXPECT_EQ(first, one["sources"][0]["runs"].get<int>());
  EXPECT_GT(two["sources"][1]["runs"].get<int>(), 0);
  EXPECT_EQ(two["sources"][2]["runs"].get<int>(), 0) << "a run counted twice";
  EXPECT_EQ(two["fits"]["runs"].get<int>(), first + two["sources"][1]["runs"].get<int>());
}

TEST_F(AnalyseCommand, AnIRangeKeepsTheRunsOfThoseTargetsOnly) {
  const json all = analyse({});
  const json low = analyse({"--I-range", "0.001:0.01"});
  EXPECT_EQ(low["I_range"], json::array({0.001, 0.01}));
  const int kept = low["sources"][0]["runs"].get<int>();
  EXPECT_GT(kept, 0);
  EXPECT_LT(kept, all["sources"][0]["runs"].get<int>());
  for (const json& group : low["fits"]["by_mu_p"])
    for (const json& row : group["mu_I"]["per_S"]) EXPECT_LE(row["runs"].get<int>(), kept);
}

// --no-gamma-pdf leaves the Γ̇ p.d.f.s out: no Fig. 3 fits and no tails line; every other fit and
// line is the same.
TEST_F(AnalyseCommand, WithoutTheGammaPdfsOnlyTheirFitsAndTheTailsLineGo) {
  const json all = analyse({});
  const json without = analyse({"--no-gamma-pdf"});
  const json& a = all["fits"]["by_mu_p"][0];
  const json& b = without["fits"]["by_mu_p"][0];
  ASSERT_FALSE(a["gamma_pdf"].empty());
  EXPECT_TRUE(b["gamma_pdf"].empty());
  for (const char* fit : {"mu_I", "phi_I", "dZ_I", "dEk_I"}) EXPECT_EQ(a[fit], b[fit]) << fit;
  const json& lines_all = all["crossovers"]["by_mu_p"][0]["lines"];
  const json& lines_without = without["crossovers"]["by_mu_p"][0]["lines"];
  ASSERT_EQ(lines_all.size(), lines_without.size());
  for (std::size_t k = 0; k < lines_all.size(); ++k) {
    if (lines_all[k]["name"] == "gamma_tails")
      EXPECT_TRUE(lines_without[k]["points"].empty()) << lines_without[k];
    else
      EXPECT_EQ(lines_all[k], lines_without[k]) << lines_all[k]["name"];
  }
}

TEST_F(AnalyseCommand, BadFlagsExitTwoNamingTheFlag) {
  auto unknown = granular_run(
      {"analyse", "--db", db_, "--campaign", "dH_wall_mass_1", "--reading", "phi=phi_bulk"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.standard_error.find("--reading phi=phi_bulk"), std::string::npos)
      << unknown.standard_error;
  auto no_campaign = granular_run({"analyse", "--db", db_, "--campaign", "nope"});
  EXPECT_EQ(no_campaign.exit_code, 2);
  EXPECT_NE(no_campaign.standard_error.find("nope"), std::string::npos)
      << no_campaign.standard_error;
  auto bad_with = granular_run(
      {"analyse", "--db", db_, "--campaign", "dH_wall_mass_1", "--with", "just-a-file"});
  EXPECT_EQ(bad_with.exit_code, 2);
  EXPECT_NE(bad_with.standard_error.find("--with just-a-file"), std::string::npos)
      << bad_with.standard_error;
  for (const char* range : {"0.1:0.01", "0:0.1", "0.1", "a:b"}) {
    auto bad_range =
        granular_run({"analyse", "--db", db_, "--campaign", "dH_wall_mass_1", "--I-range", range});
    EXPECT_EQ(bad_range.exit_code, 2) << range;
    EXPECT_NE(bad_range.standard_error.find(std::string("--I-range ") + range), std::string::npos)
        << bad_range.standard_error;
  }
  auto help = granular_run({"analyse", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.standard_output.find("--reading"), std::string::npos);
}

}  // namespace
