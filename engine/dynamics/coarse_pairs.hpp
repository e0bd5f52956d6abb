#pragma once
// Pairs of free grains closer than a cutoff (each unordered pair once, r_j − r_i resolved),
// for the coarse-grained local shear rate. Built only at sample steps.
#include <vector>

#include "engine/measure/snapshot.hpp"
#include "engine/neighbour/cell_grid.hpp"
#include "engine/system.hpp"

namespace granular::engine {

void pairs_within(const System& system, double cutoff, CellGrid& grid, std::vector<measure::NeighbourPair>& out);

}  // namespace granular::engine
