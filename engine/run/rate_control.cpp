#include "engine/run/rate_control.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/dynamics/integrator.hpp"
#include "engine/run/text.hpp"
#include "engine/statistics/steady_state.hpp"

namespace granular::engine::run {
namespace {

double mean_of_last(std::span<const double> v, std::size_t n) {
  double sum = 0;
  for (std::size_t k = v.size() - n; k < v.size(); ++k) sum += v[k];
  return sum / static_cast<double>(n);
}

// The samples that stand for `strain` of strain (at least one).
std::size_t samples_of(double strain, double sample_strain) {
  const double samples = std::round(strain / sample_strain);
  return std::max<std::size_t>(1, static_cast<std::size_t>(samples));
}

}  // namespace

double transient_wall_drag(double load, double target_rate) { return kTransientWallDamping * load / target_rate; }

void start_braked_shear(System& system, double target_rate, double load, bool frictional) {
  system.top.drag = transient_wall_drag(load, target_rate);
  system.top.vx = target_rate * system.height();
  place_wall_grains(system);
  add_affine_flow(system, system.top.vx, frictional);
}

void add_affine_flow(System& system, double wall_speed, bool frictional) {
  Bodies& b = system.bodies;
  const double height = system.height();
  // γ̇ = V/H
  const double rate = wall_speed / height;
  for (int i = 0; i < system.grains(); ++i) {
    // u(y) = V (y − y_bottom)/H
    b.vx[i] += rate * (b.y[i] - system.bottom.y);
    // ω = ½ (∂v/∂x − ∂u/∂y) = −γ̇/2 (a frictionless grain never rotates)
    if (frictional) b.omega[i] += -0.5 * rate;
  }
}

void change_wall_speed(System& system, double speed, bool frictional) {
  const double old_speed = system.top.vx;
  system.top.vx = speed;
  place_wall_grains(system);
  add_affine_flow(system, speed - old_speed, frictional);
}

std::size_t transient_window_samples(const RunParameters& parameters) {
  return samples_of(parameters.convergence.transient_strain, parameters.measure.sample_strain);
}

std::optional<double> transient_wall_speed(const RateControl& control, const RunParameters& parameters) {
  const std::size_t n = std::min(transient_window_samples(parameters), (control.transient_H.size() + 1) / 2);
  if (n == 0) return std::nullopt;
  return control.correction * parameters.point.inertial_number * mean_of_last(control.transient_H, n);
}

double gap_slope_per_strain(std::span<const double> transient_H, const RunParameters& parameters) {
  const double window_strain = std::min(kSettleStrain, parameters.convergence.transient_strain);
  const auto wanted = static_cast<std::size_t>(std::round(window_strain / parameters.measure.sample_strain));
  const std::size_t n = std::min(transient_H.size(), std::max<std::size_t>(8, wanted));
  if (n < 2) return 0;
  // b per sample, / sample_strain per unit strain
  return statistics::trend_slope(transient_H.last(n)) / parameters.measure.sample_strain;
}

std::optional<std::string> brake_release(double strain, std::span<const double> transient_H,
                                         const RunParameters& parameters) {
  const ConvergenceParameters& c = parameters.convergence;
  if (strain < c.transient_strain) return std::nullopt;
  // With the truncation off (max_transient_strain 0) the record starts at transient_strain.
  if (c.max_transient_strain <= 0) return std::string();
  const double slope = gap_slope_per_strain(transient_H, parameters);
  const bool settled = std::abs(slope) <= kSettledSlope;
  const bool half_run = strain >= 0.5 * (c.transient_strain + c.max_strain);
  const bool cap = strain >= c.max_transient_strain;
  if (!settled && !half_run && !cap) return std::nullopt;
  std::ostringstream out;
  out << "wall brake released at strain " << shortest(strain)
      << (settled    ? " (the layer settled: H moves "
          : half_run ? " (half of max_strain: H still moves "
                     : " (max_transient_strain: H still moves ")
      << shortest(slope) << " d per strain)";
  return out.str();
}

std::size_t hold_window_samples(double sample_strain) { return samples_of(kRateHoldStrain, sample_strain); }

std::optional<double> rate_hold_factor(std::span<const double> recorded_I, double target_rate, double sample_strain) {
  const std::size_t window = hold_window_samples(sample_strain);
  if (recorded_I.empty() || recorded_I.size() % window != 0) return std::nullopt;
  const double window_rate = mean_of_last(recorded_I, window);
  if (!(window_rate > 0)) return std::nullopt;
  return std::clamp(std::pow(target_rate / window_rate, kRateHoldGain), 1 / kRateHoldStep, kRateHoldStep);
}

double rescale_wall_speed(System& system, RateControl& control, double factor, bool frictional) {
  const double energy_before = kinetic_energy(system);
  control.correction *= factor;
  change_wall_speed(system, system.top.vx * factor, frictional);
  return kinetic_energy(system) - energy_before;
}

}  // namespace granular::engine::run
