// Whole runs: determinism, chunking, phases, statuses, validation, prepared packings, extend.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::expect_identical;
using testing::results_of;
using testing::same_bits;
using testing::run_to_end;
using testing::small_run;

TEST(Simulation, RunsThroughItsPhasesAndReportsFiniteStatistics) {
  Simulation simulation(small_run());
  EXPECT_EQ(simulation.progress().phase, Phase::preparing);
  bool saw_transient = false, saw_measuring = false;
  while (!simulation.done()) {
    const Progress p = simulation.advance(200);
    saw_transient |= p.phase == Phase::transient;
    saw_measuring |= p.phase == Phase::measuring;
  }
  EXPECT_TRUE(saw_transient);
  EXPECT_TRUE(saw_measuring);
  const RunResults r = simulation.results();
  EXPECT_EQ(r.status, RunStatus::unconverged);  // 10 samples: too few independent ones
  EXPECT_GE(r.strain, 0.3);
  EXPECT_GT(r.preparation_steps, 0u);
  for (const Estimate& e : {r.mu, r.mu_top, r.mu_bot, r.mu_bulk, r.phi, r.I, r.Z, r.Z_nr, r.zeta, r.dZ, r.dEk, r.Ep, r.H}) {
    EXPECT_TRUE(std::isfinite(e.mean));
    EXPECT_TRUE(std::isfinite(e.error));
  }
  EXPECT_GT(r.mu.mean, 0.05);
  EXPECT_GT(r.phi.mean, 0.5);
  EXPECT_LT(r.phi.mean, 0.95);
  EXPECT_TRUE(std::isfinite(r.dGamma));
  EXPECT_DOUBLE_EQ(r.slip, r.slip_bottom + r.slip_top);
  EXPECT_FALSE(r.gamma_pdf.density.empty());
  // One sample per sample_strain from the start of shear.
  EXPECT_NEAR(static_cast<double>(r.series.size()), 0.3 / 0.02, 1.0);
  for (const Sample& s : r.series) EXPECT_TRUE(std::isfinite(s.mu) && std::isfinite(s.H) && std::isfinite(s.Ep));
}

TEST(Simulation, SameInputsGiveBitIdenticalRuns) {
  Simulation a(small_run()), b(small_run());
  run_to_end(a);
  run_to_end(b);
  EXPECT_EQ(a.checkpoint(), b.checkpoint());
  expect_identical(a.results(), b.results());
}

TEST(Simulation, ADifferentSeedGivesADifferentRun) {
  RunParameters other = small_run();
  other.system.seed = 2;
  Simulation a(small_run()), b(other);
  run_to_end(a);
  run_to_end(b);
  EXPECT_NE(a.results().mu.mean, b.results().mu.mean);
}

TEST(Simulation, ChunkingNeverChangesTheResult) {
  Simulation whole(small_run()), pieces(small_run());
  run_to_end(whole);
  std::uint64_t chunk = 1;
  while (!pieces.done()) {
    pieces.advance(chunk);
    chunk = chunk * 3 % 997 + 1;  // uneven chunks
  }
  EXPECT_EQ(whole.checkpoint(), pieces.checkpoint());
}

TEST(Simulation, FrictionlessRunHasNoSlidingContacts) {
  Simulation simulation(small_run(0.0));
  run_to_end(simulation);
  const RunResults r = simulation.results();
  EXPECT_EQ(r.zeta.mean, 0.0);
  EXPECT_EQ(r.zeta_fraction.mean, 0.0);
  EXPECT_NEAR(r.dZ.mean, 4.0 - r.Z.mean, 1e-12);
  // Without friction ζ does not enter δZ: the seed's reading is ours, bit for bit.
  EXPECT_EQ(r.dZ_zeta_fraction.mean, r.dZ.mean);
  EXPECT_EQ(r.dZ_bulk_zeta_fraction.mean, r.dZ_bulk.mean);
}

