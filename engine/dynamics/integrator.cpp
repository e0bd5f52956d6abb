#include "engine/dynamics/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/lanes.hpp"
#include "engine/dynamics/wall_backing.hpp"

namespace granular::engine {

namespace {

// x += v dt for the free grains, x wrapped into [0, W); returns max(fastest2, max |v|²). A loop
// gcc does not vectorize by itself (under -ftrapping-math it if-converts neither the wrap nor the
// maximum), so four grains at a time (lanes.hpp) with the values of the plain loop: each
// operation is the scalar one lane by lane, wrap's branches are selects between values both
// computed, and the running maximum is kept per lane (std::max's a < b ? b : a), the lanes'
// maximum then being the whole one's (max is exact, and std::max skips a NaN |v|² in a lane as
// in one running maximum).
double drift_grains(int n, double dt, double width, double* __restrict x, double* __restrict y,
                    const double* __restrict vx, const double* __restrict vy, double fastest2) {
  const Lanes dt4 = {dt, dt, dt, dt}, width4 = {width, width, width, width}, zero4 = {0, 0, 0, 0};
  Lanes lane = {fastest2, fastest2, fastest2, fastest2};
  int i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    Lanes u, v, x_now, y_now;
    std::memcpy(&u, vx + i, sizeof u);
    std::memcpy(&v, vy + i, sizeof v);
    std::memcpy(&x_now, x + i, sizeof x_now);
    std::memcpy(&y_now, y + i, sizeof y_now);
    const Lanes moved = x_now + u * dt4;
    const Lanes back = moved - width4, forward = moved + width4;
    const Lanes unless_beyond = moved < zero4 ? forward : moved;
    const Lanes x_next = moved >= width4 ? back : unless_beyond, y_next = y_now + v * dt4;
    std::memcpy(x + i, &x_next, sizeof x_next);
    std::memcpy(y + i, &y_next, sizeof y_next);
    const Lanes speed2 = u * u + v * v;
    lane = lane < speed2 ? speed2 : lane;
  }
  for (; i < n; ++i) {
    x[i] = wrap(x[i] + vx[i] * dt, width);
    y[i] += vy[i] * dt;
    fastest2 = std::max(fastest2, vx[i] * vx[i] + vy[i] * vy[i]);
  }
  for (int l = 0; l < kLanes; ++l) fastest2 = std::max(fastest2, lane[l]);
  return fastest2;
}

}  // namespace

void drift(System& s) {
  Bodies& b = s.bodies;
  const double dt = s.constants.dt, width = s.constants.width;
  const double fastest2 = drift_grains(s.grains(), dt, width, b.x.data(), b.y.data(), b.vx.data(),
                                       b.vy.data(), s.top.vx * s.top.vx + s.top.vy * s.top.vy);
  // No body moved farther than max|v| dt this step (the Verlet list's skin bound).
  s.pairs.displacement_bound += std::sqrt(fastest2) * dt;
  // The drift's own increments, unwrapped: Σ v_x dt is the grain's displacement along x.
  if (!b.x_travel.empty())
    for (int i = 0; i < s.grains(); ++i) b.x_travel[i] += b.vx[i] * dt;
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
