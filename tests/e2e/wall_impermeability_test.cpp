// Walls no grain can cross (issue 22, item 4): at the softest S of the grid, S 20, over
// I 10⁻³–0.2 for both μp, no grain leaves the cell. The real binary and store, a 12-run campaign
// (N 300, H 15, 2 strain) with overlap_limit 1 so that the validity bound stops no run before a
// grain could squeeze through a wall row (with engine ≤ 9 one did, at S 20, I 0.2, μp 0: the
// walls' backing lines of engine 10 stop it; SlowSimulateCommand.NoGrainPassesThroughAWallAtS20
// reruns that very run). A few seconds on 2 cores.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tests/e2e/campaign_export.hpp"

namespace {

using nlohmann::json;

TEST(SlowWalls, NoGrainLeavesTheCellAtS20OverIFrom1e3To0p2ForBothMuP) {
  const json sweep = json::parse(R"({
    "name": "walls-S20",
    "grid": {"S": [20], "I": [0.001, 0.003, 0.01, 0.03, 0.1, 0.2], "mu_p": [0, 0.4]},
    "system": {"grains": 300, "height": 15, "overlap_limit": 1},
    "convergence": {"transient_strain": 0.5, "min_strain": 1, "max_strain": 2, "rel_tol": 0},
    "measure": {"sample_strain": 0.01, "gamma_pdf": false}
  })");
  // Exit 1 would mean a run ended unstable or failed; the export below says which and why.
  const e2e_campaign::Exported campaign = e2e_campaign::run_and_export("walls", sweep);
  ASSERT_EQ(campaign.export_exit, 0) << campaign.export_err;
  const json& runs = campaign.runs;
  ASSERT_EQ(runs.size(), 12u);
  for (const json& run : runs) {
    const std::string point = "S 20, I " + run["I_target"].dump() + ", mu_p " + run["mu_p"].dump() + ": " +
                              run["message"].get<std::string>();
    EXPECT_EQ(run["message"].get<std::string>().find("left the cell"), std::string::npos) << point;
    EXPECT_NE(run["status"], "unstable") << point;
    EXPECT_NE(run["status"], "failed") << point;
    EXPECT_TRUE(run["mu"].is_number()) << point;
  }
  EXPECT_EQ(campaign.run_exit, 0) << campaign.run_err;
}

}  // namespace
