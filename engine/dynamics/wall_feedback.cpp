#include "engine/dynamics/wall_feedback.hpp"

#include <cmath>

namespace granular::engine {

double pressure_feedback_gain(const System& system, double wall_feedback_time) {
  const Bodies& b = system.bodies;
  double mass = 0;
  for (int i = 0; i < system.grains(); ++i) mass += b.mass[i];
  const double mean_mass = mass / system.grains();
  // ζ_w = τ (W/d) sqrt(k_n m̄), d = 1 (wall_feedback.hpp)
  return wall_feedback_time * (system.constants.width * std::sqrt(system.constants.kn * mean_mass));
}

void apply_wall_control(System& system, const RunParameters& parameters) {
  system.top.feedback = parameters.system.wall_control == kPressureFeedbackWall
                            ? pressure_feedback_gain(system, parameters.system.wall_feedback_time)
                            : 0.0;
}

}  // namespace granular::engine
