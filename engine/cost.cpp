#include "engine/cost.hpp"

#include <algorithm>
#include <cmath>

#include "engine/dynamics/cell_builder.hpp"

namespace granular::engine {

double steps_per_strain(const RunParameters& parameters) {
  // strain rate γ̇ = I  ⇒  steps per unit strain = 1/(γ̇ dt)
  return 1.0 / (parameters.point.inertial_number * time_step(parameters));
}

double shear_particle_steps(const RunParameters& parameters, double strain) {
  return parameters.system.grains * strain * steps_per_strain(parameters);
}

double preparation_wall_speed(double stiffness) { return std::min(1.0, 0.05 * std::sqrt(stiffness)); }

}  // namespace granular::engine
