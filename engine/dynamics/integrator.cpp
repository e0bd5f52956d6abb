#include "engine/dynamics/integrator.hpp"

#include <algorithm>
#include <cmath>

#include "engine/dynamics/wall_backing.hpp"

namespace granular::engine {

void drift(System& s) {
  Bodies& b = s.bodies;
  const double dt = s.constants.dt, width = s.constants.width;
  const int n = s.grains();
  double fastest2 = s.top.vx * s.top.vx + s.top.vy * s.top.vy;
  for (int i = 0; i < n; ++i) {
    b.x[i] = wrap(b.x[i] + b.vx[i] * dt, width);
    b.y[i] += b.vy[i] * dt;
    fastest2 = std::max(fastest2, b.vx[i] * b.vx[i] + b.vy[i] * b.vy[i]);
  }
  // No body moved farther than max|v| dt this step (the Verlet list's skin bound).
  s.pairs.displacement_bound += std::sqrt(fastest2) * dt;
  s.top.y += s.top.vy * dt;
  s.top.x_shift += s.top.vx * dt;
  s.time += dt;
  place_wall_grains(s);
}

void place_wall_grains(System& s) {
  Bodies& b = s.bodies;
  const double width = s.constants.width;
  const double shift = s.top.x_shift - width * std::floor(s.top.x_shift / width);
  for (int k = 0; k < s.constants.top_grains; ++k) {
    const int body = s.first_top() + k;
    b.x[body] = wrap(s.top_wall_x0[k] + shift, width);
    b.y[body] = s.top.y;
    b.vx[body] = s.top.vx;
    b.vy[body] = s.top.vy;
  }
}

void wall_forces(System& s) {
  const Bodies& b = s.bodies;
  double fx = 0, fy = 0;
  for (int body = s.grains(); body < s.first_top(); ++body) {
    fx += b.fx[body];
    fy += b.fy[body];
  }
  s.bottom.force_x = fx;
  s.bottom.force_y = fy;
  fx = fy = 0;
  for (int body = s.first_top(); body < s.body_count(); ++body) {
    fx += b.fx[body];
    fy += b.fy[body];
  }
  s.top.force_x = fx;
  s.top.force_y = fy;
  backing_line_forces(s);
}

double translational_kinetic_energy(const System& s) {
  const Bodies& b = s.bodies;
  double energy = 0;
  for (int i = 0; i < s.grains(); ++i) energy += b.mass[i] * (b.vx[i] * b.vx[i] + b.vy[i] * b.vy[i]);
  return 0.5 * energy;
}

double kinetic_energy(const System& s) {
  const Bodies& b = s.bodies;
  double energy = 0;
  for (int i = 0; i < s.grains(); ++i) {
    energy += b.mass[i] * (b.vx[i] * b.vx[i] + b.vy[i] * b.vy[i]);
    if (b.inverse_inertia[i] > 0) energy += b.omega[i] * b.omega[i] / b.inverse_inertia[i];
  }
  return 0.5 * energy;
}

}  // namespace granular::engine
