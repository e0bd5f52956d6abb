#pragma once
// The end of preparation (README, "Protocol"): the packing compressed under P comes to rest, and
// is kept as a blob that starts any run sharing every preparation field.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/parameters.hpp"
#include "engine/system.hpp"

namespace granular::engine::run {

// Preparation is over when the packing is at rest: translational kinetic energy per grain
// below kRestKineticEnergy (in P d², i.e. velocities ~ 1e-3 sqrt(P/m); rotation is left out
// because a spinning rattler keeps its spin forever), the wall nearly still and carrying P W
// within kRestLoadTolerance. Checked every kRestCheckTime (in sqrt(m/P)).
inline constexpr double kRestKineticEnergy = 1e-6;
inline constexpr double kRestWallSpeed = 1e-4;
inline constexpr double kRestLoadTolerance = 1e-3;
inline constexpr double kRestCheckTime = 0.5;
// Preparation gives up waiting for rest after this time and shears what it has.
inline constexpr double kMaxPreparationTime = 2000.0;

bool at_rest(const System& system);
// Whether preparation ends after this many of its steps: at a check, at rest or out of time.
bool preparation_over(const System& system, std::uint64_t preparation_steps);

// The packing at the end of preparation, what it was made for, and the preparation it took.
struct PreparedPacking {
  RunParameters made_for;
  System system;
  double built_height = 0;
  std::uint64_t preparation_steps = 0;
};
// By value: the archive writes a struct through the same non-const field list it reads into.
std::vector<std::byte> packing_blob(PreparedPacking packing);
PreparedPacking read_packing(std::span<const std::byte> blob);  // throws CheckpointError

// Every field the table marks `preparation` must match (grains, height, polydispersity, S,
// mu_p, seed, e, k_t/k_n, dt_fraction, wall_mass_ratio): the packing was integrated with them.
// Throws CheckpointError naming the first field that differs.
void check_same_preparation(const RunParameters& made_for, const RunParameters& parameters,
                            const char* what = "prepared packing");

}  // namespace granular::engine::run
