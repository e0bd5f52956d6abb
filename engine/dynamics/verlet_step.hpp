#pragma once
// One velocity-Verlet step of the shear cell, stage by stage.
#include "engine/dynamics/integrator.hpp"
#include "engine/dynamics/pair_loop.hpp"
#include "engine/neighbour/spatial_order.hpp"
#include "engine/neighbour/verlet_list.hpp"

namespace granular::engine {

// The neighbour stage: grains renumbered by cell for locality, then the Verlet list rebuilt.
inline void renumber_and_rebuild_pairs(System& system, CellGrid& grid) {
  sort_grains_by_cell(system, grid);
  rebuild_pairs(system, grid);
}

template <bool Frictional, bool Accounting = false, class Observer = IgnoreContacts>
PairLoopTotals verlet_step(System& system, CellGrid& grid, Observer&& observe = {}) {
  half_kick<Frictional>(system);
  drift(system);
  if (may_have_moved_beyond_skin(system) && moved_beyond_skin(system)) renumber_and_rebuild_pairs(system, grid);
  const PairLoopTotals totals = contact_forces<Frictional, Accounting>(system, observe);
  wall_forces(system);
  half_kick<Frictional>(system);
  return totals;
}

}  // namespace granular::engine
