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
// - ζ = N_sliding / N, sliding contacts (grain–grain and grain–wall) per free grain; the
//   paper's ζ, the fraction of sliding contacts, is ζ_fraction = N_sliding / (N_gg + N_gw), so
//   ζ = ζ_fraction (N_gg + N_gw) / N = ζ_fraction (Z + N_gw/N) / 2.
#include <span>
#include <vector>

#include "engine/measure/snapshot.hpp"

namespace granular::engine::measure {

struct ContactCounts {
  double Z = 0;      // (2 N_gg + N_gw) / N over all free grains
  double Z_nr = 0;   // the same over the grains left after iterative rattler removal (NaN if none)
  double zeta = 0;   // sliding contacts per free grain
  double zeta_fraction = 0;  // sliding contacts / contacts (NaN without a contact)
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

// Maxwell counts on one set of grains (the bulk, with or without rattlers). Each force-carrying
// contact has two ends: a grain–grain contact gives one end to each grain, a grain–wall contact
// gives both to its free grain (the wall is fixed: its constraints all fall on that grain, as in
// Maxwell's 2N_c with the wall contacts included). A contact counts for the set by its ends at
// grains of the set, so that a contact to a grain outside the set is shared half and half:
//   Z = Σ_{ends at set grains} 1 / N_set,   ζ = Σ_{sliding ends at set grains} 1 / (2 N_set),
// which over the whole cell without walls is Z = 2N_c/N and ζ = N_s/N. NaN when N_set = 0.
// The paper's ζ read as a fraction (zeta_fraction of ContactCounts) is, for a set, its own
// share of sliding contact ends: ζ_fraction = Σ_{sliding ends at set grains} 1 / Σ_{ends at set
// grains} 1 (NaN without an end), and dZ_zeta_fraction the Maxwell count with it.
struct SetCounts {
  double Z = 0, zeta = 0;
  double dZ = 0;          // distance_to_isostaticity with this Z and ζ
  double fraction = 0;    // N_set / N
  double zeta_fraction = 0, dZ_zeta_fraction = 0;
};

// The grains left by the iterative rattler removal of count_contacts (true = not a rattler).
std::vector<bool> non_rattlers(int grains, std::span<const Contact> contacts, bool frictional);

// Counts over the grains with in_set[g]; contacts to grains not in keep (rattlers) are dropped
// first, so that a removed rattler neither counts nor is counted.
SetCounts count_set(const std::vector<bool>& in_set, const std::vector<bool>& keep, std::span<const Contact> contacts,
                    bool frictional);

// The paper's Eq. for δZ (D = 2): δZ = 2D − Z = 4 − Z when μp = 0, and D + 1 + ζ − Z = 3 + ζ − Z
// when μp > 0, with Z and ζ over all free grains (rattlers included, as in the paper).
double distance_to_isostaticity(const ContactCounts& counts, bool frictional);

// The same Eq. with the paper's ζ read literally, "the fraction of sliding contacts":
// δZ = 4 − Z (μp = 0), 3 + ζ_fraction − Z (μp > 0), ζ_fraction = N_sliding / (N_gg + N_gw).
// Equal to distance_to_isostaticity when μp = 0 or nothing slides; NaN without a contact when
// μp > 0. (docs/results/definitions.md, "δZ and ζ")
double distance_to_isostaticity_zeta_fraction(const ContactCounts& counts, bool frictional);

// The Maxwell count δZ = 4 − Z (μp = 0) or 3 + ζ − Z (μp > 0) for any Z and ζ.
double maxwell_distance(double Z, double zeta, bool frictional);

}  // namespace granular::engine::measure
