#pragma once
// Velocity Verlet stages for the free grains and the pressure-controlled top wall.
#include "engine/system.hpp"

namespace granular::engine {

// The top wall's half kick: M_w v_y += (F_y − P W − c v_y') dt/2 with the drag c taken at the
// new velocity v_y' (nonzero only during preparation and the shear transient), or, the
// pressure-feedback wall, v_y = (F_y − P W)/(ζ_w + c). Implicit, because the transient's brake
// c = P W / (γ̇ d) makes c dt / M_w of order dt/I: above 2 an explicit drag would amplify the
// wall's velocity.
inline void half_kick_top_wall(System& s) {
  TopWall& top = s.top;
  const double half_dt = 0.5 * s.constants.dt;
  const double load = s.constants.pressure * s.constants.width;
  if (top.feedback > 0) {
    // The wall without inertia (wall_feedback.hpp): its drag and the brake balance the load's
    // error, (ζ_w + c) v_y = F_y − P W, so that the drift moves it by ΔH = dt (P_wall − P) W/(ζ_w +
    // c).
    top.vy = (top.force_y - load) / (top.feedback + top.drag);
    return;
  }
  // v_y' = (v_y + (F_y − P W) dt/(2 M_w)) / (1 + c dt/(2 M_w))
  top.vy =
      (top.vy + (top.force_y - load) / top.mass * half_dt) / (1.0 + top.drag / top.mass * half_dt);
}

// v += (F/m) dt/2 (and ω += (τ/I) dt/2 when frictional) for the free grains, then the top wall's.
template <bool Frictional>
void half_kick(System& s) {
  Bodies& b = s.bodies;
  const double half_dt = 0.5 * s.constants.dt;
  const int n = s.grains();
  for (int i = 0; i < n; ++i) {
    b.vx[i] += b.fx[i] * b.inverse_mass[i] * half_dt;
    b.vy[i] += b.fy[i] * b.inverse_mass[i] * half_dt;
  }
  if constexpr (Frictional) {
    for (int i = 0; i < n; ++i) b.omega[i] += b.torque[i] * b.inverse_inertia[i] * half_dt;
  }
  half_kick_top_wall(s);
}

// x += v dt (x wrapped into [0, W)); the walls carry their grains along.
void drift(System& s);

// Sums the contact forces on each wall's grains into the wall (the wall grains' own
// accelerations are not integrated: they are glued), then adds the walls' backing lines
// (dynamics/wall_backing.hpp), which only a grain squeezing through a wall row feels.
void wall_forces(System& s);

// Places the wall grains where their walls are and gives them the walls' velocities.
void place_wall_grains(System& s);

// ½ Σ m v² + ½ Σ I ω² of the free grains.
double kinetic_energy(const System& s);
// ½ Σ m v² of the free grains.
double translational_kinetic_energy(const System& s);

}  // namespace granular::engine
