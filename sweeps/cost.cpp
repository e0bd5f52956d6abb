#include "sweeps/cost.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <queue>
#include <set>
#include <string>

#include "engine/cost.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/identity.hpp"
#include "engine/statistics/convergence.hpp"

namespace granular::sweeps {
namespace {

// The strain before the steady part begins (see cost.hpp).
double expected_transient(const engine::RunParameters& run, const CostCalibration& calibration) {
  const auto& c = run.convergence;
  if (c.max_transient_strain <= 0) return c.transient_strain;
  return std::min(c.max_transient_strain, c.transient_strain + calibration.steady_start_after_transient);
}

// The measured strain at which the slowest statistic of the stopping rule meets its tolerance.
double strain_to_converge(const engine::RunParameters& run, const CostCalibration& calibration, const char*& slowest) {
  const auto& c = run.convergence;
  double needed = 0;
  for (std::size_t k = 0; k < engine::statistics::kStoppingStatistics.size(); ++k) {
    if (!engine::statistics::stops_on(c.stopping_statistics, k)) continue;  // not asked for
    const StatisticVariance& v = calibration.variance[k];
    // v_s(I, N) = v_s(0.01) (I/0.01)^q_s (N/N_ref)^-p
    const double at_reference = run.point.friction > 0 ? v.frictional : v.frictionless;
    const double variance =
        at_reference * std::pow(run.point.inertial_number / 0.01, v.exponent) *
        std::pow(run.system.grains / calibration.variance_reference_grains, -calibration.variance_grains_exponent);
    // rel_err(s)² = v_s / γ_measured <= (f_s rel_tol)²  ⇒  γ_measured = v_s / (f_s rel_tol)²
    const double tolerance = engine::statistics::kStoppingStatistics[k].tolerance_factor * c.rel_tol;
    const double strain = variance / (tolerance * tolerance);
    if (strain > needed) {
      needed = strain;
      slowest = engine::statistics::kStoppingStatistics[k].name.data();
    }
  }
  return needed;
}

void expected_strain(const engine::RunParameters& run, const CostCalibration& calibration, RunEstimate& e) {
  const auto& c = run.convergence;
  e.transient_strain = expected_transient(run, calibration);
  if (c.rel_tol <= 0) {
    e.strain = c.max_strain;
    return;
  }
  const double measured = std::max(c.min_strain, strain_to_converge(run, calibration, e.slowest));
  e.strain = std::min(c.max_strain, e.transient_strain + measured);
}

RunEstimate estimate(const engine::RunParameters& run, bool prepares, const CostCalibration& calibration) {
  RunEstimate e;
  e.dt = engine::time_step(run);
  const bool frictional = run.point.friction > 0;
  // steps per strain = f(I) / (I dt)
  const double steps_factor = calibration.steps_factor(frictional, run.point.inertial_number);
  e.steps_per_strain = engine::steps_per_strain(run) * steps_factor;
  expected_strain(run, calibration, e);
  const double grains = run.system.grains;
  e.shear_particle_steps = engine::shear_particle_steps(run, e.strain) * steps_factor;
  // t_prep = (time per unit height) · H / v_fall(S), in steps of dt
  const double preparation_time =
      calibration.preparation_time_per_height * run.system.height / engine::preparation_wall_speed(run.point.stiffness);
  e.preparation_particle_steps = prepares ? grains * preparation_time / e.dt : 0.0;
  e.particle_steps = e.shear_particle_steps + e.preparation_particle_steps;
  const double exponent =
      frictional ? calibration.frictional_stiffness_exponent : calibration.frictionless_stiffness_exponent;
  const double rate = (frictional ? calibration.frictional_rate : calibration.frictionless_rate) *
                      std::pow(run.point.stiffness / calibration.rate_reference_stiffness, exponent);
  const double samples = std::max(0.0, e.strain - e.transient_strain) / run.measure.sample_strain;
  const double per_sample = run.measure.gamma_pdf ? calibration.gamma_pdf_sample_seconds_per_grain
                                                  : calibration.sample_seconds_per_grain;
  e.core_seconds = e.particle_steps / rate + samples * grains * per_sample + calibration.run_overhead_seconds;
  return e;
}

}  // namespace

const CostCalibration& measured_calibration() {
  static const CostCalibration calibration;
  return calibration;
}

double converging_strain(const engine::RunParameters& run, const CostCalibration& calibration) {
  if (run.convergence.rel_tol <= 0) return 0;
  const char* slowest = "";
  return strain_to_converge(run, calibration, slowest);
}

double scheduling_cost(const engine::RunParameters& run) {
  return engine::shear_particle_steps(run, run.convergence.max_strain);
}

RunEstimate estimate_run(const engine::RunParameters& run, const CostCalibration& calibration) {
  return estimate(run, true, calibration);
}

CampaignEstimate estimate_campaign(const std::vector<engine::RunParameters>& runs, const CostCalibration& calibration) {
  std::set<std::string> prepared;  // the preparation texts already paid for
  CampaignEstimate total;
  for (const auto& run : runs) {
    // Runs with the same preparation share one prepared packing: it is paid for once.
    const bool prepares = prepared.insert(engine::preparation_text(run)).second;
    total.runs.push_back(estimate(run, prepares, calibration));
    const RunEstimate& e = total.runs.back();
    total.particle_steps += e.particle_steps;
    total.core_seconds += e.core_seconds;
    if (e.core_seconds > total.runs[total.longest].core_seconds) total.longest = total.runs.size() - 1;
  }
  return total;
}

double wall_seconds(const CampaignEstimate& estimate, int slots, double claim_over_cpu) {
  std::vector<double> order;
  for (const auto& run : estimate.runs) order.push_back(run.core_seconds * claim_over_cpu);
  std::sort(order.begin(), order.end());
  // each core's finishing time; the next run starts on the core that frees first
  std::priority_queue<double, std::vector<double>, std::greater<>> cores;
  for (int k = 0; k < std::max(1, slots); ++k) cores.push(0.0);
  double finish = 0;
  for (double seconds : order) {
    const double start = cores.top();
    cores.pop();
    cores.push(start + seconds);
    finish = std::max(finish, start + seconds);
  }
  return finish;
}

}  // namespace granular::sweeps
