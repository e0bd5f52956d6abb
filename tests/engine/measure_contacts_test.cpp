// Coordination, rattlers and Maxwell counting on constructed contact networks.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/measure/contacts.hpp"

namespace granular::engine::measure {
namespace {

Contact touching(int i, int j, bool sliding = false) {
  Contact c;
  c.i = i, c.j = j, c.fn = 1.0, c.sliding = sliding;
  return c;
}

// Periodic L×L square lattice: every grain touches its right and upper neighbour.
std::vector<Contact> square_lattice(int L) {
  std::vector<Contact> contacts;
  for (int row = 0; row < L; ++row)
    for (int col = 0; col < L; ++col) {
      const int g = row * L + col;
      contacts.push_back(touching(g, row * L + (col + 1) % L));
      contacts.push_back(touching(g, ((row + 1) % L) * L + col));
    }
  return contacts;
}

// Periodic triangular lattice (rows shifted by half a spacing): 6 neighbours per grain.
std::vector<Contact> triangular_lattice(int L, bool sliding) {
  std::vector<Contact> contacts;
  for (int row = 0; row < L; ++row)
    for (int col = 0; col < L; ++col) {
      const int g = row * L + col;
      const int up = (row + 1) % L;
      contacts.push_back(touching(g, row * L + (col + 1) % L, sliding));
      contacts.push_back(touching(g, up * L + col, sliding));
      contacts.push_back(touching(g, up * L + (col + 1) % L, sliding));
    }
  return contacts;
}

TEST(ContactCounting, SquareLatticeIsIsostaticForFrictionlessDisks) {
  const int L = 8;
  const ContactCounts counts = count_contacts(L * L, square_lattice(L), false);
  EXPECT_DOUBLE_EQ(counts.Z, 4.0);
  EXPECT_DOUBLE_EQ(counts.Z_nr, 4.0);
  EXPECT_EQ(counts.rattlers, 0);
  EXPECT_DOUBLE_EQ(counts.zeta, 0.0);
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(counts, false), 0.0);
  // With friction the same network is hyperstatic by one: 3 + 0 − 4
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(count_contacts(L * L, square_lattice(L), true), true),
                   -1.0);
}

TEST(ContactCounting, TriangularLatticeIsHyperstaticUnlessEveryContactSlides) {
  const int L = 6;
  const ContactCounts sticking = count_contacts(L * L, triangular_lattice(L, false), true);
  EXPECT_DOUBLE_EQ(sticking.Z, 6.0);
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(sticking, false), -2.0);  // 4 − 6
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(sticking, true), -3.0);   // 3 + 0 − 6
  // All 3N contacts sliding: ζ = 3, each removes one constraint, 3 + 3 − 6 = 0
  const ContactCounts sliding = count_contacts(L * L, triangular_lattice(L, true), true);
  EXPECT_DOUBLE_EQ(sliding.zeta, 3.0);
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(sliding, true), 0.0);
}

TEST(ContactCounting, AnOpenChainIsRemovedEntirelyByIterativeRattlerRemoval) {
  const int n = 10;
  std::vector<Contact> chain;
  for (int g = 0; g + 1 < n; ++g) chain.push_back(touching(g, g + 1));
  const ContactCounts counts = count_contacts(n, chain, true);
  EXPECT_DOUBLE_EQ(counts.Z, 2.0 * (n - 1) / n);
  // The ends have one contact; removing them exposes new ends, until nothing is left.
  EXPECT_EQ(counts.rattlers, n);
  // No backbone is left: Z_nr is undefined (NaN), not 0, so that time averages can leave it out.
  EXPECT_TRUE(std::isnan(counts.Z_nr));
  EXPECT_DOUBLE_EQ(counts.non_rattler_fraction, 0.0);
  // Closed into a ring, every grain has the 2 contacts a frictional disk needs.
  chain.push_back(touching(n - 1, 0));
  const ContactCounts ring = count_contacts(n, chain, true);
  EXPECT_EQ(ring.rattlers, 0);
  EXPECT_DOUBLE_EQ(ring.Z_nr, 2.0);
}

