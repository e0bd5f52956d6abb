// The calibration arithmetic of the cost model (sweeps/cost_calibration.hpp): pure, no clocks.
#include "sweeps/cost_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/cost.hpp"
#include "engine/version.hpp"

namespace granular::sweeps {
namespace {

store::RateProbeRecord probe(double frictionless_stiff, double frictionless_soft, double frictional_stiff,
                             double frictional_soft) {
  // each scene: 1e8 particle-steps; CPU seconds = steps / rate; wall = 1.5 CPU
  const auto scene = [](double mu_p, double S, double rate) {
    return store::RateMeasurement{mu_p, S, 0.01, 500, 1e8, 1e8 / rate, 1.5e8 / rate};
  };
  return store::RateProbeRecord{{"vm", "CPU", engine::kEngineVersion},
                                1'800'000'000'000,
                                {scene(0, 1000, frictionless_stiff), scene(0, 50, frictionless_soft),
                                 scene(0.4, 1000, frictional_stiff), scene(0.4, 50, frictional_soft)}};
}

TEST(CostCalibration, CompiledInSaysSo) {
  const MachineCalibration c = compiled_in_calibration();
  EXPECT_EQ(c.origin.text(), "compiled-in");
  EXPECT_EQ(c.constants.frictionless_rate, measured_calibration().frictionless_rate);
  EXPECT_EQ(c.constants.run_overhead_seconds, 0);
  EXPECT_EQ(c.constants.frictional_stiffness_exponent, 0);
}

TEST(CostCalibration, ProbeGivesTheRateAtS1000AndItsExponentInS) {
  // frictionless: 6e7 at S 1000, 6e7 (1/20)^0.25 at S 50
  const double soft = 6e7 * std::pow(50.0 / 1000.0, 0.25);
  const MachineCalibration c = calibration_from_probe(probe(6e7, soft, 5e7, 5e7));
  EXPECT_NEAR(c.constants.frictionless_rate, 6e7, 1e-6 * 6e7);
  EXPECT_NEAR(c.constants.frictionless_stiffness_exponent, 0.25, 1e-12);
  EXPECT_NEAR(c.constants.frictional_rate, 5e7, 1e-6 * 5e7);
  EXPECT_NEAR(c.constants.frictional_stiffness_exponent, 0, 1e-12);
  EXPECT_NEAR(c.origin.probe_wall_over_cpu, 1.5, 1e-12);
  EXPECT_EQ(c.origin.frictionless, RateSource::probe);
  EXPECT_EQ(c.origin.text(), "probe of 2027-01-15T08:00:00.000Z on vm");
  // the strain model is not the probe's to change
  EXPECT_EQ(c.constants.steady_start_after_transient, measured_calibration().steady_start_after_transient);
}

TEST(CostCalibration, TheRateDependsOnSThroughTheExponentAndEachRunPaysTheOverhead) {
  engine::RunParameters run;
  run.point = {100, 0.01, 0};
  CostCalibration flat;
  CostCalibration sloped = flat;
  sloped.frictionless_stiffness_exponent = 0.5;  // S 100: rate / sqrt(10)
  sloped.run_overhead_seconds = 2;
  const RunEstimate a = estimate_run(run, flat), b = estimate_run(run, sloped);
  EXPECT_EQ(a.particle_steps, b.particle_steps);
  EXPECT_NEAR(b.core_seconds, a.core_seconds * std::sqrt(10.0) + 2, 1e-9 * b.core_seconds);
}

// Runs made by the model itself: the fit must give its constants back.
std::vector<RunCostPoint> model_points(double frictionless_rate, double frictional_rate, double exponent,
                                       double overhead) {
  std::vector<RunCostPoint> points;
  for (bool frictional : {false, true})
    for (double S : {20.0, 100.0, 1000.0})
      for (double steps : {1e8, 3e8, 1e9, 3e9, 1e10}) {
        const double rate = (frictional ? frictional_rate : frictionless_rate) * std::pow(S / 1000, exponent);
        points.push_back({frictional, S, steps, steps / rate + overhead});
      }
  return points;
}

TEST(CostCalibration, FitOfFinishedRunsRecoversTheModelsConstants) {
  const RunRateFit fit = fit_run_rates(model_points(4e7, 3e7, 0.2, 1.5));
  ASSERT_TRUE(fit.frictionless_rate && fit.frictional_rate);
  EXPECT_TRUE(fit.exponent_fitted);
  EXPECT_NEAR(fit.stiffness_exponent, 0.2, 1e-9);
  EXPECT_NEAR(*fit.frictionless_rate, 4e7, 1e-6 * 4e7);
  EXPECT_NEAR(*fit.frictional_rate, 3e7, 1e-6 * 3e7);
  EXPECT_NEAR(fit.overhead_seconds, 1.5, 1e-6);
  EXPECT_EQ(fit.frictionless_runs, 15);
  const MachineCalibration c = refine_with_runs(compiled_in_calibration(), fit);
  EXPECT_EQ(c.origin.text(),
            "30 finished runs of the store (15 frictionless, 15 frictional; wall time of 30)");
  EXPECT_EQ(c.constants.frictional_stiffness_exponent, fit.stiffness_exponent);
  EXPECT_EQ(c.constants.run_overhead_seconds, fit.overhead_seconds);
  EXPECT_FALSE(fit.claim_over_cpu);  // no run measured its CPU time: the rates carry the load
  EXPECT_EQ(c.constants.claim_over_cpu, 1);
}

TEST(CostCalibration, FitSeparatesTheCostOfASampleWithAndWithoutTheGammaPdf) {
  std::vector<RunCostPoint> points = model_points(4e7, 3e7, 0.2, 0.5);
  for (std::size_t k = 0; k < points.size(); ++k) {
    RunCostPoint& p = points[k];
    // samples independent of the steps (I varies): 1e4..1e6 grain-samples, every other run with Γ̇
    p.grain_samples = 1e4 * std::pow(10.0, static_cast<double>(k % 3)) * (1 + static_cast<double>(k % 4));
    p.gamma_pdf = k % 2 == 0;
    p.seconds += p.grain_samples * (p.gamma_pdf ? 2e-6 : 5e-7);
  }
  const RunRateFit fit = fit_run_rates(points);
  ASSERT_TRUE(fit.sample_seconds_per_grain && fit.gamma_pdf_sample_seconds_per_grain);
  EXPECT_NEAR(*fit.sample_seconds_per_grain, 5e-7, 1e-12);
  EXPECT_NEAR(*fit.gamma_pdf_sample_seconds_per_grain, 2e-6, 1e-12);
  EXPECT_NEAR(*fit.frictional_rate, 3e7, 1e-6 * 3e7);
  EXPECT_NEAR(fit.overhead_seconds, 0.5, 1e-6);
  const MachineCalibration c = refine_with_runs(compiled_in_calibration(), fit);
  EXPECT_EQ(c.constants.gamma_pdf_sample_seconds_per_grain, *fit.gamma_pdf_sample_seconds_per_grain);
}

TEST(CostCalibration, AKernelWithTooFewRunsKeepsItsProbeRate) {
  std::vector<RunCostPoint> points = model_points(4e7, 3e7, 0.0, 0.0);
  std::erase_if(points, [](const RunCostPoint& p) { return p.frictional && p.particle_steps != 1e8; });  // 3 left
  const RunRateFit fit = fit_run_rates(points, 0.1);
  EXPECT_FALSE(fit.frictional_rate);
  ASSERT_TRUE(fit.frictionless_rate);
  EXPECT_NEAR(*fit.frictionless_rate, 4e7, 1e-6 * 4e7);
  EXPECT_NEAR(fit.overhead_seconds, 0, 1e-6);
  const MachineCalibration probed = calibration_from_probe(probe(6e7, 6e7, 5e7, 5e7));
  const MachineCalibration c = refine_with_runs(probed, fit);
  EXPECT_EQ(c.constants.frictional_rate, probed.constants.frictional_rate);
  EXPECT_EQ(c.origin.frictional, RateSource::probe);
  EXPECT_EQ(c.origin.text(),
            "frictionless: 15 finished runs of the store (wall time of 15); frictional: probe of "
            "2027-01-15T08:00:00.000Z on vm");
}

TEST(CostCalibration, ANarrowRangeOfSKeepsTheFallbackExponent) {
  std::vector<RunCostPoint> points = model_points(4e7, 3e7, 0.0, 0.0);
  std::erase_if(points, [](const RunCostPoint& p) { return p.stiffness == 20; });  // S 100..1000 left
  std::erase_if(points, [](const RunCostPoint& p) { return p.stiffness == 100; });
  const RunRateFit fit = fit_run_rates(points, 0.3);
  EXPECT_FALSE(fit.exponent_fitted);
  EXPECT_EQ(fit.stiffness_exponent, 0.3);
  EXPECT_TRUE(fit_run_rates({}).frictionless_rate == std::nullopt);
}

store::FinishedRunTiming timing(double S, double I, std::int64_t started_ms, bool warm) {
  store::FinishedRunTiming t;
  t.parameters.point = {S, I, 0};
  t.parameters.system.grains = 100;
  t.steps = 1000;
  t.preparation_steps = 500;
  t.warm_started = warm;
  t.started_ms = started_ms;
  t.finished_ms = started_ms + 4000;
  return t;
}

TEST(CostCalibration, APackingsPreparationIsChargedToTheFirstRunThatMadeIt) {
  // Two runs of one packing (they differ in I only), the later listed first; a warm-started run.
  const auto points = run_cost_points({timing(100, 0.1, 5000, false), timing(100, 0.01, 1000, false),
                                       timing(1000, 0.01, 2000, true)});
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0].particle_steps, 100 * 1500.0);  // started first: prepared
  EXPECT_EQ(points[1].particle_steps, 100 * 1000.0);  // warm start: nothing to prepare
  EXPECT_EQ(points[2].particle_steps, 100 * 1000.0);  // loaded the packing
  EXPECT_EQ(points[2].seconds, 4.0);
  EXPECT_FALSE(points[2].cpu_time);
}

