#include "engine/dynamics/wall_backing.hpp"

#include "engine/contact/normal_spring_dashpot.hpp"
#include "engine/contact/restitution.hpp"

namespace granular::engine {

int backing_line_forces(System& s) {
  Bodies& b = s.bodies;
  const contact::NormalSpringDashpot law{s.constants.kn};
  const double bottom = s.bottom.y, top = s.top.y;
  int touching = 0;
  for (int i = 0; i < s.grains(); ++i) {
    const double r = b.radius[i];
    // δ = r − (y − y_bottom) below the bottom line's upper side, δ = r − (y_top − y) at the top.
    const double below = r - (b.y[i] - bottom);
    const double above = r - (top - b.y[i]);
    if (below <= 0 && above <= 0) continue;
    ++touching;
    const double gamma = contact::normal_damping(b.mass[i], s.constants.kn, s.constants.zeta);
    if (below > 0) {
      // δ̇ = −v_y (the bottom wall is at rest)
      const double f = law.force(below, -b.vy[i], gamma);
      b.fy[i] += f;
      s.bottom.force_y -= f;
    }
    if (above > 0) {
      // δ̇ = v_y − V_y of the top wall
      const double f = law.force(above, b.vy[i] - s.top.vy, gamma);
      b.fy[i] -= f;
      s.top.force_y += f;
    }
  }
  return touching;
}

}  // namespace granular::engine
