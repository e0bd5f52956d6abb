// Hostile input against the real binary and the real server (issue 21): a sweep nested 70 000
// levels deep, /dev/zero and an oversized file as sweeps, meaningless numbers, every command's
// --help, a wrong --web, an --extend-max-strain that would lower; and the same deep body, an
// oversized one and a form-typed one POSTed to a running `serve`, which keeps answering.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "server/subprocess.hpp"
#include "tests/e2e/worker_harness.hpp"

namespace {

using nlohmann::json;
using worker_harness::Server;
using worker_harness::Workspace;

granular::process::Result granular_command(std::vector<std::string> arguments) {
  granular::process::Request request;
  request.argv = {GRANULAR_BINARY};
  request.argv.insert(request.argv.end(), arguments.begin(), arguments.end());
  request.timeout = std::chrono::seconds(60);
  return granular::process::run(request);
}

// The command must end within `limit`, exit 2 and say `message` on stderr.
void expect_refused(const std::vector<std::string>& arguments, const std::string& message,
                    std::chrono::seconds limit = std::chrono::seconds(5)) {
  const auto start = std::chrono::steady_clock::now();
  const auto result = granular_command(arguments);
  EXPECT_LT(std::chrono::steady_clock::now() - start, limit) << arguments.back();
  EXPECT_EQ(result.exit_code, 2) << result.standard_error;
  EXPECT_NE(result.standard_error.find(message), std::string::npos)
      << "wanted \"" << message << "\" in: " << result.standard_error;
}

TEST(HostileInput, PlanRefusesASeventyThousandLevelDeepSweepWithoutCrashing) {
  Workspace w;
  std::ofstream(w.path("deep.json"))
      << "{\"grid\":" << std::string(70000, '[') << std::string(70000, ']') << "}";
  expect_refused({"plan", w.path("deep.json")}, "nested deeper than 64 levels");
  expect_refused({"run", w.path("deep.json"), "--db", w.path("deep.db")},
                 "nested deeper than 64 levels");
  EXPECT_FALSE(std::filesystem::exists(w.path("deep.db")));
}

TEST(HostileInput, PlanRefusesDevicesDirectoriesAndOversizedFilesQuickly) {
  expect_refused({"plan", "/dev/zero"}, "/dev/zero: is not a regular file");
  Workspace w;
  expect_refused({"plan", w.path("")}, "is a directory");
  {
    std::ofstream big(w.path("big.json"));
    big << worker_harness::kSweep << std::string(5 << 20, ' ');
  }
  expect_refused({"plan", w.path("big.json")}, "more than the limit of 4194304 bytes");
}

TEST(HostileInput, PlanRefusesMeaninglessNumbersAndDuplicateKeys) {
  Workspace w;
  const auto refused = [&](const std::string& sweep, const std::string& message) {
    std::ofstream(w.path("bad.json")) << sweep;
    expect_refused({"plan", w.path("bad.json")}, message);
  };
  refused(R"({"grid": {"S": [1e300], "I": [0.01], "mu_p": [0]}})",
          "/grid/S/0: 1e+300 must be in [1, 1e+07]");
  refused(
      R"({"grid": {"S": [100], "I": [0.01], "mu_p": [0]}, "measure": {"sample_strain": 1e-300}})",
      "/measure/sample_strain: 1e-300 must be >= 1e-06");
  refused(R"({"grid": {"S": [100], "I": [0.01], "mu_p": [0], "I": [0.1]}})",
          "/grid/I: duplicate key");
  refused(R"({"name": "a\nb", "grid": {"S": [100], "I": [0.01], "mu_p": [0]}})",
          "/name: \"a\\nb\" must be printable");
}

TEST(HostileInput, EveryCommandsUsageLineNamesEveryOptionItsHelpLists) {
  for (const std::string command :
       {"serve", "run", "worker", "plan", "export", "campaigns", "slurm"}) {
    std::vector<std::string> arguments = {command, "--help"};
    if (command == "slurm") arguments = {"slurm", "submit", "--help"};
    const auto result = granular_command(arguments);
    ASSERT_EQ(result.exit_code, 0) << command << ": " << result.standard_error;
    const std::string& help = result.standard_output;
    const std::string usage = help.substr(0, help.find("\n\n"));
    const std::string options = help.substr(help.find("\noptions:\n"));
    std::set<std::string> listed;
    const std::regex option_line(R"(\n  --([a-z0-9-]+))");
    for (auto it = std::sregex_iterator(options.begin(), options.end(), option_line);
         it != std::sregex_iterator(); ++it)
      listed.insert((*it)[1]);
    listed.erase("help");
    EXPECT_FALSE(listed.empty()) << command;
    for (const std::string& option : listed)
      EXPECT_NE(usage.find("--" + option), std::string::npos)
          << command << " --help: usage omits --" << option << "\n"
          << usage;
  }
  const std::string serve_help = granular_command({"serve", "--help"}).standard_output;
  for (const char* option :
       {"--web", "--checkpoint-seconds", "--lease-seconds", "--sweep", "--token"})
    EXPECT_NE(serve_help.find(option), std::string::npos) << option;
}

TEST(HostileInput, ServeWithAWebFolderThatDoesNotExistSaysSo) {
  Workspace w;
  expect_refused({"serve", "--db", w.path("s.db"), "--port",
                  std::to_string(worker_harness::free_port()), "--web", "/nonexistent"},
                 "--web /nonexistent: no such directory");
}

TEST(HostileInput, ExtendMaxStrainBelowTheCampaignsIsAnError) {
  Workspace w;  // its sweep has max_strain 15
  expect_refused({"run", w.sweep(), "--db", w.path("x.db"), "--extend-max-strain", "4"},
                 "--extend-max-strain 4: must be above the campaign's max_strain 15");
}

TEST(HostileInput, TheServerRefusesDeepOversizedAndEmptyBodiesAndKeepsServing) {
  Workspace w;
  Server server(w, 60);
  httplib::Client client(server.url());
  client.set_bearer_token_auth(worker_harness::kToken);
  const std::string deep = "{\"grid\":" + std::string(70000, '[') + std::string(70000, ']') + "}";
  auto answer = client.Post("/api/campaigns", deep, "application/json");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 400);
  EXPECT_NE(answer->body.find("nested deeper than 64 levels"), std::string::npos) << answer->body;

  json sweep = json::parse(worker_harness::kSweep);
  sweep["name"] = "padded";
  sweep["comment"] = std::string(5 << 20, 'x');
  answer = client.Post("/api/campaigns", sweep.dump(), "application/json");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 413);
  EXPECT_NE(answer->body.find("more than the limit of 4194304"), std::string::npos)
      << answer->body.substr(0, 300);

  // curl --data-binary @sweep.json: a form content type, 20 kB
  sweep["comment"] = std::string(20000, 'x');
  answer = client.Post("/api/campaigns", sweep.dump(), "application/x-www-form-urlencoded");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 201) << answer->body;

  answer = client.Post("/api/campaigns", "", "application/json");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 400);
  EXPECT_NE(answer->body.find("empty body: expected a JSON sweep"), std::string::npos)
      << answer->body;

  EXPECT_EQ(server.get("/api/health")["status"], "ok");
  EXPECT_EQ(server.get("/api/campaigns").size(), 2u);  // the --sweep one and the form-typed one
  EXPECT_EQ(server.stop(), 0) << e2e_process::slurp(w.path("serve.err"));
}

}  // namespace
