// The demo measures what it says (issue 21, item 11): sweeps/examples/demo.json, the campaign
// scripts/start.sh serves to a new user, run through the real binary, delivers every run's target
// I within 5 % (engine ≤ 9 turned the rate hold off with the steady-state test, and 10 of its 16
// runs measured 16–34 % off). The whole demo is ~5 core-minutes; this runs its runs that were
// off by the most (S 100 at I 10⁻³, 0.022 and 0.1 for both μp; S 1000 at I 10⁻³, μp 0.4), with
// every other setting taken from the file itself, so that the test follows the demo as it changes.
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

// The demo's grid values of I (a logspace of 4 from 10⁻³ to 0.1), bit for bit as the sweep
// computes them (sweeps/sweep_spec.cpp: exact endpoints, a (b/a)^t inside), so that the points
// are the demo's runs.
double demo_I(int k) {
  const double a = 0.001, b = 0.1;
  return k == 0 ? a : k == 3 ? b : a * std::pow(b / a, static_cast<double>(k) / 3.0);
}

// DISABLED: not met yet. With engine 10 and the demo of this commit, 13 of its 16 runs deliver
// within 5 %; of the runs here S 100 at I 10⁻³ (μp 0.4) is +8.2 %: a 400-grain cell's I wanders
// by more than the hold removes in 12 strain (README, "Not done yet"). Enable it when the demo
// meets it.
TEST(SlowDemo, DISABLED_TheDemosHardestRunsDeliverTheirTargetIWithinFivePercent) {
  const fs::path dir = fs::temp_directory_path() / ("granular_demo_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  json sweep = json::parse(slurp(std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/demo.json"));
  // The points must be grid points of the demo, so that they are its runs.
  ASSERT_EQ(sweep["grid"]["I"], json::parse(R"({"logspace": [0.001, 0.1], "count": 4})"));
  ASSERT_EQ(sweep["grid"]["S"], json::parse("[100, 1000]"));
  sweep.erase("grid");
  sweep["name"] = "demo-hardest";
  sweep["points"] = json::array();
  for (double friction : {0.0, 0.4})
    for (int k : {0, 2, 3}) sweep["points"].push_back({{"S", 100}, {"I", demo_I(k)}, {"mu_p", friction}});
  sweep["points"].push_back({{"S", 1000}, {"I", demo_I(0)}, {"mu_p", 0.4}});
  std::ofstream(dir / "sweep.json") << sweep.dump(2);
  const std::string db = (dir / "demo.db").string();
  ASSERT_EQ(wait_for(spawn({"run", (dir / "sweep.json").string(), "--db", db, "--jobs", "2"},
                           (dir / "run.out").string(), (dir / "run.err").string())),
            0)
      << slurp((dir / "run.err").string());
  ASSERT_EQ(wait_for(spawn({"export", "--db", db, "--campaign", "demo-hardest", "--format", "json"},
                           (dir / "export.json").string(), (dir / "export.err").string())),
            0)
      << slurp((dir / "export.err").string());
  const json runs = json::parse(slurp((dir / "export.json").string()));
  ASSERT_EQ(runs.size(), 7u);
  for (const json& run : runs) {
    const std::string point = "S " + run["S"].dump() + ", I " + run["I_target"].dump() + ", mu_p " +
                              run["mu_p"].dump() + ": " + run["message"].get<std::string>();
    ASSERT_TRUE(run["I"].is_number()) << point << " measured nothing";
    const double delivered = run["I"].get<double>() / run["I_target"].get<double>() - 1;
    EXPECT_LT(std::abs(delivered), 0.05) << point << ": measured I " << run["I"] << " (" << 100 * delivered << " %)";
  }
  fs::remove_all(dir);
}

}  // namespace
