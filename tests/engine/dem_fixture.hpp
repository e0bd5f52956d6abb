#pragma once
// Small hand-built systems for the dynamics tests: a few free grains and glued wall grains,
// no pressure on the top wall unless asked (it then never moves: zero load, no top grains).
#include <vector>

#include "engine/contact/restitution.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/dynamics/integrator.hpp"
#include "engine/dynamics/pair_loop.hpp"
#include "engine/parameters.hpp"
#include "engine/rng.hpp"
#include "engine/neighbour/verlet_list.hpp"
#include "engine/system.hpp"

namespace granular::engine::testing {

struct GrainSpec {
  double x, y, radius, vx = 0, vy = 0, omega = 0;
};

struct LawSpec {
  double kn = 1000, restitution = 0.5, friction = 0, kt_over_kn = 0.5, dt_fraction = 0.02;
};

// Free grains (mass ∝ d², mean-diameter grain of mass 1), then glued bottom-wall grains; a
// cell `width` wide and `height` tall. dt from the lightest free pair as in the engine.
inline System make_system(const std::vector<GrainSpec>& free, const std::vector<GrainSpec>& wall, double width,
                          double height, const LawSpec& law) {
  System s;
  Constants& c = s.constants;
  c.grains = static_cast<int>(free.size());
  c.bottom_grains = static_cast<int>(wall.size());
  c.top_grains = 0;
  c.width = width;
  c.kn = law.kn;
  c.kt = law.kt_over_kn * law.kn;
  c.friction = law.friction;
  c.zeta = contact::damping_ratio(law.restitution);
  c.pressure = 0;
  c.skin = kSkin;
  c.overlap_limit = kOverlapLimit;
  s.bodies.resize(free.size() + wall.size());
  Bodies& b = s.bodies;
  double lightest = 1e300;
  for (std::size_t k = 0; k < free.size() + wall.size(); ++k) {
    const GrainSpec& g = k < free.size() ? free[k] : wall[k - free.size()];
    const bool is_free = k < free.size();
    b.x[k] = g.x;
    b.y[k] = g.y;
    b.vx[k] = g.vx;
    b.vy[k] = g.vy;
    b.omega[k] = g.omega;
    b.radius[k] = g.radius;
    b.mass[k] = 4 * g.radius * g.radius;
    b.inverse_mass[k] = is_free ? 1 / b.mass[k] : 0;
    b.inverse_inertia[k] = is_free && law.friction > 0 ? 2 / (b.mass[k] * g.radius * g.radius) : 0;
    c.max_radius = std::max(c.max_radius, g.radius);
    if (is_free) lightest = std::min(lightest, b.mass[k]);
  }
  s.bottom.y = 0;
  s.top.y = height;
  s.top.mass = 1;
  c.dt = time_step(c.kn, law.restitution, free.size() > 1 ? lightest / 2 : lightest, law.dt_fraction);
  return s;
}

// Pair list and forces of the initial positions, ready for the first step.
template <bool Frictional>
void prime(System& s, CellGrid& grid) {
  rebuild_pairs(s, grid);
  contact_forces<Frictional>(s);
  wall_forces(s);
}

// The engine's own cell (build_cell) of `grains` grains, `height` tall, at S 1000 and this μp, its
// top wall moving at 0.5: sheared while it falls, so contacts form, slide and separate.
inline System shearing_cell(double friction, int grains, double height) {
  RunParameters parameters;
  parameters.point.friction = friction;
  parameters.point.stiffness = 1000;
  parameters.system.grains = grains;
  parameters.system.height = height;
  Random random(parameters.system.seed);
  System s = build_cell(parameters, random);
  s.top.vx = 0.5;
  return s;
}

}  // namespace granular::engine::testing
