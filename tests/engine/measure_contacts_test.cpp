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

}  // namespace
}  // namespace granular::engine::measure