// Finished runs of one kernel whose CPU seconds the model at `rate` gives, each claim taking
// `load` times as long (a machine shared with other work); with `some_unmeasured`, three of them
// (one of each S and of each length) of an older build, without CPU time.
std::vector<store::FinishedRunTiming> loaded_runs(double rate, double load, bool some_unmeasured) {
  std::vector<store::FinishedRunTiming> runs;
  std::int64_t start = 0;
  for (double S : {20.0, 100.0, 1000.0})
    for (std::uint64_t steps : {1'000'000u, 3'000'000u, 10'000'000u}) {
      store::FinishedRunTiming t =
          timing(S, 0.01 * static_cast<double>(runs.size() + 1), start, true);
      t.steps = steps;
      const double cpu = 100.0 * static_cast<double>(steps) / rate;
      t.finished_ms = start + static_cast<std::int64_t>(std::llround(1000 * load * cpu));
      if (!some_unmeasured || runs.size() % 4 != 0) t.cpu_seconds = cpu;  // one of each S and size
      start = t.finished_ms;
      runs.push_back(t);
    }
  return runs;
}

TEST(CostCalibration, RunsWithTheirCpuTimeAreFittedByItNotByTheirClaimsWallTime) {
  // 4e7 particle-steps per CPU second, the claims 2.5x as long: the rate per core is 4e7, not 1.6e7
  const auto points = run_cost_points(loaded_runs(4e7, 2.5, false));
  ASSERT_EQ(points.size(), 9u);
  EXPECT_TRUE(points[0].cpu_time);
  EXPECT_NEAR(points[0].seconds, 100 * 1e6 / 4e7, 1e-12);
  const RunRateFit fit = fit_run_rates(points);
  ASSERT_TRUE(fit.frictionless_rate);
  EXPECT_NEAR(*fit.frictionless_rate, 4e7, 1e-6 * 4e7);
  EXPECT_EQ(fit.frictionless_cpu_runs, 9);
  ASSERT_TRUE(fit.claim_over_cpu);  // the load, for the wall time
  EXPECT_NEAR(*fit.claim_over_cpu, 2.5, 1e-3);
  const MachineCalibration c = refine_with_runs(compiled_in_calibration(), fit);
  EXPECT_EQ(c.origin.frictionless_cpu_runs, 9);
  EXPECT_EQ(c.constants.claim_over_cpu, *fit.claim_over_cpu);
  EXPECT_EQ(c.origin.text(),
            "frictionless: 9 finished runs of the store (CPU time of 9); frictional: compiled-in");
}

