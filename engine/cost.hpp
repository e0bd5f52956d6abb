#pragma once
// The work of a run before it runs, in the engine's own steps (the calibrated core-seconds per
// step live with the campaign planner, sweeps/cost.hpp). One formula for every caller: the
// store's cheapest-first order, the planner and the examples' cost comments.
#include "engine/parameters.hpp"

namespace granular::engine {

// γ̇ = I in these units, so a unit of strain takes a time 1/I, i.e. 1/(I dt) steps of the run's
// own dt (dynamics/cell_builder.hpp: dt_fraction · t_c of the lightest pair drawn from the seed).
double steps_per_strain(const RunParameters& parameters);

// N × strain × steps_per_strain: the particle-steps of `strain` units of shear.
double shear_particle_steps(const RunParameters& parameters, double strain);

// During preparation only, the wall's fall is braked by a drag c = P W / v_fall with the terminal
// speed v_fall = min(1, 0.05 sqrt(S)) sqrt(P/m): an impact at v_fall overlaps by about
// v_fall sqrt(m/k_n) <= 0.05 d, whatever S. The simulation brakes with it; the planner counts
// the preparation's steps from it.
double preparation_wall_speed(double stiffness);

}  // namespace granular::engine
