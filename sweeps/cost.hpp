#pragma once
// What a campaign costs before it runs: for `granular plan`, POST /api/campaigns and the
// examples' core-hour comments. One model, on top of the engine's own step count
// (engine/cost.hpp: steps per unit strain = 1/(I dt), dt exactly the run's):
//
//   strain      = min(γ_max, γ_transient + max(γ_min, max_s v_s(I) / (f_s rel_tol)²))
//                 (rel_tol > 0)
//                 the stopping rule holds every statistic s of kStoppingStatistics (μ, I, φ, Z,
//                 δZ, E_p, δE_k) that the run's stopping_statistics names to f_s rel_tol; the
//                 relative error of s falls as sqrt(v_s(I)/γ) with the measured strain γ, v_s(I) =
//                 v_s(0.01) (I/0.01)^q_s per kernel (measured: about independent of N at fixed I),
//                 so the run stops when the slowest statistic reaches its tolerance; rel_tol = 0
//                 runs to γ_max
//   γ_transient = transient_strain when the truncation is off (max_transient_strain 0); with it,
//                 min(max_transient_strain, transient_strain + γ_settle), γ_settle the measured
//                 median strain from transient_strain to the start of the steady part (engine
//                 11: the brake's release and the truncation; every run measures)
//   shear steps = strain f(I) / (I dt), f the measured steps per strain over 1/(I dt) (the top
//                 wall's speed: CostCalibration::steps_factor)
//   preparation = t_prep · H / (v_fall(S) dt) steps, once per prepared packing (shared by the
//                 runs that differ only in I)
//   core-seconds = N (shear steps + preparation steps) / rate(kernel, S) + run overhead
//                 + samples · N · (sample cost, with or without the Γ̇ p.d.f.)
//
// The constants are measured, not guessed: bench/cost_model.py fits them on measured runs and
// checks the prediction on others (docs/perf/cost_model.md).
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "engine/parameters.hpp"
#include "engine/statistics/convergence.hpp"

