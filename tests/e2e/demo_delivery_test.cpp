// The demo measures what it says (issue 21, item 11; issue 22, item 5): sweeps/examples/demo.json,
// the campaign scripts/start.sh serves to a new user, run whole through the real binary and store,
// delivers every one of its 16 runs' target I within 5 % (engine ≤ 9 turned the rate hold off with
// the steady-state test, and 10 of its 16 runs measured 16–34 % off; engine 10 delivered 15 of 16).
// Every setting is taken from the file itself, so that the test follows the demo as it changes;
// every run must also measure (no run ends with nothing). About 40 s on 2 cores.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include "tests/e2e/process.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using e2e_process::slurp;
using e2e_process::spawn;
using e2e_process::wait_for;

TEST(SlowDemo, EveryRunOfTheDemoDeliversItsTargetIWithinFivePercent) {
  const fs::path dir = fs::temp_directory_path() / ("granular_demo_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  json sweep = json::parse(slurp(std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/demo.json"));
  ASSERT_EQ(sweep.at("name"), "demo");
  std::ofstream(dir / "sweep.json") << sweep.dump(2);
  const std::string db = (dir / "demo.db").string();
  ASSERT_EQ(wait_for(spawn({"run", (dir / "sweep.json").string(), "--db", db, "--jobs", "2"},
                           (dir / "run.out").string(), (dir / "run.err").string())),
            0)
      << slurp((dir / "run.err").string());
  ASSERT_EQ(wait_for(spawn({"export", "--db", db, "--campaign", "demo", "--format", "json"},
                           (dir / "export.json").string(), (dir / "export.err").string())),
            0)
      << slurp((dir / "export.err").string());
  const json runs = json::parse(slurp((dir / "export.json").string()));
  ASSERT_EQ(runs.size(), 16u);
  for (const json& run : runs) {
    const std::string point = "S " + run["S"].dump() + ", I " + run["I_target"].dump() + ", mu_p " +
                              run["mu_p"].dump() + ": " + run["message"].get<std::string>();
    ASSERT_TRUE(run["I"].is_number()) << point << " measured nothing";
    const double target = run["I_target"].get<double>(), measured = run["I"].get<double>();
    const double delivered = measured / target - 1;
    EXPECT_LT(std::abs(delivered), 0.05) << point << ": measured I " << measured << " +- " << run["I_err"] << " ("
                                         << 100 * delivered << " %)";
  }
  fs::remove_all(dir);
}

}  // namespace
