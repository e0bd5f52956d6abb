#pragma once
// Spatial sorting for locality: the free grains are renumbered in the order of the cell grid's
// cells, so that grains that are neighbours in space are neighbours in memory and the pair
// loop's gathers hit the cache. Shear mixes any initial order within a few strain units; without
// re-sorting the cost per particle-step grows with N once the hot arrays leave L2
// (bench/engine_step_bench, BM_ShearStepScaling). Wall grains keep their indices.
#include "engine/neighbour/cell_grid.hpp"
#include "engine/system.hpp"

namespace granular::engine {

// Renumbers the free grains by cell (`grid` is rebuilt from the current positions) and carries
// the contact springs to the renumbered pairs. Call right before rebuild_pairs.
void sort_grains_by_cell(System& system, CellGrid& grid);

}  // namespace granular::engine
