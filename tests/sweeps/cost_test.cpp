// The campaign cost model (sweeps/cost.hpp): the expected strain from the convergence rule, the
// engine's step count, packings shared across I, and the wall time of list scheduling.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "engine/cost.hpp"
#include "engine/identity.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::sweeps {
namespace {

engine::RunParameters run_at(double stiffness, double inertial_number, double friction) {
  engine::RunParameters p = default_sweep_run();
  p.point = {stiffness, inertial_number, friction};
  p.system.grains = 400;
  p.system.height = 20;
  p.convergence.transient_strain = 1;
  p.convergence.max_transient_strain = 0;
  p.convergence.min_strain = 2;
  p.convergence.max_strain = 20;
  p.convergence.rel_tol = 0.02;
  return p;
}

// A calibration where only μ (index 0) and I (index 1) take any strain to converge.
CostCalibration mu_and_inertial_only(double mu_variance, double mu_exponent, double inertial_variance,
                                     double inertial_exponent) {
  CostCalibration c;
  for (auto& v : c.variance) v = {};
  c.variance[0] = {mu_variance, mu_variance, mu_exponent};
  c.variance[1] = {inertial_variance, inertial_variance, inertial_exponent};
  return c;
}

TEST(CostModel, StrainFollowsTheConvergenceRule) {
  CostCalibration c = mu_and_inertial_only(1e-2, 0.5, 0, 0);
  engine::RunParameters p = run_at(1000, 0.01, 0.4);
  // γ_measured = v_μ/tol² = 1e-2/4e-4 = 25 > 20 − 1: runs to max_strain
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 20);
  p.convergence.rel_tol = 0.05;  // 1e-2/2.5e-3 = 4 ≥ min_strain 2
  EXPECT_NEAR(estimate_run(p, c).strain, 1 + 4, 1e-12);
  EXPECT_STREQ(estimate_run(p, c).slowest, "mu");
  p.point.inertial_number = 0.16;  // v_μ ∝ sqrt(I/0.01) = 4: 16 strain
  EXPECT_NEAR(estimate_run(p, c).strain, 1 + 16, 1e-12);
  p.convergence.rel_tol = 0.5;  // 0.16 < min_strain: stops at transient + min_strain
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 1 + 2);
  p.convergence.rel_tol = 0;  // never converges: runs to max_strain
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 20);
}

TEST(CostModel, TheSlowestStatisticDecides) {
  // v_μ = 1e-3, v_I = 4e-3 (I/0.01)^-1: at I = 0.01 I needs 4e-3/(0.05)² = 1.6 strain, μ 0.4
  CostCalibration c = mu_and_inertial_only(1e-3, 0, 4e-3, -1);
  engine::RunParameters p = run_at(1000, 0.01, 0.0);
  p.convergence.rel_tol = 0.05;
  p.convergence.min_strain = 0;
  EXPECT_NEAR(estimate_run(p, c).strain, 1 + 1.6, 1e-12);
  EXPECT_STREQ(estimate_run(p, c).slowest, "I");
  p.point.inertial_number = 0.1;  // v_I = 4e-4: 0.16 strain, μ still 0.4
  EXPECT_NEAR(estimate_run(p, c).strain, 1 + 0.4, 1e-12);
  EXPECT_STREQ(estimate_run(p, c).slowest, "mu");
  // a run asking for μ alone (stopping_statistics bit 0) is not held back by I at I = 0.01
  p.point.inertial_number = 0.01;
  p.convergence.stopping_statistics = 1;
  EXPECT_NEAR(estimate_run(p, c).strain, 1 + 0.4, 1e-12);
  EXPECT_STREQ(estimate_run(p, c).slowest, "mu");
  p.convergence.stopping_statistics = 0;
  p.point.inertial_number = 0.1;
  // E_p is held to 3 rel_tol: v_Ep = 9e-2 takes 9e-2/(0.15)² = 4 strain (36 at 1 rel_tol)
  c.variance[5] = {9e-2, 9e-2, 0};
  EXPECT_NEAR(estimate_run(p, c).strain, 1 + 4, 1e-12);
  EXPECT_STREQ(estimate_run(p, c).slowest, "Ep");
}

