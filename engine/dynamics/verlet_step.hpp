#pragma once
// One velocity-Verlet step of the shear cell, stage by stage.
#include "engine/dynamics/energy_ledger.hpp"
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

// Accounting: the step also sums D/dt, the power of the non-stored forces (energy_ledger.hpp),
// into its totals.
template <bool Frictional, bool Accounting = false, class Observer = IgnoreContacts>
PairLoopTotals verlet_step(System& system, CellGrid& grid, Observer&& observe = {}) {
  half_kick<Frictional>(system);
  drift(system);
  if (may_have_moved_beyond_skin(system) && moved_beyond_skin(system)) renumber_and_rebuild_pairs(system, grid);
  PairLoopTotals totals = contact_forces<Frictional, Accounting>(system, observe);
  wall_forces(system);
  if constexpr (Accounting)
    totals.non_stored_power = half_kick_and_non_stored_power<Frictional>(system);
  else
    half_kick<Frictional>(system);
  return totals;
}

}  // namespace granular::engine
