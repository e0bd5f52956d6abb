// The narrow phase's four-pair lanes (engine/dynamics/narrow_phase.hpp) are its scalar pairs, bit
// for bit: the touching pairs, their geometry and every spring, over a sheared periodic packing
// whose list has pairs across the periodic seam, separating pairs and a tail after the lanes.
// Compiled with the engine's Release code generation (tests/CMakeLists.txt), as the lanes exist
// only with AVX2 and FMA; skipped in a build without them.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "engine/dynamics/cell_builder.hpp"
#include "engine/dynamics/verlet_step.hpp"
#include "tests/engine/dem_fixture.hpp"

namespace granular::engine {
namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b, std::size_t count) {
  return a.size() >= count && b.size() >= count &&
         std::memcmp(a.data(), b.data(), count * sizeof(T)) == 0;
}

// The narrow phase done by test_pair alone, pair after pair.
template <bool Frictional>
void scalar_narrow_phase(System& s) {
  TouchingPairs& t = s.touching;
  t.resize(s.pairs.i.size());
  const narrow_phase::Arrays a{s.bodies.x.data(), s.bodies.y.data(), s.bodies.radius.data(),
                               s.pairs.i.data(),  s.pairs.j.data(),  s.pairs.spring.data(),
                               t.pair.data(),     t.nx.data(),       t.ny.data(),
                               t.r.data(),        s.constants.width, 0.5 * s.constants.width};
  std::size_t count = 0;
  for (std::size_t k = 0; k < s.pairs.i.size(); ++k)
    count = narrow_phase::test_pair<Frictional>(a, k, count);
  t.count = count;
}

TEST(NarrowPhase, FourPairLanesAreTheScalarPairsBitForBit) {
#ifndef GRANULAR_LANES
  GTEST_SKIP() << "built without AVX2 and FMA: the narrow phase has no lanes";
#endif
  System s = testing::shearing_cell(0.4, 61, 8);
  CellGrid grid;
  rebuild_pairs(s, grid);
  int across_seam = 0, separated = 0, with_tail = 0;
  for (int step = 0; step < 3000; ++step) {
    // verlet_step's stages, the narrow phase compared where contact_forces would start it
    half_kick<true>(s);
    drift(s);
    if (may_have_moved_beyond_skin(s) && moved_beyond_skin(s)) renumber_and_rebuild_pairs(s, grid);
    System lanes = s, scalar = s;
    find_touching_pairs<true>(lanes);
    scalar_narrow_phase<true>(scalar);
    ASSERT_EQ(lanes.touching.count, scalar.touching.count) << "step " << step;
    const std::size_t count = lanes.touching.count, pairs = s.pairs.i.size();
    ASSERT_TRUE(same_bits(lanes.touching.pair, scalar.touching.pair, count)) << "step " << step;
    ASSERT_TRUE(same_bits(lanes.touching.nx, scalar.touching.nx, count)) << "step " << step;
    ASSERT_TRUE(same_bits(lanes.touching.ny, scalar.touching.ny, count)) << "step " << step;
    ASSERT_TRUE(same_bits(lanes.touching.r, scalar.touching.r, count)) << "step " << step;
    ASSERT_TRUE(same_bits(lanes.pairs.spring, scalar.pairs.spring, pairs)) << "step " << step;
    for (std::size_t n = 0; n < count; ++n) {
      const std::size_t k = static_cast<std::size_t>(lanes.touching.pair[n]);
      across_seam +=
          std::abs(s.bodies.x[s.pairs.j[k]] - s.bodies.x[s.pairs.i[k]]) > 0.5 * s.constants.width;
    }
    for (std::size_t k = 0; k < pairs; ++k)
      separated += s.pairs.spring[k] != 0.0 && lanes.pairs.spring[k] == 0.0;
    with_tail += pairs % 4 != 0;
    contact_forces<true>(s);
    wall_forces(s);
    half_kick<true>(s);
  }
  EXPECT_GT(across_seam, 0);
  EXPECT_GT(separated, 0);
  EXPECT_GT(with_tail, 0);
}

// The force pass's four-contact lanes against its scalar contacts: an observer that does
// nothing but is not IgnoreContacts takes the scalar path.
struct ScalarPath {
  void operator()(const ContactRecord&) const {}
};

template <bool Frictional, bool Accounting>
void expect_force_lanes_are_scalar_contacts(double friction) {
#ifndef GRANULAR_LANES
  GTEST_SKIP() << "built without AVX2 and FMA: the pair loop has no lanes";
#endif
  System s = testing::shearing_cell(friction, 61, 8);
  CellGrid grid;
  rebuild_pairs(s, grid);
  for (int step = 0; step < 3000; ++step) {
    half_kick<Frictional>(s);
    drift(s);
    if (may_have_moved_beyond_skin(s) && moved_beyond_skin(s)) renumber_and_rebuild_pairs(s, grid);
    System scalar = s;
    const PairLoopTotals lanes_totals = contact_forces<Frictional, Accounting>(s);
    const PairLoopTotals scalar_totals =
        contact_forces<Frictional, Accounting>(scalar, ScalarPath{});
    const std::size_t bodies = static_cast<std::size_t>(s.body_count());
    ASSERT_TRUE(same_bits(s.bodies.fx, scalar.bodies.fx, bodies)) << "step " << step;
    ASSERT_TRUE(same_bits(s.bodies.fy, scalar.bodies.fy, bodies)) << "step " << step;
    ASSERT_TRUE(same_bits(s.bodies.torque, scalar.bodies.torque, bodies)) << "step " << step;
    ASSERT_TRUE(same_bits(s.pairs.spring, scalar.pairs.spring, s.pairs.spring.size()))
        << "step " << step;
    if (Accounting) {
      ASSERT_TRUE(same_bits(s.dissipative.xy, scalar.dissipative.xy, 2 * bodies))
          << "step " << step;
    }
    ASSERT_EQ(lanes_totals.worst_overlap_excess > 0, scalar_totals.worst_overlap_excess > 0);
    wall_forces(s);
    half_kick<Frictional>(s);
  }
}

TEST(NarrowPhase, ForcePassLanesAreTheScalarContactsBitForBit) {
  expect_force_lanes_are_scalar_contacts<true, true>(0.4);
  expect_force_lanes_are_scalar_contacts<true, false>(0.4);
  expect_force_lanes_are_scalar_contacts<false, true>(0.0);
  expect_force_lanes_are_scalar_contacts<false, false>(0.0);
}

}  // namespace
}  // namespace granular::engine