TEST(ContactCounting, KnownRattlersInAPackingAreRemovedAndTheBackboneKept) {
  const int L = 6, backbone = L * L;
  std::vector<Contact> contacts = square_lattice(L);
  const int loose = backbone, dangling_a = backbone + 1, dangling_b = backbone + 2;
  contacts.push_back(touching(loose, 0));  // 2 contacts: a rattler for frictionless disks
  contacts.push_back(touching(loose, 7));
  contacts.push_back(touching(dangling_a, 14));  // 3 contacts until b goes, then 2
  contacts.push_back(touching(dangling_a, 15));
  contacts.push_back(touching(dangling_a, dangling_b));
  const int grains = backbone + 4;  // the last grain has no contact at all
  const ContactCounts counts = count_contacts(grains, contacts, false);
  EXPECT_EQ(counts.rattlers, 4);
  // The backbone keeps exactly its own lattice contacts: Z_nr = 4
  EXPECT_DOUBLE_EQ(counts.Z_nr, 4.0);
  EXPECT_DOUBLE_EQ(counts.non_rattler_fraction, static_cast<double>(backbone) / grains);
  // Z over everyone: (2·2L² + 2·(2 + 3)) / (L² + 4)
  EXPECT_DOUBLE_EQ(counts.Z, (4.0 * backbone + 10.0) / grains);
}

TEST(ContactCounting, WallContactsCountOnceForTheirFreeGrainAndSupportIt) {
  // Two grains on the bottom wall, touching each other: each has 1 grain + 1 wall contact.
  std::vector<Contact> contacts{touching(0, 1), touching(0, kBottomWall),
                                touching(1, kBottomWall, true)};
  const ContactCounts counts = count_contacts(2, contacts, true);
  EXPECT_DOUBLE_EQ(counts.Z, 2.0);  // (2·1 + 2) / 2
  EXPECT_EQ(counts.rattlers, 0);    // 2 contacts each suffice with friction
  EXPECT_DOUBLE_EQ(counts.Z_nr, 2.0);
  EXPECT_DOUBLE_EQ(counts.zeta, 0.5);  // the sliding wall contact
  // Frictionless, 2 < 3: both are rattlers
  EXPECT_EQ(count_contacts(2, contacts, false).rattlers, 2);
}

TEST(ContactCounting, ZetaFractionIsTheShareOfContactsThatSlide) {
  // Three grains: 0–1 sliding, 1–2 sticking, 2 on the top wall sliding, 0–2 touching without
  // force (not a contact). 3 contacts, 2 sliding.
  Contact clipped = touching(0, 2, true);
  clipped.fn = 0;
  const std::vector<Contact> contacts{touching(0, 1, true), touching(1, 2), touching(2, kTopWall, true), clipped};
  const ContactCounts counts = count_contacts(3, contacts, true);
  EXPECT_DOUBLE_EQ(counts.zeta_fraction, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(counts.zeta, 2.0 / 3.0);   // 2 sliding over 3 grains
  EXPECT_DOUBLE_EQ(counts.Z, 5.0 / 3.0);      // (2·2 + 1) / 3
  // ζ = ζ_fraction (Z + N_gw/N) / 2, with N_gw = 1
  EXPECT_DOUBLE_EQ(counts.zeta, counts.zeta_fraction * (counts.Z + 1.0 / 3.0) / 2);
  // Without wall contacts ζ = ζ_fraction Z / 2: every contact of the triangular lattice slides.
  const ContactCounts lattice = count_contacts(36, triangular_lattice(6, true), true);
  EXPECT_DOUBLE_EQ(lattice.zeta_fraction, 1.0);
  EXPECT_DOUBLE_EQ(lattice.zeta, lattice.zeta_fraction * lattice.Z / 2);
  EXPECT_DOUBLE_EQ(count_contacts(36, triangular_lattice(6, false), true).zeta_fraction, 0.0);
  // No contact: no fraction.
  EXPECT_TRUE(std::isnan(count_contacts(3, std::vector<Contact>{clipped}, true).zeta_fraction));
}

TEST(ContactCounting, ContactsWithoutNormalForceDoNotCount) {
  std::vector<Contact> contacts = square_lattice(4);
  Contact separating = touching(0, 5);
  separating.fn = 0.0;
  contacts.push_back(separating);
  EXPECT_DOUBLE_EQ(count_contacts(16, contacts, false).Z, 4.0);
}

}  // namespace
}  // namespace granular::engine::measure