TEST(CostCalibration, RunsWithoutCpuTimeFallBackToTheirClaimsWallTime) {
  const auto points = run_cost_points(loaded_runs(4e7, 2.5, true));
  ASSERT_EQ(points.size(), 9u);
  EXPECT_FALSE(points[0].cpu_time);  // the 1st, 5th and 9th have no CPU time
  EXPECT_NEAR(points[0].seconds, 2.5 * 100 * 1e6 / 4e7, 1e-3);
  EXPECT_TRUE(points[1].cpu_time);
  const RunRateFit fit = fit_run_rates(points);
  EXPECT_EQ(fit.frictionless_runs, 9);
  EXPECT_EQ(fit.frictionless_cpu_runs, 6);
  ASSERT_TRUE(fit.frictionless_rate);
  // between the CPU rate and the claims' (1.6e7): a third of the seconds carry the load
  EXPECT_LT(*fit.frictionless_rate, 4e7);
  EXPECT_GT(*fit.frictionless_rate, 1.6e7);
  // the load over what the fit counted: the six's CPU seconds (28 of 42 parts) at 2.5, the three
  // claims (14 parts, already 2.5x) at 1: 2.5 x 42 / (28 + 2.5 x 14) = 5/3
  ASSERT_TRUE(fit.claim_over_cpu);
  EXPECT_NEAR(*fit.claim_over_cpu, 5.0 / 3.0, 1e-3);
  const MachineCalibration c = refine_with_runs(compiled_in_calibration(), fit);
  EXPECT_EQ(c.origin.rates_text(),
            "frictionless: 9 finished runs of the store (CPU time of 6, wall time of 3); "
            "frictional: compiled-in");
}

