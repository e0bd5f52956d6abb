// Which runs are simple shear (analysis/simple_shear.hpp), and what the campaign's fits and
// crossovers do with the others: a run whose walls disagree or whose bulk is localized is left out
// of μ(I) and listed with its reason; a clean run, and one stopped at the overlap bound after a
// steady window, are kept.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/campaign_analysis.hpp"
#include "analysis/simple_shear.hpp"
#include "tests/analysis/synthetic_runs.hpp"

namespace granular::analysis {
namespace {

using testing::logspace;

// μ(I) = 0.1 + 0.5·I^0.5 exactly, with a simple-shear flow: walls agree, both halves shear at I.
RunPoint clean_run(double S, double I, int k) {
  RunPoint r;
  r.run_id = "run-" + std::to_string(k);
  r.S = S;
  r.I = I;
  r.I_target = I;
  r.status = "converged";
  r.mu = {0.1 + 0.5 * std::sqrt(I), 1e-3};
  r.phi = {0.84 - 0.3 * std::pow(I, 0.6), 1e-4};
  r.*fit_count().value = {-0.1 + std::sqrt(I), 1e-3};  // the count the fits use
  r.dEk = {0.8 * I, 0.02 * I};
  r.Ep = {0.5 / S, 0.01 / S};
  r.dEp = 0.3 / S;
  r.dEg = 0.01;
  r.I_lower = {0.98 * I, 0.01 * I};
  r.I_upper = {1.02 * I, 0.01 * I};
  r.wall_imbalance = {0.004, 0.005};
  r.mu_top = {r.mu.mean + 0.002, 1.4e-3};
  r.mu_bot = {r.mu.mean - 0.002, 1.4e-3};
  return r;
}

TEST(SimpleShear, CleanRunIsKept) {
  EXPECT_FALSE(simple_shear_exclusion(clean_run(1000, 0.01, 0)));
}

TEST(SimpleShear, AWindowShorterThanMinStrainExcludesTheRun) {
  // The validation campaign's S 20, I 0.2, μp 0.4 run: steady at strain 19.62, overlap bound at
  // 19.74, so 12 samples, whose μ (0.216, below μc) would have spoilt the collapse fit.
  RunPoint r = clean_run(20, 0.2, 0);
  r.status = "overlap_bound";
  r.message = "overlap 0.5 r beyond the validity bound overlap_limit 0.5 r";
  r.min_strain = 2;
  r.measured_strain = 19.74 - 19.62;
  const auto e = simple_shear_exclusion(r);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->rule, ExclusionRule::too_short);
  EXPECT_STREQ(to_string(e->rule), "too_short");
  EXPECT_NE(e->reason.find("measured 0.12 strain, less than min_strain 2"), std::string::npos) << e->reason;
  EXPECT_NE(e->reason.find("overlap_limit"), std::string::npos) << e->reason;  // why it stopped
  r.measured_strain = 2;  // exactly min_strain: kept
  EXPECT_FALSE(simple_shear_exclusion(r));
  r.measured_strain = std::nan("");  // not known (no statistics): not tested
  EXPECT_FALSE(simple_shear_exclusion(r));
}

TEST(SimpleShear, WallsThatDisagreeBeyondThreeSigmaAndTheFloorExcludeTheRun) {
  RunPoint r = clean_run(1000, 0.1, 0);
  r.wall_imbalance = {0.23, 0.011};  // the engine-3 run: 0.506 / 0.276
  const auto e = simple_shear_exclusion(r);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->rule, ExclusionRule::walls_disagree);
  EXPECT_STREQ(to_string(e->rule), "walls_disagree");
  EXPECT_NE(e->reason.find("0.23 +- 0.011"), std::string::npos) << e->reason;
  EXPECT_NE(e->reason.find("0.033"), std::string::npos) << e->reason;  // allowed: 3σ
  r.wall_imbalance = {-0.23, 0.011};                                   // either sign
  EXPECT_TRUE(simple_shear_exclusion(r));
}