namespace granular::engine::measure {
namespace {

// A hypostatic frictionless network, as in a flowing packing at Z ≈ 3.2: a closed strip of
// triangles where every grain has 3 or 4 contacts would survive, but a ring with chords on
// every other grain (Z = 3) loses the 2-contact grains first and then dissolves completely.
TEST(ContactCounting, AHypostaticFrictionlessNetworkDissolvesAndHasNoZnr) {
  const int n = 20;
  std::vector<Contact> contacts;
  for (int g = 0; g < n; ++g) contacts.push_back(touching(g, (g + 1) % n));
  for (int g = 0; g < n; g += 4) contacts.push_back(touching(g, g + 2));  // chords: Z = 2 + 10/20
  const ContactCounts counts = count_contacts(n, contacts, false);
  EXPECT_DOUBLE_EQ(counts.Z, 2.0 + 2.0 * (n / 4) / n);
  EXPECT_EQ(counts.rattlers, n);
  EXPECT_TRUE(std::isnan(counts.Z_nr));
  EXPECT_DOUBLE_EQ(counts.non_rattler_fraction, 0.0);
  // The same frictional grains need only 2 contacts: nothing is removed and Z_nr = Z.
  const ContactCounts frictional = count_contacts(n, contacts, true);
  EXPECT_EQ(frictional.rattlers, 0);
  EXPECT_DOUBLE_EQ(frictional.Z_nr, frictional.Z);
  EXPECT_DOUBLE_EQ(frictional.non_rattler_fraction, 1.0);
}

// ---- Maxwell counts on a set of grains (the bulk backbone) ----

// K4 on grains 0–3 (degree 3 each), grain 4 a rattler on grain 0, grain 5 outside the bulk
// touching grain 1, a wall contact on grain 0, and a clipped contact (fn = 0) between 2 and 4.
std::vector<Contact> k4_with_rattler_and_wall(bool sliding) {
  std::vector<Contact> c = {touching(0, 1), touching(0, 2), touching(0, 3), touching(1, 2),
                            touching(1, 3), touching(2, 3, sliding), touching(0, 4), touching(1, 5),
                            touching(0, kBottomWall, sliding)};
  Contact clipped = touching(2, 4);
  clipped.fn = 0;
  c.push_back(clipped);
  return c;
}

const std::vector<bool> kBulk = {true, true, true, true, true, false};
const std::vector<bool> kEveryone(6, true);

TEST(MeasureContactSet, BulkWithRattlersCountsWallContactsTwiceAndSharesBoundaryContacts) {
  const auto contacts = k4_with_rattler_and_wall(false);
  const SetCounts bulk = count_set(kBulk, kEveryone, contacts, false);
  // Ends at bulk grains: 0: 3 + 1 (rattler) + 2 (wall) = 6; 1: 3 + 1 (to grain 5, outside) = 4;
  // 2: 3; 3: 3; 4: 1. Z = 17/5 = 3.4, δZ = 4 − 3.4 = 0.6.
  EXPECT_DOUBLE_EQ(bulk.Z, 3.4);
  EXPECT_DOUBLE_EQ(bulk.dZ, 0.6);
  EXPECT_DOUBLE_EQ(bulk.fraction, 5.0 / 6.0);
  // Today's all-grain Z counts the wall contact once: (2·8 + 1)/6.
  EXPECT_DOUBLE_EQ(count_contacts(6, contacts, false).Z, 17.0 / 6.0);
}

TEST(MeasureContactSet, BackboneDropsRattlersAndTheirContacts) {
  const auto contacts = k4_with_rattler_and_wall(false);
  const std::vector<bool> kept = non_rattlers(6, contacts, false);
  EXPECT_EQ(kept, (std::vector<bool>{true, true, true, true, false, false}));
  const SetCounts backbone = count_set(kBulk, kept, contacts, false);
  // 0: 3 + 2 (wall) = 5; 1, 2, 3: 3 each. Z = 14/4 = 3.5, δZ = 0.5.
  EXPECT_DOUBLE_EQ(backbone.Z, 3.5);
  EXPECT_DOUBLE_EQ(backbone.dZ, 0.5);
  EXPECT_DOUBLE_EQ(backbone.fraction, 4.0 / 6.0);
}

TEST(MeasureContactSet, SlidingContactsEnterZetaByTheirEnds) {
  const auto contacts = k4_with_rattler_and_wall(true);
  const std::vector<bool> kept = non_rattlers(6, contacts, true);  // threshold 2: 4 and 5 still go
  EXPECT_EQ(kept, (std::vector<bool>{true, true, true, true, false, false}));
  const SetCounts backbone = count_set(kBulk, kept, contacts, true);
  // Sliding ends: (2, 3) one at each grain, the wall contact both at grain 0: ζ = 4/(2·4) = 0.5.
  // δZ = 3 + ζ − Z = 3 + 0.5 − 3.5 = 0: this backbone is isostatic.
  EXPECT_DOUBLE_EQ(backbone.zeta, 0.5);
  EXPECT_DOUBLE_EQ(backbone.dZ, 0.0);
}

TEST(MeasureContactSet, WholeLatticeAgreesWithTheAllGrainCount) {
  const auto contacts = triangular_lattice(6, true);
  const std::vector<bool> all(36, true);
  const SetCounts set = count_set(all, all, contacts, true);
  const ContactCounts counts = count_contacts(36, contacts, true);
  EXPECT_DOUBLE_EQ(set.Z, counts.Z);
  EXPECT_DOUBLE_EQ(set.zeta, counts.zeta);
  EXPECT_DOUBLE_EQ(set.dZ, distance_to_isostaticity(counts, true));
}

// ---- δZ with the seed's ζ, "the fraction of sliding contacts" (docs/results/definitions.md) ----

TEST(SeedZeta, DeltaZWithTheFractionOfSlidingContactsAgainstSlidingContactsPerGrain) {
  // Three grains: 0–1 sliding, 1–2 sticking, 2 on the top wall sliding, 0–2 clipped (fn = 0).
  // Z = (2·2 + 1)/3 = 5/3; ζ (ours) = 2 sliding / 3 grains; ζ_fraction = 2 sliding / 3 contacts.
  Contact clipped = touching(0, 2, true);
  clipped.fn = 0;
  const std::vector<Contact> contacts{touching(0, 1, true), touching(1, 2),
                                      touching(2, kTopWall, true), clipped};
  const ContactCounts counts = count_contacts(3, contacts, true);
  // ours: 3 + ζ − Z = 3 + 2/3 − 5/3 = 2;  the seed's words: 3 + ζ_fraction − Z, the same here
  // because N_gg + N_gw = N (3 contacts, 3 grains)
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(counts, true), 2.0);
  EXPECT_DOUBLE_EQ(distance_to_isostaticity_zeta_fraction(counts, true),
                   3.0 + 2.0 / 3.0 - 5.0 / 3.0);
  // A triangular lattice with every contact sliding: Z = 6, ζ = 3 per grain, ζ_fraction = 1.
  // Ours: 3 + 3 − 6 = 0 (isostatic); the seed's words: 3 + 1 − 6 = −2. They differ by
  // ζ − ζ_fraction = ζ_fraction (Z/2 − 1) (no wall contacts).
  const ContactCounts lattice = count_contacts(36, triangular_lattice(6, true), true);
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(lattice, true), 0.0);
  EXPECT_DOUBLE_EQ(distance_to_isostaticity_zeta_fraction(lattice, true), -2.0);
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(lattice, true) -
                       distance_to_isostaticity_zeta_fraction(lattice, true),
                   lattice.zeta_fraction * (lattice.Z / 2 - 1));
}

