// `granular slurm submit` from the outside: the dry-run script and the refusals of bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "server/subprocess.hpp"

namespace granular {
namespace {

process::Result granular_slurm(std::vector<std::string> arguments,
                               std::vector<std::pair<std::string, std::string>> environment = {}) {
  arguments.insert(arguments.begin(), {GRANULAR_BINARY, "slurm"});
  return process::run({arguments, "", environment, std::chrono::seconds(30)});
}

const std::vector<std::string> kValid = {"submit", "--server", "http://127.0.0.1:8080", "--token", "tok",
                                         "--workers", "2", "--dry-run"};

std::vector<std::string> with(std::vector<std::string> base, std::vector<std::string> more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

TEST(SlurmSubmitCommand, DryRunPrintsTheScriptForThisBinary) {
  process::Result result = granular_slurm(with(kValid, {"--time", "02:00:00", "--jobs", "3", "--logs", "/tmp/wl"}));
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  const std::string& script = result.standard_output;
  std::string binary = std::filesystem::canonical(GRANULAR_BINARY).string();
  EXPECT_NE(script.find("\nexec '" + binary + "' worker --server 'http://127.0.0.1:8080' --jobs 3\n"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("\n#SBATCH --array=0-1\n"), std::string::npos) << script;
  EXPECT_NE(script.find("\n#SBATCH --time=02:00:00\n"), std::string::npos) << script;
  EXPECT_NE(script.find("\n#SBATCH --output=/tmp/wl/granular-worker-%A_%a.out\n"), std::string::npos) << script;
  EXPECT_NE(script.find("\nexport GRANULAR_TOKEN='tok'\n"), std::string::npos) << script;
  EXPECT_FALSE(std::filesystem::exists("/tmp/wl")) << "a dry run creates nothing";
}

TEST(SlurmSubmitCommand, TheTokenMayComeFromTheEnvironment) {
  process::Result result = granular_slurm({"submit", "--server", "http://h:1", "--workers", "1", "--dry-run"},
                                          {{"GRANULAR_TOKEN", "from-env"}});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  EXPECT_NE(result.standard_output.find("export GRANULAR_TOKEN='from-env'"), std::string::npos);
}

TEST(SlurmSubmitCommand, BadInputExits2NamingTheFlagAndRule) {
  struct Case {
    std::vector<std::string> arguments;
    std::string message;
  };
  const std::vector<Case> cases = {
      {with(kValid, {"--workers", "0"}), "--workers 0: must be >= 1"},
      {with(kValid, {"--workers", "two"}), "--workers two: not an integer"},
      {with(kValid, {"--time", "25:61:00"}), "--time 25:61:00: not HH:MM:SS"},
      {with(kValid, {"--time", "00:00:30"}), "--time 00:00:30: must be longer than 60 s"},
      {with(kValid, {"--jobs", "0"}), "--jobs 0: must be >= 1"},
      {with(kValid, {"--partition", "a b"}), "--partition 'a b': must not contain spaces"},
      {with(kValid, {"--server", "login1:8080"}), "--server login1:8080: must be an http:// or https:// URL"},
      {{"submit", "--server", "http://h:1", "--token", "t", "--dry-run"}, "--workers: required"},
      {{"submit", "--token", "t", "--workers", "1", "--dry-run"}, "--server: required"},
      {{"submit", "--server", "http://h:1", "--workers", "1", "--dry-run"}, "--token: required"},
      {with(kValid, {"--worker", "3"}), "--worker: unknown option (did you mean --workers?)"},
      {{"sumbit"}, "sumbit: unknown command"},
  };
  for (const auto& c : cases) {
    // An empty GRANULAR_TOKEN: the token must not sneak in from the test's environment.
    process::Result result = granular_slurm(c.arguments, {{"GRANULAR_TOKEN", ""}});
    EXPECT_EQ(result.exit_code, 2) << c.message;
    EXPECT_NE(result.standard_error.find(c.message), std::string::npos)
        << "expected '" << c.message << "' in: " << result.standard_error;
    EXPECT_EQ(result.standard_output, "") << c.message;
  }
}

TEST(SlurmSubmitCommand, HelpDocumentsTheTokenVariable) {
  process::Result result = granular_slurm({"submit", "--help"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.standard_output.find("GRANULAR_TOKEN"), std::string::npos);
  EXPECT_NE(result.standard_output.find("--workers"), std::string::npos);
}

}  // namespace
}  // namespace granular