TEST(SimpleShear, AnImbalanceWithinTheFloorOrWithinThreeSigmaIsKept) {
  RunPoint r = clean_run(1000, 0.1, 0);
  r.wall_imbalance = {0.015, 0.001};  // 15σ, but below 0.02 in μ
  EXPECT_FALSE(simple_shear_exclusion(r));
  r.wall_imbalance = {0.05, 0.02};  // above the floor, but 2.5σ
  EXPECT_FALSE(simple_shear_exclusion(r));
  r.wall_imbalance = {0.05, 0.01};  // 5σ and above the floor
  EXPECT_TRUE(simple_shear_exclusion(r));
}

TEST(SimpleShear, RunsWithoutTheImbalanceAreJudgedOnTheirTwoWalls) {
  // An engine-3 run: no wall_imbalance, μ_top and μ_bot with their errors.
  RunPoint r = clean_run(1000, 0.1, 0);
  r.wall_imbalance = {};
  r.mu_top = {0.506, 0.004};
  r.mu_bot = {0.276, 0.003};
  const auto e = simple_shear_exclusion(r);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->rule, ExclusionRule::walls_disagree);
  r.mu_top = {0.401, 0.004};
  r.mu_bot = {0.395, 0.003};
  EXPECT_FALSE(simple_shear_exclusion(r));
}

TEST(SimpleShear, ALocalizedBulkExcludesTheRunAndANoisyLinearOneDoesNot) {
  RunPoint r = clean_run(1000, 0.06, 0);
  r.I_lower = {0.08, 0.001};  // a band in the lower half
  r.I_upper = {0.04, 0.001};
  const auto e = simple_shear_exclusion(r);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->rule, ExclusionRule::localized);
  EXPECT_NE(e->reason.find("|difference| / I = 0.667"), std::string::npos) << e->reason;
  // 10 % apart: within the tolerance of 20 % of I.
  r.I_lower = {0.057, 0.001};
  r.I_upper = {0.063, 0.001};
  EXPECT_FALSE(simple_shear_exclusion(r));
  // 30 % apart but each half's fit uncertain by 20 %: not significant (3σ = 0.051 > 0.018).
  r.I_lower = {0.051, 0.012};
  r.I_upper = {0.069, 0.012};
  EXPECT_FALSE(simple_shear_exclusion(r));
  // Not measured (older engines): the test is not applied.
  r.I_lower = {};
  r.I_upper = {};
  EXPECT_FALSE(simple_shear_exclusion(r));
}

TEST(SimpleShear, StatusAndNothingMeasuredAreReasonsToo) {
  RunPoint r = clean_run(20, 0.1, 0);
  r.status = "unstable";
  r.message = "grain 0 left the cell (y = -3) at S=20, strain 7.05";
  auto e = simple_shear_exclusion(r);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->rule, ExclusionRule::unstable);
  EXPECT_EQ(e->reason, r.message);

  r.status = "failed";
  r.message = "checkpoint did not restore";
  e = simple_shear_exclusion(r);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->rule, ExclusionRule::failed);

  r.status = "unconverged";
  r.mu = {};
  r.message = "not steady by max_transient_strain 25 (nothing measured): walls disagree";
  e = simple_shear_exclusion(r);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->rule, ExclusionRule::nothing_measured);
  EXPECT_EQ(e->reason, r.message);

  // Stopped at the overlap bound after a steady window: its statistics are kept.
  RunPoint bound = clean_run(20, 0.06, 1);
  bound.status = "overlap_bound";
  EXPECT_FALSE(simple_shear_exclusion(bound));
  EXPECT_TRUE(usable_status("overlap_bound"));
  EXPECT_TRUE(unfinished_status("pending") && unfinished_status("running") &&
              unfinished_status("cancelled"));
}