TEST(CostModel, TheSteadyPartStartsTheMeasuredStrainAfterTheTransient) {
  CostCalibration c = mu_and_inertial_only(0, 0, 0, 0);
  c.steady_start_after_transient = 1.5;
  engine::RunParameters p = run_at(1000, 0.01, 0.4);
  p.convergence.max_transient_strain = 0;  // the truncation off: measuring starts at transient_strain
  EXPECT_DOUBLE_EQ(estimate_run(p, c).transient_strain, 1);
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 1 + 2);
  p.convergence.max_transient_strain = 25;  // on: the measured median after transient_strain, then min_strain
  EXPECT_DOUBLE_EQ(estimate_run(p, c).transient_strain, 2.5);
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 2.5 + 2);
  p.convergence.transient_strain = 10;
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 11.5 + 2);
  p.convergence.transient_strain = 1;
  p.convergence.max_transient_strain = 2;  // never later than max_transient_strain
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 2 + 2);
  p.convergence.max_transient_strain = 25;
  p.point.inertial_number = 0.2;  // every run measures (engine 11), at any I
  EXPECT_DOUBLE_EQ(estimate_run(p, c).strain, 2.5 + 2);
}

TEST(CostModel, ShearStepsAreTheEnginesAndCoreSecondsFollowTheRate) {
  CostCalibration c;
  c.sample_seconds_per_grain = c.gamma_pdf_sample_seconds_per_grain = 0;
  c.preparation_time_per_height = 0;
  engine::RunParameters p = run_at(1000, 0.01, 0.0);
  const RunEstimate e = estimate_run(p, c);
  EXPECT_DOUBLE_EQ(e.shear_particle_steps, engine::shear_particle_steps(p, e.strain));
  EXPECT_DOUBLE_EQ(e.steps_per_strain, 1 / (0.01 * e.dt));
  EXPECT_DOUBLE_EQ(e.core_seconds, e.particle_steps / c.frictionless_rate);
  // cost ∝ sqrt(S)/I at fixed strain: 4× S and 10× I cost 2/10 as much
  for (auto& v : c.variance) v = {};  // strain = transient + min_strain for both
  const RunEstimate base = estimate_run(p, c);
  const RunEstimate cheaper = estimate_run(run_at(4000, 0.1, 0.0), c);
  EXPECT_NEAR(cheaper.core_seconds / base.core_seconds, 0.2, 1e-9);
}

TEST(CostModel, APackingSharedAcrossIIsPreparedOnce) {
  CostCalibration c;
  const std::vector<engine::RunParameters> runs = {run_at(1000, 0.1, 0.4), run_at(1000, 0.01, 0.4),
                                                   run_at(1000, 0.1, 0.0)};
  const CampaignEstimate e = estimate_campaign(runs, c);
  EXPECT_GT(e.runs[0].preparation_particle_steps, 0);
  EXPECT_EQ(e.runs[1].preparation_particle_steps, 0);  // same S, μp, seed, N: the cached packing
  EXPECT_GT(e.runs[2].preparation_particle_steps, 0);  // another μp: a packing of its own
  EXPECT_DOUBLE_EQ(e.core_seconds, e.runs[0].core_seconds + e.runs[1].core_seconds + e.runs[2].core_seconds);
  EXPECT_EQ(e.longest, 1u);  // I = 0.01 takes 10× the steps of I = 0.1
}

TEST(CostModel, WallTimeIsListSchedulingOnTheSlots) {
  CampaignEstimate e;
  for (double seconds : {1.0, 2.0, 3.0, 10.0}) e.runs.push_back(RunEstimate{.core_seconds = seconds});
  EXPECT_DOUBLE_EQ(wall_seconds(e, 1), 16);  // one core: the sum
  EXPECT_DOUBLE_EQ(wall_seconds(e, 4), 10);  // as many cores as runs: the longest
  // two cores, cheapest first: 1 | 2, then 3 on the first (ends 4), 10 on the second (ends 12)
  EXPECT_DOUBLE_EQ(wall_seconds(e, 2), 12);
  // a loaded machine: each claim 2.5x its CPU seconds
  EXPECT_DOUBLE_EQ(wall_seconds(e, 2, 2.5), 30);
}

