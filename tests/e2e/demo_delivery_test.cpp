// The demo measures what it says (issue 21, item 11; issue 22, item 5): sweeps/examples/demo.json,
// the campaign scripts/start.sh serves to a new user, run whole through the real binary and store,
// delivers every one of its 16 runs' target I within 5 % (engine ≤ 9 turned the rate hold off with
// the steady-state test, and 10 of its 16 runs measured 16–34 % off; engine 10 delivered 15 of 16).
// Every setting is taken from the file itself, so that the test follows the demo as it changes;
// every run must also measure (no run ends with nothing). About 40 s on 2 cores.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/e2e/campaign_export.hpp"
#include "tests/e2e/process.hpp"

namespace {

using nlohmann::json;

TEST(SlowDemo, EveryRunOfTheDemoDeliversItsTargetIWithinFivePercent) {
  const json sweep = json::parse(e2e_process::slurp(std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/demo.json"));
  ASSERT_EQ(sweep.at("name"), "demo");
  const e2e_campaign::Exported campaign = e2e_campaign::run_and_export("demo", sweep);
  ASSERT_EQ(campaign.run_exit, 0) << campaign.run_err;
  ASSERT_EQ(campaign.export_exit, 0) << campaign.export_err;
  const json& runs = campaign.runs;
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
}

}  // namespace