TEST(SeedZeta, BothReadingsCoincideWithoutFrictionOrWithoutSliding) {
  for (bool sliding : {false, true}) {
    // μp = 0: δZ = 4 − Z either way (ζ does not enter).
    const ContactCounts frictionless = count_contacts(36, triangular_lattice(6, sliding), false);
    EXPECT_EQ(distance_to_isostaticity_zeta_fraction(frictionless, false),
              distance_to_isostaticity(frictionless, false));
    EXPECT_DOUBLE_EQ(distance_to_isostaticity_zeta_fraction(frictionless, false), -2.0);
  }
  // μp > 0 and nothing sliding: ζ = ζ_fraction = 0, δZ = 3 − Z either way.
  const ContactCounts sticking = count_contacts(36, triangular_lattice(6, false), true);
  EXPECT_EQ(distance_to_isostaticity_zeta_fraction(sticking, true),
            distance_to_isostaticity(sticking, true));
  EXPECT_DOUBLE_EQ(distance_to_isostaticity(sticking, true), -3.0);
  // Without a contact the fraction is undefined: NaN with friction, 4 − 0 without.
  EXPECT_TRUE(std::isnan(distance_to_isostaticity_zeta_fraction(
      count_contacts(3, std::vector<Contact>{}, true), true)));
  EXPECT_DOUBLE_EQ(distance_to_isostaticity_zeta_fraction(
                       count_contacts(3, std::vector<Contact>{}, false), false),
                   4.0);
}