TEST(CostCalibration, CensoredMedianCountsBoundsOnTheirSide) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(censored_median({})));
  EXPECT_EQ(censored_median({{1, 1}, {2, 2}, {3, 3}}), 2);
  // two "at least 10" push the median up past the exact 2: 1, 2, >=10, >=10 -> between 2 and 10
  EXPECT_EQ(censored_median({{1, 1}, {2, 2}, {10, inf}, {10, inf}}), 2);
  EXPECT_EQ(censored_median({{1, 1}, {2, 2}, {10, inf}, {10, inf}, {10, inf}}), 10);
  // "at most 0.5" counts below whatever the median
  EXPECT_EQ(censored_median({{0, 0.5}, {0, 0.5}, {3, 3}, {4, 4}, {5, 5}}), 3);
}

// A run the strain model would need `model` measured strain for, that measured `factor` times that.
store::FinishedRunTiming strain_run(double I, double mu_p, int grains, double factor, store::RunState state) {
  store::FinishedRunTiming t;
  t.parameters.point = {1000, I, mu_p};
  t.parameters.system.grains = grains;
  t.parameters.convergence.transient_strain = 1;
  t.parameters.convergence.rel_tol = 0.02;
  t.parameters.convergence.min_strain = 0.01;
  t.parameters.convergence.max_strain = 1e6;
  t.state = state;
  t.measuring_start_strain = 1.5;  // 0.5 after transient_strain
  t.strain = t.measuring_start_strain + factor * converging_strain(t.parameters, measured_calibration());
  return t;
}

TEST(CostCalibration, StrainFitScalesTheVariancesPerKernelAndFindsTheirExponentInN) {
  // v_s ∝ N^-1 on this synthetic store: at N 500 the model's v_s times 2 (frictionless) or 3.
  std::vector<store::FinishedRunTiming> runs;
  for (int grains : {250, 500, 1000, 2000})
    for (double I : {0.003, 0.03, 0.3}) {
      runs.push_back(strain_run(I, 0, grains, 2.0 * 500 / grains, store::RunState::converged));
      runs.push_back(strain_run(I, 0.4, grains, 3.0 * 500 / grains, store::RunState::converged));
    }
  const StrainFit fit = fit_run_strains(runs, measured_calibration());
  ASSERT_TRUE(fit.steady_start_after_transient && fit.grains_exponent);
  EXPECT_NEAR(*fit.steady_start_after_transient, 0.5, 1e-12);
  EXPECT_NEAR(*fit.grains_exponent, 1.0, 1e-9);
  ASSERT_TRUE(fit.frictionless_variance_scale && fit.frictional_variance_scale);
  EXPECT_NEAR(*fit.frictionless_variance_scale, 2.0, 1e-9);
  EXPECT_NEAR(*fit.frictional_variance_scale, 3.0, 1e-9);
  const MachineCalibration c = refine_with_strains(compiled_in_calibration(), fit);
  EXPECT_EQ(c.origin.strain_runs, 24);
  EXPECT_EQ(c.origin.text(), "compiled-in; strain model: 24 finished runs of the store");
  // the refined model predicts those runs' measured strain
  for (const auto& run : runs)
    EXPECT_NEAR(converging_strain(run.parameters, c.constants), run.strain - run.measuring_start_strain,
                1e-9 * run.strain);
}

