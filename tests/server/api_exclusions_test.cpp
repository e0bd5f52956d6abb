// /fits and /crossovers leave out the finished runs whose flow is not simple shear, list them
// with their rule and reason, and count the runs every fit used; a run stopped at the overlap
// bound after a steady window is kept, and counted on its own in the progress.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "analysis/counting_rules.hpp"
#include "tests/server/api_server.hpp"

namespace granular::server {
namespace {

using testing::ApiTest;
using testing::json;

const char* kSixRuns =
    R"({"name": "six", "grid": {"S": [1000], "I": [0.005, 0.01, 0.02, 0.05, 0.1, 0.2], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2}})";

// A steady simple-shear result on μ(I) = 0.3 + I^0.5.
engine::RunResults simple_shear_result(double I) {
  engine::RunResults r;
  r.status = engine::RunStatus::converged;
  r.strain = 10;
  r.measuring_start_strain = 2;
  r.mu = {0.3 + std::sqrt(I), 0.002};
  r.mu_top = {r.mu.mean + 0.001, 0.003};
  r.mu_bot = {r.mu.mean - 0.001, 0.003};
  r.wall_imbalance = 0.002;
  r.wall_imbalance_err = 0.004;
  r.phi = {0.8 - 0.3 * I, 0.001};
  r.I = {I, 0.01 * I};
  r.I_lower = {0.99 * I, 0.01 * I};
  r.I_upper = {1.01 * I, 0.01 * I};
  r.dZ = {0.1 + I, 0.01};
  r.dZ_bulk = {0.05 + I, 0.01};
  r.dZ_backbone = {I, 0.01};
  r.dEk = {2 * I, 0.01 * I};
  r.dEp = 0.1;
  r.dEg = 0.01;
  return r;
}

TEST_F(ApiTest, FitsAndCrossoversListTheRunsThatAreNotSimpleShear) {
  const std::int64_t id = post("/api/campaigns", kSixRuns, 201)["id"];
  const std::string base = "/api/campaigns/" + std::to_string(id);
  // Target I → what its run did.
  std::map<double, std::string> run_of;
  for (int k = 0; k < 6; ++k) {
    writer_->with([&](store::Store& s) {
      auto claimed = s.claim_next_run({"test", {}, id});
      ASSERT_TRUE(claimed);
      const double I = claimed->parameters.point.inertial_number;
      engine::RunResults r = simple_shear_result(I);
      if (I == 0.2) {  // still accelerating: the walls disagree, μ far off the law
        r.mu = {0.9, 0.002};
        r.wall_imbalance = 0.23;
        r.wall_imbalance_err = 0.011;
        r.status = engine::RunStatus::unconverged;
      } else if (I == 0.1) {  // a shear band in the lower half
        r.mu = {0.2, 0.002};
        r.I_lower = {0.15, 0.001};
        r.I_upper = {0.05, 0.001};
      } else if (I == 0.005) {  // a steady window, then the overlap bound: kept
        r.status = engine::RunStatus::overlap_bound;
        r.message =
            "overlap 0.51 r beyond the validity bound overlap_limit 0.5 r (of the smaller grain)";
      }
      EXPECT_EQ(s.finish_run(claimed->lease, r), store::WriteOutcome::stored);
      run_of[I] = claimed->lease.run_id;
    });
  }
  const json campaign = get(base);
  EXPECT_EQ(campaign["progress"]["overlap_bound"], 1);
  EXPECT_EQ(campaign["progress"]["failed"], 0);

  const json fits = get(base + "/fits");
  ASSERT_EQ(fits["excluded"].size(), 2u) << fits["excluded"].dump(2);
  const json& band = fits["excluded"][0];  // sorted by target I
  const json& walls = fits["excluded"][1];
  EXPECT_EQ(band["run_id"], run_of[0.1]);
  EXPECT_EQ(band["rule"], "localized");
  EXPECT_EQ(band["S"], 1000);
  EXPECT_EQ(band["mu_p"], 0.4);
  EXPECT_EQ(band["I_target"], 0.1);
  EXPECT_NE(band["reason"].get<std::string>().find("localized"), std::string::npos);
  EXPECT_EQ(walls["run_id"], run_of[0.2]);
  EXPECT_EQ(walls["rule"], "walls_disagree");
  EXPECT_EQ(walls["status"], "unconverged");
  EXPECT_NE(walls["reason"].get<std::string>().find("0.23"), std::string::npos);

  ASSERT_EQ(fits["by_mu_p"].size(), 1u);
  const json& m = fits["by_mu_p"][0];
  EXPECT_EQ(m["usable_runs"], 4);
  EXPECT_EQ(m["excluded_runs"], 2);
  const json& global = m["mu_I"]["global"];
  ASSERT_FALSE(global["insufficient_data"]) << global.dump();
  EXPECT_EQ(global["n"], 4);  // the overlap-bound run is one of them
  EXPECT_NEAR(global["mu_c"].get<double>(), 0.3, 0.01);
  EXPECT_NEAR(global["alpha"].get<double>(), 0.5, 0.05);
  EXPECT_EQ(m["mu_I"]["per_S"][0]["runs"], 4);
  // δZ per counting rule: the chosen count is the dZ_I fit itself, and dZ_I names it; every count
  // sees the same runs.
  const json& by_count = m["dZ_I"]["by_count"];
  EXPECT_EQ(m["dZ_I"]["count"], analysis::fit_count().key);
  EXPECT_EQ(m["dZ_I"]["count_meaning"], analysis::fit_count().meaning);
  EXPECT_EQ(by_count[analysis::fit_count().key]["per_S"], m["dZ_I"]["per_S"]);
  for (const char* count : {"dZ", "dZ_bulk", "dZ_backbone"}) {
    ASSERT_TRUE(by_count.contains(count)) << by_count.dump();
    EXPECT_EQ(by_count[count]["per_S"][0]["runs"], 4) << count;
    EXPECT_TRUE(by_count[count].contains("dZ0_vs_S")) << count;
  }

  const json crossovers = get(base + "/crossovers");
  EXPECT_EQ(crossovers["excluded"], fits["excluded"]);
  ASSERT_EQ(crossovers["by_mu_p"].size(), 1u);
  for (const json& line : crossovers["by_mu_p"][0]["lines"])
    EXPECT_LE(line["runs"].get<int>(), 4) << line["name"];
  EXPECT_EQ(crossovers["by_mu_p"][0]["lines"][0]["runs"],
            4);  // the isostatic line: δZ of every run used
}

}  // namespace
}  // namespace granular::server
