#pragma once
// Contact-network counts: coordination with and without rattlers, sliding contacts, and the
// paper's distance to isostaticity δZ (Maxwell counting in D = 2).
//
// How contacts count (one convention for Z, Z_nr, ζ and δZ):
// - Only force-carrying contacts count (fn > 0); the caller may pass touching pairs whose
//   normal force was clipped to zero, they are ignored.
// - N is the number of free grains; wall grains are not degrees of freedom.
// - A grain–grain contact is one contact for each of its two grains; a grain–wall contact
//   (j = kBottomWall or kTopWall) is one contact for its free grain. So Z is the mean number of
//   contacts of a free grain:  Z = (2 N_gg + N_gw) / N.
// - ζ = N_sliding / N, sliding contacts (grain–grain and grain–wall) per free grain.
#include <span>

#include "engine/measure/snapshot.hpp"

namespace granular::engine::measure {

struct ContactCounts {
  double Z = 0;      // (2 N_gg + N_gw) / N over all free grains
  double Z_nr = 0;   // the same over the grains left after iterative rattler removal (NaN if none)
  double zeta = 0;   // sliding contacts per free grain
  int rattlers = 0;  // grains removed as rattlers
  double non_rattler_fraction = 0;  // (N − rattlers) / N
};

// Rattler threshold: a grain with fewer than this many contacts cannot be in mechanical
// equilibrium (3 for frictionless disks, 2 for frictional disks; LAMMPS compute rattlers).
int rattler_threshold(bool frictional);

// Rattlers are removed iteratively: drop every grain with fewer than rattler_threshold contacts
// (wall contacts count toward the grain, walls are never removed), recount the contacts of the
// remaining grains, repeat until nothing changes. Z_nr is Z over the grains that remain:
//   Z_nr = (2 N_gg' + N_gw') / N'  over the N' non-rattlers,
// and NaN when N' = 0. A hypostatic flowing packing (frictionless disks at Z < 4, say) can
// dissolve entirely under removal with z_min = 3; such a snapshot has no rigid backbone and no
// Z_nr, and counting it as 0 would drag the time average toward 0. Callers average Z_nr over the
// snapshots that have a backbone and report non_rattler_fraction = N'/N (0 for a dissolved
// snapshot) alongside, which says how much of the packing Z_nr describes.
ContactCounts count_contacts(int grains, std::span<const Contact> contacts, bool frictional);

// The paper's Eq. for δZ (D = 2): δZ = 2D − Z = 4 − Z when μp = 0, and D + 1 + ζ − Z = 3 + ζ − Z
// when μp > 0, with Z and ζ over all free grains (rattlers included, as in the paper).
double distance_to_isostaticity(const ContactCounts& counts, bool frictional);

}  // namespace granular::engine::measure