TEST(SeedZeta, TheBulkSetsOwnFractionOfSlidingEnds) {
  const auto contacts = k4_with_rattler_and_wall(true);
  const SetCounts bulk = count_set(kBulk, kEveryone, contacts, true);
  // Ends at bulk grains: 17 (see above); sliding ends: (2, 3) one at each, the wall contact two
  // at grain 0 = 4. ζ_fraction = 4/17; ours ζ = 4/(2·5) = 0.4, Z = 3.4.
  EXPECT_DOUBLE_EQ(bulk.zeta_fraction, 4.0 / 17.0);
  EXPECT_DOUBLE_EQ(bulk.dZ, 3.0 + 0.4 - 3.4);
  EXPECT_DOUBLE_EQ(bulk.dZ_zeta_fraction, 3.0 + 4.0 / 17.0 - 3.4);
  // μp = 0 (no sliding possible): the two readings are one number.
  const SetCounts frictionless =
      count_set(kBulk, kEveryone, k4_with_rattler_and_wall(false), false);
  EXPECT_EQ(frictionless.dZ_zeta_fraction, frictionless.dZ);
  EXPECT_DOUBLE_EQ(frictionless.zeta_fraction, 0.0);
  // Over the whole wall-less lattice the set's fraction is the all-grain fraction.
  const std::vector<bool> all(36, true);
  const auto lattice = triangular_lattice(6, true);
  EXPECT_DOUBLE_EQ(count_set(all, all, lattice, true).zeta_fraction,
                   count_contacts(36, lattice, true).zeta_fraction);
  EXPECT_DOUBLE_EQ(count_set(all, all, lattice, true).dZ_zeta_fraction,
                   distance_to_isostaticity_zeta_fraction(count_contacts(36, lattice, true), true));
}

TEST(MeasureContactSet, EmptySetHasNoCount) {
  const auto contacts = k4_with_rattler_and_wall(false);
  const SetCounts none = count_set(std::vector<bool>(6, false), kEveryone, contacts, false);
  EXPECT_TRUE(std::isnan(none.Z));
  EXPECT_TRUE(std::isnan(none.dZ_zeta_fraction));
  EXPECT_DOUBLE_EQ(none.fraction, 0.0);
}

}  // namespace
}  // namespace granular::engine::measure
