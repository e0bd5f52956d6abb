#include "engine/dynamics/rescale_shear.hpp"

#include <cassert>

#include "engine/dynamics/integrator.hpp"

namespace granular::engine {

void rescale_shear(System& system, double factor) {
  assert(factor > 0);
  Bodies& b = system.bodies;
  // γ̇ = V/H before and after
  const double old_rate = system.top.vx / system.height();
  const double new_rate = factor * old_rate;
  for (int i = 0; i < system.grains(); ++i) {
    const double height_above_bottom = b.y[i] - system.bottom.y;
    // v = u(y) + δv with u(y) = γ̇ (y − y_bottom): u → f u, δv → f δv
    const double fluctuation = b.vx[i] - old_rate * height_above_bottom;
    b.vx[i] = new_rate * height_above_bottom + factor * fluctuation;
    b.vy[i] *= factor;
    // ω = −γ̇/2 + δω: both parts scale with γ̇
    b.omega[i] *= factor;
  }
  system.top.vx *= factor;
  system.top.vy *= factor;
  place_wall_grains(system);
}

}  // namespace granular::engine
