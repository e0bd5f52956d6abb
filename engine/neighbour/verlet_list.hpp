#pragma once
// Verlet list with a skin: pairs (i < j, i a free grain) closer than r_i + r_j + skin, rebuilt
// only when some body moved more than skin/2 since the last build. Contact springs move with
// their pair (keyed by the ordered pair (i, j)) across rebuilds.
#include "engine/neighbour/cell_grid.hpp"
#include "engine/system.hpp"

namespace granular::engine {

// True when a body moved more than skin/2 since the last build (periodic images resolved).
bool moved_beyond_skin(const System& system);

// False when no body can have moved more than skin/2 since the last build (the bound kept by
// drift): the exact check above can then be skipped.
inline bool may_have_moved_beyond_skin(const System& system) {
  return system.pairs.displacement_bound > 0.5 * system.constants.skin;
}

// Rebuilds system.pairs from the current positions, carrying every surviving pair's spring.
void rebuild_pairs(System& system, CellGrid& grid);

}  // namespace granular::engine
