#pragma once
// What a campaign costs before it runs: for `granular plan`, POST /api/campaigns and the
// examples' core-hour comments. One model, on top of the engine's own step count
// (engine/cost.hpp: steps per unit strain = 1/(I dt), dt exactly the run's):
//
//   strain      = min(γ_max, γ_transient + max(γ_min, v_μ(I) / rel_tol²))          (rel_tol > 0)
//                 the relative error of μ falls as sqrt(v_μ(I)/γ) with the measured strain γ,
//                 v_μ(I) = v_μ(0.01) (I/0.01)^q per kernel (measured: about independent of N
//                 at fixed I), so the run stops when it reaches rel_tol; rel_tol = 0 runs to γ_max
//   preparation = t_prep · H / (v_fall(S) dt) steps, once per prepared packing (shared by the
//                 runs that differ only in I)
//   core-seconds = N (shear steps + preparation steps) / rate(kernel)
//                 + samples · N · (sample cost, with or without the Γ̇ p.d.f.)
//
// The constants are measured, not guessed: bench/cost_model.py fits them on a calibration set
// of runs and checks the prediction on others (docs/perf/cost_model.md).
#include <cstddef>
#include <vector>

#include "engine/parameters.hpp"

namespace granular::sweeps {

struct CostCalibration {
  // particle-steps per core-second of the shear phase, per contact kernel
  double frictionless_rate = 5.0e7;
  double frictional_rate = 4.0e7;
  // core-seconds per grain per sample (measurements), without and with the Γ̇ p.d.f.
  double sample_seconds_per_grain = 0;
  double gamma_pdf_sample_seconds_per_grain = 0;
  // v_μ(0.01): (relative error of μ)² × measured strain at I = 0.01, per kernel, and its
  // exponent in I (convergence of μ)
  double frictionless_mu_variance = 1.5e-3;
  double frictional_mu_variance = 1.1e-3;
  double mu_variance_exponent = 0.6;
  // preparation time per unit height at a fall speed of 1 (sqrt(m/P) per d)
  double preparation_time_per_height = 3.5;
};

// The constants fitted by bench/cost_model.py on this project's machine.
const CostCalibration& measured_calibration();

struct RunEstimate {
  double dt = 0;                   // the run's time step (the engine's)
  double steps_per_strain = 0;     // 1/(I dt)
  double strain = 0;               // expected total shear strain at the end of the run
  double shear_particle_steps = 0;
  double preparation_particle_steps = 0;  // 0 when another run of the plan prepares its packing
  double particle_steps = 0;       // shear + preparation
  double core_seconds = 0;
};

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
// first free core (list scheduling).
double wall_seconds(const CampaignEstimate& estimate, int slots);

}  // namespace granular::sweeps