TEST(CostCalibration, StrainFitNeedsARunThatConvergedOnItsOwn) {
  // every run stopped at max_strain: only "at least", the v_s stay
  std::vector<store::FinishedRunTiming> runs;
  for (double I : {0.001, 0.003, 0.01, 0.03, 0.1, 0.3})
    runs.push_back(strain_run(I, 0, 500, 2.0, store::RunState::unconverged));
  const StrainFit fit = fit_run_strains(runs, measured_calibration());
  EXPECT_FALSE(fit.frictionless_variance_scale);
  EXPECT_FALSE(fit.grains_exponent);  // one N
  const MachineCalibration c = refine_with_strains(compiled_in_calibration(), fit);
  EXPECT_EQ(c.constants.variance[0].frictionless, measured_calibration().variance[0].frictionless);
}

// The top wall moves slower than I H at low I (the rate hold keeps the bulk on I): a run takes f(I)
// times the engine's 1/(I dt) steps per strain. Fitted per kernel as f(0.01) (I/0.01)^q over the
// runs that sheared a strain or more; plan's shear steps follow it.
TEST(CostCalibration, StrainFitMeasuresTheStepsPerStrainAndPlanChargesThem) {
  const auto with_steps = [](double I, double mu_p, double f, store::RunState state,
                             double strain = 20) {
    store::FinishedRunTiming t = strain_run(I, mu_p, 500, 1.0, state);
    t.strain = strain;
    // steps = f strain / (I dt)
    t.steps = static_cast<std::uint64_t>(
        std::llround(f * strain * engine::steps_per_strain(t.parameters)));
    return t;
  };
  std::vector<store::FinishedRunTiming> runs;
  // frictionless: f = 1.2 (I/0.01)^-0.05 over I 1e-4..0.1; frictional: 0.9 over less than a decade
  // (no q)
  for (double I : {1e-4, 1e-3, 1e-2, 0.1})
    runs.push_back(with_steps(I, 0, 1.2 * std::pow(I / 0.01, -0.05), store::RunState::unconverged));
  runs.push_back(with_steps(3e-3, 0, 1.2 * std::pow(0.3, -0.05), store::RunState::converged));
  for (double I : {0.01, 0.02, 0.03, 0.05, 0.08})
    runs.push_back(with_steps(I, 0.4, 0.9, store::RunState::converged));
  // not counted: under a strain, failed, or with no steps
  runs.push_back(with_steps(1e-3, 0, 5.0, store::RunState::converged, 0.5));
  runs.push_back(with_steps(1e-3, 0, 5.0, store::RunState::failed));
  runs.push_back(with_steps(1e-3, 0.4, 0.0, store::RunState::converged));
  const StrainFit fit = fit_run_strains(runs, measured_calibration());
  ASSERT_TRUE(fit.frictionless_steps && fit.frictional_steps);
  EXPECT_EQ(fit.steps_runs, 10);
  EXPECT_NEAR(fit.frictionless_steps->at_reference, 1.2, 1e-6);
  EXPECT_NEAR(fit.frictionless_steps->exponent, -0.05, 1e-6);
  EXPECT_NEAR(fit.frictional_steps->at_reference, 0.9, 1e-6);
  EXPECT_EQ(fit.frictional_steps->exponent, 0);  // its I span less than a decade
  const MachineCalibration c = refine_with_strains(compiled_in_calibration(), fit);
  const engine::RunParameters& low = runs.front().parameters;  // I 1e-4, frictionless
  StrainFit without_steps = fit;
  without_steps.frictionless_steps.reset();
  const RunEstimate planned = estimate_run(low, c.constants),
                    before = estimate_run(
                        low,
                        refine_with_strains(compiled_in_calibration(), without_steps).constants);
  const double f = 1.2 * std::pow(0.01, -0.05);
  EXPECT_NEAR(planned.steps_per_strain, f * engine::steps_per_strain(low),
              1e-6 * planned.steps_per_strain);
  EXPECT_NEAR(planned.shear_particle_steps, f * engine::shear_particle_steps(low, planned.strain),
              1e-6 * planned.shear_particle_steps);
  EXPECT_EQ(planned.strain, before.strain);  // the strain is the wall's, as before
  // Too few runs of a kernel: 1 kept.
  const StrainFit thin = fit_run_strains({runs[0], runs[1]}, measured_calibration());
  EXPECT_FALSE(thin.frictionless_steps);
  EXPECT_EQ(compiled_in_calibration().constants.steps_factor(false, 1e-4), 1.0);
}

}  // namespace
}  // namespace granular::sweeps