TEST(Simulation, TheSeedsReadingsAreMeasuredBesideOurs) {
  // docs/results/definitions.md: each disputed statistic as the seed defines it, next to ours
  // (the wider Γ̇ kernels only when asked for).
  RunParameters asked = small_run();
  asked.measure.gamma_wide_kernels = true;
  const RunResults r = testing::results_of(asked);
  // δZ with ζ = the fraction of sliding contacts: per sample dZ − dZ_zeta_fraction = ζ −
  // ζ_fraction.
  EXPECT_TRUE(std::isfinite(r.dZ_zeta_fraction.mean) &&
              std::isfinite(r.dZ_bulk_zeta_fraction.mean));
  EXPECT_NEAR(r.dZ.mean - r.dZ_zeta_fraction.mean, r.zeta.mean - r.zeta_fraction.mean, 1e-12);
  EXPECT_LT(r.dZ_zeta_fraction.mean, r.dZ.mean);  // ζ_fraction < ζ once Z + N_gw/N > 2
  // φ: the whole cell, and the bulk's with the overlap lenses counted once (less than ours).
  EXPECT_GT(r.phi_cell.mean, 0.5);
  EXPECT_LT(r.phi_cell.mean, 1.0);
  EXPECT_LT(r.phi_overlap_corrected.mean, r.phi.mean);
  EXPECT_GT(r.phi_overlap_corrected.mean, r.phi.mean - 0.05);
  // δE_p over the grains is of the order of E_p per grain; over 1-strain blocks this 0.3-strain
  // run has none.
  EXPECT_GT(r.dEp_grains.mean, 0.0);
  EXPECT_LT(r.dEp_grains.mean, 10 * r.Ep.mean);
  EXPECT_TRUE(std::isnan(r.dEp_blocks));
  // Γ̇ with wider Gaussians: measured, and smoother than with κ = d.
  EXPECT_TRUE(std::isfinite(r.dGamma_kappa1p5) && std::isfinite(r.dGamma_kappa2));
  EXPECT_LT(r.dGamma_kappa2, r.dGamma);
  // Not asked for, they are not measured, and nothing else changes by a bit.
  const RunResults plain = testing::results_of(small_run());
  EXPECT_TRUE(std::isnan(plain.dGamma_kappa1p5) && std::isnan(plain.dGamma_kappa2));
  EXPECT_EQ(plain.dGamma, r.dGamma);
  EXPECT_EQ(plain.mu.mean, r.mu.mean);
}

TEST(Simulation, TheSeedsGammaNormalisationIsMeasuredWhenAskedAndChangesNothingElse) {
  RunParameters asked = small_run();
  asked.measure.gamma_mean_rate = true;
  const RunResults r = testing::results_of(asked), plain = testing::results_of(small_run());
  EXPECT_TRUE(std::isnan(plain.dGamma_mean_rate));
  // At I 0.1 the snapshots' rates vary little: the two normalisations are close.
  ASSERT_TRUE(std::isfinite(r.dGamma_mean_rate));
  EXPECT_GT(r.dGamma_mean_rate, 0.5 * r.dGamma);
  EXPECT_LT(r.dGamma_mean_rate, 2 * r.dGamma);
  // Every other number, the histogram and the series, bit for bit.
  RunResults without = r;
  without.dGamma_mean_rate = plain.dGamma_mean_rate;
  testing::expect_identical(without, plain);
}

TEST(Simulation, TheRotationalEnergyIsMeasuredWhenAskedAndChangesNothingElse) {
  RunParameters asked = small_run();
  asked.measure.rotational_energy = true;
  const RunResults r = testing::results_of(asked), plain = testing::results_of(small_run());
  EXPECT_TRUE(std::isnan(plain.dEk_rot.mean));
  ASSERT_TRUE(std::isfinite(r.dEk_rot.mean));
  EXPECT_GT(r.dEk_rot.mean, 0);
  EXPECT_TRUE(std::isfinite(r.dEk_rot.error));
  // Every other number and the series, bit for bit.
  RunResults without = r;
  without.dEk_rot = plain.dEk_rot;
  testing::expect_identical(without, plain);
}

