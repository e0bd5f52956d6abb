#include "engine/dynamics/wall_backing.hpp"

#include "engine/contact/normal_spring_dashpot.hpp"
#include "engine/contact/restitution.hpp"

namespace granular::engine {

namespace {

// δ = r − (y − y_bottom) below the bottom line's upper side, δ = r − (y_top − y) at the top.
double depth_below(double r, double y, double bottom) { return r - (y - bottom); }
double depth_above(double r, double y, double top) { return r - (top - y); }

// Whether any grain reaches a line (or has a NaN depth, which the force loop also visits):
// without branches, so that it vectorizes. In a valid flow no grain does, and the force loop,
// one branch per grain, is skipped.
bool any_grain_reaches_a_line(const double* __restrict y, const double* __restrict radius,
                              int grains, double bottom, double top) {
  int any = 0;  // (an int and | rather than ||: gcc vectorizes only the branch-free form)
  for (int i = 0; i < grains; ++i)
    any |= static_cast<int>(!(depth_below(radius[i], y[i], bottom) <= 0)) |
           static_cast<int>(!(depth_above(radius[i], y[i], top) <= 0));
  return any != 0;
}

}  // namespace

int backing_line_forces(System& s) {
  Bodies& b = s.bodies;
  const contact::NormalSpringDashpot law{s.constants.kn};
  const double bottom = s.bottom.y, top = s.top.y;
  if (!any_grain_reaches_a_line(b.y.data(), b.radius.data(), s.grains(), bottom, top)) return 0;
  int touching = 0;
  for (int i = 0; i < s.grains(); ++i) {
    const double r = b.radius[i];
    const double below = depth_below(r, b.y[i], bottom);
    const double above = depth_above(r, b.y[i], top);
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
