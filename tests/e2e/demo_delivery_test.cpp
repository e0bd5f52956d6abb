// The demo measures what it says (issue 21, item 11): sweeps/examples/demo.json, the campaign
// scripts/start.sh serves to a new user, run through the real binary, delivers every run's target
// I (engine ≤ 9 turned the rate hold off with the steady-state test, and 10 of its 16 runs
// measured 16–34 % off). The rule: within 5 %, or, for a run that did not reach that precision,
// within 2 of its own standard errors of I (a 400-grain cell's I wanders by tens of percent per
// strain at I 0.01; the demo's 16 runs: 15 within 5 %, S 100, I 0.01, μp 0.4 +6.8 ± 7.3 %). This
// runs the demo's lowest I, where that is hardest (S 100 and 1000 × both μp at I 0.01, and S 100,
// I 0.027, μp 0.4), with every other setting taken from the file itself, so that the test follows
// the demo as it changes. About a minute on 2 cores.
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

// The demo's grid values of I (a logspace of 4 from 0.01 to 0.2), bit for bit as the sweep
// computes them (sweeps/sweep_spec.cpp: exact endpoints, a (b/a)^t inside), so that the points
// are the demo's runs.
double demo_I(int k) {
  const double a = 0.01, b = 0.2;
  return k == 0 ? a : k == 3 ? b : a * std::pow(b / a, static_cast<double>(k) / 3.0);
}

TEST(SlowDemo, TheDemosHardestRunsDeliverTheirTargetI) {
  const fs::path dir = fs::temp_directory_path() / ("granular_demo_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  json sweep = json::parse(slurp(std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/demo.json"));
  // The points must be grid points of the demo, so that they are its runs.
  ASSERT_EQ(sweep["grid"]["I"], json::parse(R"({"logspace": [0.01, 0.2], "count": 4})"));
  ASSERT_EQ(sweep["grid"]["S"], json::parse("[100, 1000]"));
  sweep.erase("grid");
  sweep["name"] = "demo-hardest";
  sweep["points"] = json::array();
  for (double stiffness : {100, 1000})
    for (double friction : {0.0, 0.4}) sweep["points"].push_back({{"S", stiffness}, {"I", demo_I(0)}, {"mu_p", friction}});
  sweep["points"].push_back({{"S", 100}, {"I", demo_I(1)}, {"mu_p", 0.4}});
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
  ASSERT_EQ(runs.size(), 5u);
  for (const json& run : runs) {
    const std::string point = "S " + run["S"].dump() + ", I " + run["I_target"].dump() + ", mu_p " +
                              run["mu_p"].dump() + ": " + run["message"].get<std::string>();
    ASSERT_TRUE(run["I"].is_number()) << point << " measured nothing";
    const double target = run["I_target"].get<double>(), measured = run["I"].get<double>();
    const double error = run["I_err"].get<double>();
    const double delivered = measured / target - 1;
    EXPECT_TRUE(std::abs(delivered) < 0.05 || std::abs(measured - target) < 2 * error)
        << point << ": measured I " << measured << " +- " << error << " (" << 100 * delivered << " %)";
  }
  fs::remove_all(dir);
}

}  // namespace