namespace granular::sweeps {

// v_s(0.01) per kernel and its exponent q_s in I, for one statistic of the stopping rule:
// (relative error of s, relative to max(|s|, its scale floor))² × measured strain.
struct StatisticVariance {
  double frictionless = 0;
  double frictional = 0;
  double exponent = 0;
};

struct CostCalibration {
  // particle-steps per core-second of the shear phase, per contact kernel
  double frictionless_rate = 5.0e7;
  double frictional_rate = 4.0e7;
  // core-seconds per grain per sample (measurements), without and with the Γ̇ p.d.f.
  double sample_seconds_per_grain = 0;
  double gamma_pdf_sample_seconds_per_grain = 0;
  // v_s(I) of each statistic of engine::statistics::kStoppingStatistics, in its order
  // (bench/cost_model.py validate on the validation campaign's store and docs/results, engine 5:
  // 42 runs, N 500 and 2000, I 3e-3..0.2; a single run scatters about its v_s by a factor
  // 1.6-4.4, docs/perf/cost_model.md)
  std::array<StatisticVariance, engine::statistics::kStoppingStatistics.size()> variance = {{
      {2.84e-3, 2.05e-3, 0.54},   // mu
      {5.35e-3, 9.73e-3, -0.96},  // I: the measured rate fluctuates more at low I
      {1.45e-6, 3.78e-6, 0.50},   // phi
      {3.48e-5, 4.02e-5, 1.04},   // Z
      {2.50e-4, 3.70e-4, 0.39},   // dZ (relative to max(|dZ|, 1))
      {7.34e-4, 1.17e-3, 0.72},   // Ep
      {3.62e-3, 1.69e-2, -0.43},  // dEk
  }};
  // v_s ∝ (N / variance_reference_grains)^-variance_grains_exponent: a larger cell averages over
  // more grains per strain. 0 in the compiled-in calibration (fitted on N 500 and 2000 of engine 5
  // as about independent of N); the store's finished runs measure it (engine 11: about 0.8).
  double variance_reference_grains = 500;
  double variance_grains_exponent = 0;
  // The median strain from transient_strain to the start of the steady part: engine 11 on 46 runs
  // (docs/results/steady_detection.md: the paper's cell with a 10-strain budget, 30 runs, and the
  // demo, 16), quartiles 0 and 2.5, longest at I 0.2. Engines ≤ 10 measured from a median 9.3
  // strain (engine 5) and some runs never, above I 0.25.
  double steady_start_after_transient = 0.8;
  // preparation time per unit height at a fall speed of 1 (sqrt(m/P) per d)
  double preparation_time_per_height = 3.5;
  // The rate's dependence on S, per kernel: rate(S) = rate (S / rate_reference_stiffness)^exponent
  // (softer grains overlap more: more contacts per grain, more work per step). 0 in the compiled-in
  // calibration; a probe or the store's finished runs measure it (sweeps/cost_calibration.hpp).
  double rate_reference_stiffness = 1000;
  double frictionless_stiffness_exponent = 0;
  double frictional_stiffness_exponent = 0;
  // The shear's steps per unit strain over the engine's 1/(I dt), per kernel: f(I) =
  // f(0.01) (I/0.01)^q. A run's strain is the top wall's, and the rate hold sets the wall's speed
  // so that the bulk measures I: where the wall moves slower than I H, the run takes more steps
  // per strain than 1/(I dt) (isostatic_stiff, μp 0, S 1000-2000, I 2.4-5.1e-5: the final V
  // 0.6 I H, 1.1-1.6 times the steps). 1 in the compiled-in calibration; the store's finished
  // runs measure it (sweeps/cost_calibration.hpp fit_run_strains).
  struct StepsFactor {
    double at_reference = 1;  // f(0.01)
    double exponent = 0;      // q
  };
  StepsFactor frictionless_steps, frictional_steps;
  double steps_factor(bool frictional, double inertial_number) const {
    const StepsFactor& f = frictional ? frictional_steps : frictionless_steps;
    return f.at_reference * std::pow(inertial_number / 0.01, f.exponent);
  }
  // Seconds every run costs beyond its particle-steps (start-up, the store's writes); measured
  // from finished runs, 0 otherwise.
  double run_overhead_seconds = 0;
  // Wall seconds of a claim per CPU second of its run, as the store's finished runs on this host
  // measured them: the share of a core a campaign's run gets here (a loaded machine: > 1). The
  // rates are per CPU second; the wall time on local cores is the core-seconds times this. 1
  // without such runs (compiled-in, the probe's rates, or rates fitted to claim time only); in a
  // store whose older runs have no CPU time, those count 1 (their rates already hold the load).
  double claim_over_cpu = 1;
};
// The constants fitted by bench/cost_model.py on this project's machine.
const CostCalibration& measured_calibration();

struct RunEstimate {
  double dt = 0;                   // the run's time step (the engine's)
  double steps_per_strain = 0;     // 1/(I dt) times the calibration's steps_factor
  double strain = 0;               // expected total shear strain at the end of the run
  double transient_strain = 0;     // of which before measuring
  const char* slowest = "";        // the statistic that decides when it stops ("" if none does)
  double shear_particle_steps = 0;
  double preparation_particle_steps = 0;  // 0 when another run of the plan prepares its packing
  double particle_steps = 0;       // shear + preparation
  double core_seconds = 0;
  // The shear's core-seconds per unit strain (the preparation left out): what more strain on the
  // run, or less of it, costs.
  double shear_core_seconds_per_strain() const {
    return strain > 0 ? core_seconds * (shear_particle_steps / particle_steps) / strain : 0;
  }
};

// The measured strain at which the slowest statistic of the run's stopping rule meets its
// tolerance, max_s v_s(I) / (f_s rel_tol)², before min_strain and max_strain (0 with rel_tol 0).
double converging_strain(const engine::RunParameters& run, const CostCalibration& calibration);

// The scheduling policy: a run's cost in the claim order (store::StoreOptions::run_cost; lower
// runs first, after priority): the particle-steps to max_strain, engine::shear_particle_steps
// with the run's own dt. Only the order matters. Not estimate_run's core-seconds: the stores of
// existing campaigns hold this number, and a run's share of a packing depends on its campaign.
double scheduling_cost(const engine::RunParameters& run);

// One run on its own (its packing prepared for it).
RunEstimate estimate_run(const engine::RunParameters& run, const CostCalibration& calibration = measured_calibration());

struct CampaignEstimate {
  std::vector<RunEstimate> runs;  // in the order of the runs given
  double particle_steps = 0;
  double core_seconds = 0;
  std::size_t longest = 0;        // index of the run with the most core-seconds
};

// Every run, with each prepared packing counted once (runs sharing grains, height,
// polydispersity, S, μp, seed, e and k_t/k_n share it, as the store's packing cache does).
CampaignEstimate estimate_campaign(const std::vector<engine::RunParameters>& runs,
                                   const CostCalibration& calibration = measured_calibration());

// Wall time on `slots` cores running one run each: the runs cheapest first by this estimate (a
// model of the claim order, which ranks by priority and scheduling_cost), each started on the
// first free core (list scheduling); each run's core-seconds times `claim_over_cpu` (the local
// machine's load, CostCalibration::claim_over_cpu; 1 for other machines, e.g. Slurm nodes).
double wall_seconds(const CampaignEstimate& estimate, int slots, double claim_over_cpu = 1);

}  // namespace granular::sweeps