TEST(Simulation, FrictionlessGrainsDoNotTurnSoTheirRotationalEnergyIsTheMeanFlowsOwn) {
  // μp = 0: ω stays 0, so a sample's dEk_rot is ⟨½ J⟩ (γ̇_s/2)², J = ½ m r², between the smallest
  // and the largest grain's ½ J times (γ̇_s/2)²; averaged, it is near ⟨½ J⟩ (I/2)².
  RunParameters asked = small_run(0.0);
  asked.measure.rotational_energy = true;
  const RunResults r = testing::results_of(asked);
  ASSERT_TRUE(std::isfinite(r.dEk_rot.mean));
  const double I = r.I.mean,
               mean_grain_half_J = 0.5 * 0.5 * 0.5 * 0.5;  // m 1, r 0.5 for the mean grain
  EXPECT_GT(r.dEk_rot.mean, 0.5 * mean_grain_half_J * (I / 2) * (I / 2));
  EXPECT_LT(r.dEk_rot.mean, 2.0 * mean_grain_half_J * (I / 2) * (I / 2));
}

TEST(Simulation, TheFractionOfSlidingContactsIsAtMostTwiceZetaOverZ) {
  // ζ_fraction = 2 ζ / (Z + N_gw/N) per sample: below 2ζ/Z by the wall contacts' share.
  const RunResults r = testing::results_of(small_run());
  EXPECT_GT(r.zeta_fraction.mean, 0.0);
  EXPECT_LT(r.zeta_fraction.mean, 1.0);
  EXPECT_GT(r.zeta_fraction.error, 0.0);
  EXPECT_LT(r.zeta_fraction.mean, 2 * r.zeta.mean / r.Z.mean);
  EXPECT_GT(r.zeta_fraction.mean, 0.5 * 2 * r.zeta.mean / r.Z.mean);
}

TEST(Simulation, ConvergesWhenTheErrorIsBelowTolerance) {
  RunParameters p = small_run();
  // Every statistic must pass, I and φ included: a 40-grain cell's bulk I wanders over a strain,
  // and its δE_k halves can disagree for several strain (the sanitizer build's realization: 0.0136
  // then 0.0177 at strain 8), so it gets 20.
  p.convergence.max_strain = 20.0;
  p.convergence.min_strain = 0.5;
  p.convergence.rel_tol = 0.2;
  p.measure.sample_strain = 0.005;
  p.measure.gamma_pdf = false;
  Simulation simulation(p);
  run_to_end(simulation);
  const RunResults r = simulation.results();
  EXPECT_EQ(r.status, RunStatus::converged) << r.message;
  EXPECT_LT(r.strain, 20.0);
  EXPECT_LE(r.mu.error / r.mu.mean, 0.2);
  EXPECT_TRUE(std::isnan(r.dGamma));  // not asked for, not computed
}

TEST(Simulation, AStoppingRuleOnMuAloneStopsNoLaterAndSaysSo) {
  RunParameters p = small_run();
  p.convergence.max_strain = 20.0;  // as above: all seven statistics may need it
  p.convergence.min_strain = 0.5;
  p.convergence.rel_tol = 0.2;
  p.measure.sample_strain = 0.005;
  p.measure.gamma_pdf = false;
  Simulation every_statistic(p);
  run_to_end(every_statistic);
  p.convergence.stopping_statistics = 1;  // μ only
  Simulation mu_alone(p);
  run_to_end(mu_alone);
  const RunResults all = every_statistic.results(), mu = mu_alone.results();
  ASSERT_EQ(mu.status, RunStatus::converged) << mu.message;
  // the same trajectory, fewer tests: it can only stop at the same sample or earlier
  EXPECT_LE(mu.strain, all.strain);
  EXPECT_LE(mu.mu.error / mu.mu.mean, 0.2);
  EXPECT_NE(mu.message.find("; mu within tolerance"), std::string::npos) << mu.message;
  EXPECT_NE(all.message.find("mu, I, phi, Z, dZ, Ep and dEk all within tolerance"), std::string::npos) << all.message;
}

