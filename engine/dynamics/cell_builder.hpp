#pragma once
// Builds the shear cell of docs/design.md §2: polydisperse free grains on a loose lattice (no
// overlap), two rough walls of glued polydisperse grains, the constants of the contact laws and
// the time step.
#include "engine/parameters.hpp"
#include "engine/rng.hpp"
#include "engine/system.hpp"

namespace granular::engine {

// Packing fraction assumed when choosing the width W from N and H: W = N π⟨d²⟩/4 / (φ₀ (H − d)).
// The prepared gap then comes out close to (not exactly) the requested height.
inline constexpr double kAssumedPackingFraction = 0.80;
// Verlet skin in d: pairs closer than r_i + r_j + skin are listed.
inline constexpr double kSkin = 0.3;
// The default validity bound of the linear law (SystemParameters::overlap_limit): a contact
// overlapping more than this fraction of its smaller grain's radius ends the run.
inline constexpr double kOverlapLimit = 0.5;

double cell_width(const SystemParameters& system);

// dt = dt_fraction · t_c(lightest pair), t_c = π / (sqrt(k_n/m_r) sqrt(1 − ζ²)).
double time_step(double kn, double restitution, double lightest_reduced_mass, double dt_fraction);
// The time step a run with these parameters integrates with, without building its cell: the
// lightest pair of the grains build_cell draws from the seed (exactly Simulation's dt).
double time_step(const RunParameters& parameters);

System build_cell(const RunParameters& parameters, Random& random);

// The parameters that may differ between runs sharing a prepared packing: contact-law
// constants, the time step, the wall mass and every pair's damping.
void configure_dynamics(System& system, const RunParameters& parameters);

}  // namespace granular::engine
