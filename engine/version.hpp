#pragma once
// The engine's version as it enters every run's identity (engine/identity.hpp): bump it whenever
// a change to the engine can change a result, so that stored runs of the old engine are not
// mistaken for runs of the new one. 10: the rate hold also with max_transient_strain 0 (the
// steady-state test off; README, "Protocol"), and the walls' backing lines
// (dynamics/wall_backing.hpp; README, "Walls"). 11: the transient's steady-state tests replaced by
// the truncation of the whole record, decided afterwards, and one physical test of the steady
// part (statistics/steady_state.hpp; README, "Protocol"); the rate hold acts from the end of the
// braked transient every 0.25 strain; the wall brake released once the layer has settled.
// A statistic added as a new output column (zeta_fraction; the seed's readings dZ_zeta_fraction,
// dZ_bulk_zeta_fraction, phi_cell, phi_overlap_corrected, dEp_grains, dEp_blocks, dGamma_kappa1p5,
// dGamma_kappa2, dGamma_mean_rate, dEk_rot, dGamma_displacement,
// dGamma_displacement_mean_rate: docs/results/definitions.md)
// changes no bit of the others and is not a bump: the run ids stay, and a run stored before it
// reads the column as null.
namespace granular::engine {

inline constexpr const char* kEngineVersion = "granular-engine-11";

}  // namespace granular::engine