// Held to an unreachable rel_tol the scene runs to max_strain; with sign_stop it stops once
// δZ_bulk is 3 errors clear, converged, on the same trajectory up to there.
TEST(Simulation, ASignStopRunStopsOnceDZBulksSignIsThreeErrorsClear) {
  RunParameters p = testing::sign_stop_scene();
  const RunResults held = results_of(p);
  p.convergence.sign_stop = kSignStopDZBulk;
  const RunResults sign = results_of(p);
  ASSERT_EQ(held.status, RunStatus::unconverged) << held.message;
  ASSERT_EQ(sign.status, RunStatus::converged) << sign.message;
  EXPECT_LT(sign.strain, held.strain);
  EXPECT_GE(std::abs(sign.dZ_bulk.mean), 3 * sign.dZ_bulk.error);
  EXPECT_EQ(sign.message.rfind("dZ_bulk's sign settled: ", 0), 0u) << sign.message;
  // Its error is honest, only larger: the same sign as the full run's, within their errors.
  EXPECT_GT(sign.dZ_bulk.mean * held.dZ_bulk.mean, 0);
  EXPECT_LE(std::abs(sign.dZ_bulk.mean - held.dZ_bulk.mean),
            3 * std::hypot(sign.dZ_bulk.error, held.dZ_bulk.error));
}

TEST(Simulation, ShearStartsFromTheAffineFlow) {
  // Right after preparation the grains move with u(y) = V (y − y_bottom)/H: the first sample's
  // measured I is already near the target, not ~0 as for a start from rest.
  RunParameters p = small_run();
  p.measure.sample_strain = 0.000625;  // the 8 samples a run must at least take
  p.convergence.transient_strain = 0.005;
  p.convergence.min_strain = 0.005;
  p.convergence.max_strain = 0.01;
  p.convergence.rel_tol = 0;
  Simulation simulation(p);
  run_to_end(simulation);
  const RunResults r = simulation.results();
  ASSERT_TRUE(std::isfinite(r.I.mean)) << r.message;
  EXPECT_NEAR(r.I.mean, p.point.inertial_number, 0.3 * p.point.inertial_number);
}

// The mean of a sampled series over the samples after `from` (in strain).
double mean_after(const std::vector<Sample>& series, double from, double Sample::*field) {
  double sum = 0;
  int count = 0;
  for (const Sample& s : series)
    if (s.strain > from + 1e-9) sum += s.*field, ++count;
  return count > 0 ? sum / count : std::nan("");
}

// 200 grains in a gap of 10, sampled every 0.01 strain after a transient of 0.5:
// the truncation tests' cell (rel_tol and the strains set by each test).
RunParameters recorded_cell() {
  RunParameters p = small_run();
  p.system.grains = 200;
  p.system.height = 10;
  p.system.bulk_margin = 2;
  p.measure.sample_strain = 0.01;
  p.measure.gamma_pdf = false;
  p.convergence.transient_strain = 0.5;
  return p;
}