// issue 13's target as a sweep file: sweeps/examples/paper_mu_of_I.json (the paper's grid, stopping
// on mu, t_c/10 at S >= 200 by an override) is planned below 880 core-hours, and its override is
// the whole difference from the same grid at t_c/50 everywhere: at S >= 200 the steps per strain
// fall 5x (cost ∝ 1/dt), below it nothing changes.
TEST(CostModel, TheExampleMuOfICampaignMeetsTheTargetThroughItsDtOverride) {
  const SweepSpec ruled = load_sweep_file(std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/paper_mu_of_I.json");
  ASSERT_EQ(ruled.runs.size(), 720u);
  std::vector<engine::RunParameters> uniform = ruled.runs;
  for (auto& run : uniform) run.system.dt_fraction = 0.02;
  const CampaignEstimate with_rule = estimate_campaign(ruled.runs), without = estimate_campaign(uniform);
  EXPECT_LT(with_rule.core_seconds / 3600, 880);
  EXPECT_GT(without.core_seconds / 3600, 880);
  for (std::size_t k = 0; k < ruled.runs.size(); ++k) {
    const double ratio = without.runs[k].steps_per_strain / with_rule.runs[k].steps_per_strain;
    EXPECT_NEAR(ratio, ruled.runs[k].point.stiffness >= 200 ? 5.0 : 1.0, 1e-9) << k;
  }
}

// issue 25, item 5: sweeps/examples/paper_full_refined.json, the paper's results on a coarse grid
// plus a refine section. Its grid is planned, and its budget set, within the 880 core-hours target;
// its grid runs hold every statistic to paper_full.json's own rule, and below S 1e4 (where no dt
// override applies) each is one of paper_full.json's runs, the same id: a uniform-grid campaign
// already in the store is reused, and its error bars are today's by construction.
TEST(CostModel, TheRefinedFullCampaignPlansItsGridAndItsBudgetWithinTheTarget) {
  const std::string examples = std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/";
  const SweepSpec refined = load_sweep_file(examples + "paper_full_refined.json");
  const SweepSpec full = load_sweep_file(examples + "paper_full.json");
  ASSERT_TRUE(refined.refine.has_value());
  EXPECT_LE(refined.refine->budget_core_hours, 880);
  const double grid_core_hours = estimate_campaign(refined.runs).core_seconds / 3600;
  EXPECT_LE(grid_core_hours, refined.refine->budget_core_hours);
  EXPECT_GT(estimate_campaign(full.runs).core_seconds / 3600, 880);  // the uniform grid does not fit
  std::set<std::string> full_ids;
  for (const auto& run : full.runs) full_ids.insert(engine::run_identity(run));
  for (const auto& run : refined.runs) {
    EXPECT_EQ(run.convergence.stopping_statistics, 0u);  // every statistic, as paper_full.json
    EXPECT_EQ(run.convergence.rel_tol, full.runs.front().convergence.rel_tol);
    EXPECT_EQ(run.convergence.max_strain, full.runs.front().convergence.max_strain);
    if (run.point.stiffness < 1e4)
      EXPECT_TRUE(full_ids.count(engine::run_identity(run))) << run.point.stiffness << " " << run.point.inertial_number;
    else
      EXPECT_DOUBLE_EQ(run.system.dt_fraction, 0.1);  // dt_rule.md: t_c/10 at S >= 1e4
  }
}

// The claim order's cost is the particle-steps to max_strain: N γ_max/(I dt) with dt ∝ 1/sqrt(S)
// (the contact time of a spring k_n = S at fixed restitution).
TEST(SchedulingCost, GrowsAsGrainsTimesMaxStrainTimesSqrtSOverI) {
  const engine::RunParameters base = run_at(1000, 0.01, 0.4);
  const double cost = scheduling_cost(base);
  EXPECT_GT(cost, 0);
  auto longer = base;
  longer.convergence.max_strain *= 2;
  EXPECT_NEAR(scheduling_cost(longer) / cost, 2, 1e-12);
  auto bigger = base;
  bigger.system.grains *= 4;
  // dt comes from the built cell (its lightest pair), which another N realizes differently: about
  // N, not exactly.
  EXPECT_NEAR(scheduling_cost(bigger) / cost, 4, 0.2);
  auto slower = base;
  slower.point.inertial_number /= 10;
  EXPECT_NEAR(scheduling_cost(slower) / cost, 10, 1e-9);
  auto stiffer = base;
  stiffer.point.stiffness *= 100;
  EXPECT_NEAR(scheduling_cost(stiffer) / cost, 10, 1e-9);
}

}  // namespace
}  // namespace granular::sweeps