// One S, eight clean runs on μ = 0.1 + 0.5·√I, plus a run whose walls disagree and a localized one,
// both with a μ far off the law (what an accelerating or banded flow would measure). The fit must
// be the law's, from the eight, and the two listed with their reasons.
class SimpleShearCampaign : public ::testing::Test {
 protected:
  std::vector<RunPoint> runs() const {
    std::vector<RunPoint> out;
    int k = 0;
    for (double I : logspace(1e-3, 0.1, 8)) out.push_back(clean_run(1000, I, k++));
    RunPoint walls = clean_run(1000, 0.2, 100);
    walls.run_id = "walls";
    walls.mu = {0.9, 1e-3};
    walls.*fit_count().value = {-0.5, 1e-3};  // a sign change δZ = 0 the clean runs do not have
    walls.wall_imbalance = {0.23, 0.011};
    out.push_back(walls);
    RunPoint band = clean_run(1000, 0.15, 101);
    band.run_id = "band";
    band.mu = {0.05, 1e-3};
    band.I_lower = {0.25, 0.002};
    band.I_upper = {0.05, 0.002};
    out.push_back(band);
    RunPoint pending = clean_run(1000, 0.3, 102);
    pending.status = "pending";
    out.push_back(pending);
    return out;
  }
};

TEST_F(SimpleShearCampaign, WallsDisagreeingAndLocalizedRunsAreLeftOutOfMuIAndListed) {
  const CampaignAnalysis a = analyse_campaign(runs());
  ASSERT_EQ(a.by_mu_p.size(), 1u);
  const MuPAnalysis& m = a.by_mu_p[0];
  EXPECT_EQ(m.n_usable, 8);
  EXPECT_EQ(m.n_excluded, 2);
  ASSERT_FALSE(m.mu_global.fit.insufficient_data) << m.mu_global.fit.reason;
  EXPECT_EQ(m.mu_global.fit.n_points, 8);
  EXPECT_NEAR(m.mu_global.mu_c.value, 0.1, 1e-6);
  EXPECT_NEAR(m.mu_global.alpha.value, 0.5, 1e-6);
  ASSERT_EQ(m.mu_per_S.size(), 1u);
  EXPECT_EQ(m.mu_per_S[0].n_runs, 8);
  EXPECT_EQ(m.crossovers.isostatic.n_runs, 8);
  // The walls run's δZ = −0.5 would have put an isostatic crossing between I = 0.1 and 0.2.
  for (const CrossingPoint& p : m.crossovers.isostatic.points) EXPECT_LT(p.I, 0.1);

  ASSERT_EQ(a.excluded.size(), 2u);
  const ExcludedRun& band = a.excluded[0];  // sorted by target I: 0.15 before 0.2
  const ExcludedRun& walls = a.excluded[1];
  EXPECT_EQ(band.run_id, "band");
  EXPECT_EQ(band.exclusion.rule, ExclusionRule::localized);
  EXPECT_EQ(band.S, 1000);
  EXPECT_EQ(band.I_target, 0.15);
  EXPECT_EQ(walls.run_id, "walls");
  EXPECT_EQ(walls.exclusion.rule, ExclusionRule::walls_disagree);
  EXPECT_NE(walls.exclusion.reason.find("walls disagree"), std::string::npos);
  EXPECT_EQ(walls.status, "converged");
}

TEST_F(SimpleShearCampaign, WithoutTheDiagnosticsTheSameRunsWouldSpoilTheFit) {
  // The control: the same runs with the two flows' diagnostics not measured enter and move μc.
  std::vector<RunPoint> all = runs();
  for (RunPoint& r : all) {
    r.wall_imbalance = {};
    r.mu_top = r.mu_bot = {};
    r.I_lower = r.I_upper = {};
  }
  const CampaignAnalysis a = analyse_campaign(all);
  EXPECT_TRUE(a.excluded.empty());
  EXPECT_EQ(a.by_mu_p[0].mu_global.fit.n_points, 10);
  EXPECT_GT(std::abs(a.by_mu_p[0].mu_global.mu_c.value - 0.1), 0.01);
}

}  // namespace
}  // namespace granular::analysis