TEST(Simulation, TheSteadyPartIsDecidedFromTheWholeRecordAndEveryStatisticIsItsMean) {
  // A cell of 200 grains sheared 6 strain: every sample from transient_strain on is recorded,
  // the steady part starts where the truncation puts it (within the first half of the record),
  // the message says where and why, and μ, I and H are the means of the series from there.
  RunParameters p = recorded_cell();
  p.convergence.max_transient_strain = 10;
  p.convergence.max_strain = 6;
  p.convergence.rel_tol = 0;
  const RunResults r = results_of(p);
  EXPECT_EQ(r.status, RunStatus::unconverged);
  ASSERT_TRUE(std::isfinite(r.measuring_start_strain)) << r.message;
  EXPECT_GE(r.measuring_start_strain, 0.5);
  EXPECT_LE(r.measuring_start_strain, 0.5 + 0.5 * (6 - 0.5) + p.measure.sample_strain);
  EXPECT_NE(r.message.find("measured from strain"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("reached max_strain 6"), std::string::npos) << r.message;
  EXPECT_NEAR(r.mu.mean, mean_after(r.series, r.measuring_start_strain, &Sample::mu), 1e-12);
  EXPECT_NEAR(r.I.mean, mean_after(r.series, r.measuring_start_strain, &Sample::I), 1e-12);
  EXPECT_NEAR(r.H.mean, mean_after(r.series, r.measuring_start_strain, &Sample::H), 1e-12);
  EXPECT_TRUE(std::isfinite(r.wall_imbalance) && std::isfinite(r.dH_err) && std::isfinite(r.I_lower.mean));
  // The energy ledger is cut at the same sample: the balance of the steady part closes.
  EXPECT_LT(std::abs(r.energy_balance_residual), 0.01);
}

TEST(Simulation, TheSteadyPartBeginsNoLaterThanMaxTransientStrain) {
  RunParameters p = recorded_cell();
  p.convergence.max_transient_strain = 0.6;
  p.convergence.max_strain = 4;
  p.convergence.rel_tol = 0;
  const RunResults r = results_of(p);
  ASSERT_TRUE(std::isfinite(r.measuring_start_strain)) << r.message;
  EXPECT_LE(r.measuring_start_strain, 0.6 + p.measure.sample_strain) << r.message;
}

TEST(Simulation, WhileRecordingVIsHeldOnTheTargetWindowByWindow) {
  // From the end of the braked transient on, after each 0.25 strain of samples
  // V → V (I/Ī_window)^½ (within a factor 1.1) and nowhere else; the samples are kept, and the
  // work of those changes is booked, so the energy balance still closes.
  RunParameters p = small_run();
  p.point.stiffness = 1000;
  p.system.grains = 300;
  p.system.height = 15;
  p.system.bulk_margin = 3;
  p.measure.sample_strain = 0.01;
  p.measure.gamma_pdf = false;
  p.convergence.transient_strain = 1;
  p.convergence.max_transient_strain = 1;  // the record starts at strain 1 whatever the layer does
  p.convergence.max_strain = 5.2;  // not at a window's end, where V changes after the last sample
  p.convergence.rel_tol = 0;
  const RunResults r = results_of(p);
  ASSERT_TRUE(std::isfinite(r.measuring_start_strain)) << r.message;
  std::size_t first = 0;
  while (r.series[first].strain <= p.convergence.transient_strain + 0.5 * p.measure.sample_strain) ++first;
  const std::size_t window = 25;  // 0.25 strain
  int windows = 0, changes = 0;
  for (std::size_t start = first; start + window < r.series.size(); start += window, ++windows) {
    double sum = 0;
    for (std::size_t k = start; k < start + window; ++k) {
      EXPECT_TRUE(same_bits(r.series[k].V, r.series[start].V)) << "V changed inside a window at sample " << k;
      sum += r.series[k].I;
    }
    const double window_rate = sum / static_cast<double>(window);
    const double expected = std::clamp(std::sqrt(p.point.inertial_number / window_rate), 1 / 1.1, 1.1);
    const double factor = r.series[start + window].V / r.series[start].V;
    EXPECT_NEAR(factor, expected, 1e-12) << "after the window from sample " << start;
    if (factor != 1) ++changes;
  }
  EXPECT_GE(windows, 12);
  EXPECT_GE(changes, 1);
  EXPECT_LT(std::abs(r.energy_balance_residual), 0.01);
  // wall_speed_factor: the final V over I_target H (H the gap then, within its wander).
  EXPECT_NEAR(r.wall_speed_factor, r.series.back().V / (p.point.inertial_number * r.series.back().H), 0.03);
}

TEST(Simulation, MaxTransientStrainZeroMeasuresTheWholeRecord) {
  // The truncation off: the steady part is every sample after transient_strain.
  RunParameters p = small_run();
  ASSERT_EQ(p.convergence.max_transient_strain, 0);
  p.convergence.rel_tol = 0;
  const RunResults r = results_of(p);
  EXPECT_NEAR(r.measuring_start_strain, p.convergence.transient_strain, p.measure.sample_strain);
  EXPECT_NEAR(r.mu.mean, mean_after(r.series, r.measuring_start_strain, &Sample::mu), 1e-12);
  EXPECT_NE(r.message.find("every statistic steady from the start of the record"), std::string::npos) << r.message;
}

TEST(Simulation, ExtendingAFinishedRunEqualsRunningLongerFromTheStart) {
  RunParameters longer = small_run();
  longer.convergence.max_strain = 0.4;
  Simulation extended(small_run()), direct(longer);
  run_to_end(extended);
  EXPECT_EQ(extended.results().status, RunStatus::unconverged);
  extended.extend(0.4);
  EXPECT_FALSE(extended.done());
  run_to_end(extended);
  run_to_end(direct);
  expect_identical(extended.results(), direct.results());
}

TEST(Simulation, PreparedPackingStartsAnotherRunBitIdentically) {
  Simulation first(small_run());
  EXPECT_TRUE(first.prepared_packing().empty());
  run_to_end(first);
  const std::vector<std::byte> packing = first.prepared_packing();
  ASSERT_FALSE(packing.empty());

  RunParameters faster = small_run();
  faster.point.inertial_number = 0.2;  // preparation does not depend on I
  Simulation reused(faster, packing), fresh(faster);
  EXPECT_EQ(reused.progress().phase, Phase::transient);
  run_to_end(reused);
  run_to_end(fresh);
  expect_identical(reused.results(), fresh.results());
  EXPECT_EQ(reused.results().preparation_steps, first.results().preparation_steps);

  RunParameters stiffer = small_run();
  stiffer.point.stiffness = 200;
  EXPECT_THROW(Simulation(stiffer, packing), CheckpointError);
}

// The grains overlap past the linear law's validity bound: the run stops `overlap_bound` (not
// `unstable`: the integration did not fail) with a message naming the bound and the advice.
TEST(Simulation, TooSoftGrainsStopAtTheOverlapBoundWithAdvice) {
  RunParameters p = small_run();
  p.point.stiffness = 2;
  p.point.inertial_number = 0.5;
  p.system.dt_fraction = 0.05;
  Simulation simulation(p);
  run_to_end(simulation);
  const RunResults r = simulation.results();
  ASSERT_EQ(r.status, RunStatus::overlap_bound) << r.message;
  EXPECT_NE(r.message.find("validity bound overlap_limit"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("raise S"), std::string::npos) << r.message;
  // Stopped for good: extend does not reopen it (it would cross the bound again).
  simulation.extend(2 * p.convergence.max_strain);
  EXPECT_TRUE(simulation.done());
  EXPECT_EQ(simulation.results().status, RunStatus::overlap_bound);
  for (const Sample& s : r.series) EXPECT_TRUE(std::isfinite(s.mu) && std::isfinite(s.H));
}

// The shear transient is discarded, so a contact past the validity bound there is noted, not
// the end of the run; a crossing while measuring ends it. S 15: this cell's transient crosses
// 0.5 r from strain 0.59 (95 steps, under the transient's wall brake), and its flow from strain 1
// to 1.5 stays below 0.43 r.
TEST(Simulation, ACrossingOfTheOverlapBoundInTheDiscardedTransientIsNotedAndTheRunGoesOn) {
  RunParameters p = small_run();
  p.point.stiffness = 15;
  p.convergence.transient_strain = 1;
  p.convergence.max_strain = 1.5;
  p.convergence.rel_tol = 0;
  const RunResults r = results_of(p);
  EXPECT_EQ(r.status, RunStatus::unconverged) << r.message;
  EXPECT_NE(r.message.find("the transient (discarded) went past the validity bound overlap_limit 0.5 r"),
            std::string::npos)
      << r.message;
  EXPECT_LT(r.overlap_max, p.system.overlap_limit);

  // A bound the measured flow does cross (its deepest contact is 0.43 r) still ends the run.
  p.system.overlap_limit = 0.3;
  const RunResults bounded = results_of(p);
  EXPECT_EQ(bounded.status, RunStatus::overlap_bound) << bounded.message;
  EXPECT_GE(bounded.measuring_start_strain, 1.0);
}

struct BadParameter {
  const char* field;
  void (*spoil)(RunParameters&);
};

TEST(Validation, NamesTheFieldTheValueAndTheRule) {
  const BadParameter cases[] = {
      {"S", [](RunParameters& p) { p.point.stiffness = -5; }},
      {"S", [](RunParameters& p) { p.point.stiffness = std::nan(""); }},
      {"I", [](RunParameters& p) { p.point.inertial_number = 0; }},
      {"mu_p", [](RunParameters& p) { p.point.friction = -0.1; }},
      {"grains", [](RunParameters& p) { p.system.grains = 1; }},
      {"grains", [](RunParameters& p) { p.system.grains = 10; }},  // too narrow for H = 50
      {"height", [](RunParameters& p) { p.system.height = 2; }},
      {"polydispersity", [](RunParameters& p) { p.system.polydispersity = 0.7; }},
      {"restitution", [](RunParameters& p) { p.system.restitution = 0; }},
      {"restitution", [](RunParameters& p) { p.system.restitution = 1.2; }},
      {"restitution", [](RunParameters& p) { p.system.restitution = 0.1; }},  // overdamped
      {"kt_over_kn", [](RunParameters& p) { p.system.kt_over_kn = 0; }},
      {"dt_fraction", [](RunParameters& p) { p.system.dt_fraction = 0.5; }},
      {"bulk_margin", [](RunParameters& p) { p.system.bulk_margin = 30; }},
      {"wall_mass_ratio", [](RunParameters& p) { p.system.wall_mass_ratio = 0; }},
      {"transient_strain", [](RunParameters& p) { p.convergence.transient_strain = -1; }},
      {"max_transient_strain", [](RunParameters& p) { p.convergence.max_transient_strain = -1; }},
      {"max_transient_strain", [](RunParameters& p) { p.convergence.max_transient_strain = 1; }},  // < transient
      {"min_strain", [](RunParameters& p) { p.convergence.min_strain = -1; }},
      {"max_strain", [](RunParameters& p) { p.convergence.max_strain = 1; }},
      {"rel_tol", [](RunParameters& p) { p.convergence.rel_tol = -0.1; }},
      {"sample_strain", [](RunParameters& p) { p.measure.sample_strain = 0; }},
      // Range and meaning (issue 21): numbers a typo gives, refused before they reach the planner.
      {"S", [](RunParameters& p) { p.point.stiffness = 1e300; }},
      {"S", [](RunParameters& p) { p.point.stiffness = 1.01e7; }},
      {"S", [](RunParameters& p) { p.point.stiffness = 0.5; }},
      {"I", [](RunParameters& p) { p.point.inertial_number = 1e-300; }},
      {"I", [](RunParameters& p) { p.point.inertial_number = 0.99e-6; }},
      {"sample_strain", [](RunParameters& p) { p.measure.sample_strain = 1e-300; }},
      // 7 samples between transient_strain and max_strain
      {"sample_strain", [](RunParameters& p) { p.measure.sample_strain = (p.convergence.max_strain - p.convergence.transient_strain) / 7; }},
  };
  validate(RunParameters{});  // the defaults are valid
  for (const BadParameter& c : cases) {
    RunParameters p;
    c.spoil(p);
    try {
      validate(p);
      ADD_FAILURE() << c.field << " accepted";
    } catch (const ParameterError& error) {
      EXPECT_EQ(error.field(), c.field);
      EXPECT_FALSE(error.value().empty());
      EXPECT_FALSE(error.rule().empty());
    }
  }
  RunParameters bad;
  bad.point.stiffness = -5;
  EXPECT_THROW(Simulation{bad}, ParameterError);
}

TEST(Validation, AcceptsTheBoundsOfSIAndSampleStrain) {
  RunParameters p;
  p.point.stiffness = 1e7;
  p.point.inertial_number = 1e-6;
  validate(p);
  p.point.stiffness = 1;
  p.point.inertial_number = 1;
  validate(p);
  // exactly 8 samples, the window written as a difference (0.06 - 0.02 is 0.0399999...)
  p.convergence.transient_strain = 0.02;
  p.convergence.max_strain = 0.06;
  p.convergence.min_strain = 0.02;
  p.measure.sample_strain = 0.005;
  validate(p);
  p.convergence.max_strain = 1e6;
  p.measure.sample_strain = 1e-6;
  validate(p);
  p.convergence.max_strain = 1.01e6;
  EXPECT_THROW(validate(p), ParameterError);
}

}  // namespace
}  // namespace granular::engine
