// The pair loop's physics: Coulomb friction, Newton's third law, contact history, the
// frictionless kernel, and energy conservation of elastic frictionless contacts.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>

#include "engine/dynamics/verlet_step.hpp"
#include "engine/rng.hpp"
#include "tests/engine/dem_fixture.hpp"

namespace granular::engine {
namespace {

using testing::GrainSpec;
using testing::LawSpec;

// A non-rotating grain (a glued block) pressed with a normal load onto a locally flat wall (a
// wall grain of radius 1000) and pulled along x with a constant force.
struct SlidingBlock {
  System system;
  CellGrid grid;
  double load, pull;
  double worst_cap_ratio = 0;  // max |F_t| / (μp F_n) seen
  bool saw_sliding = false;

  SlidingBlock(double friction, double load_, double pull_) : load(load_), pull(pull_) {
    LawSpec law;
    law.friction = friction;
    const double big = 1000;
    const double overlap = load / law.kn;
    system = testing::make_system({{10.0, 0.5 - overlap, 0.5}}, {{10.0, -big, big}}, 40.0, 10.0, law);
    system.bodies.inverse_inertia[0] = 0;  // a block: it slides, it cannot roll
    rebuild_pairs(system, grid);
    forces();
  }
  // The engine's stages plus the external load and pull on grain 0.
  void forces() {
    contact_forces<true>(system, [&](const ContactRecord& r) {
      if (r.fn > 0) worst_cap_ratio = std::max(worst_cap_ratio, std::abs(r.ft) / (system.constants.friction * r.fn));
      saw_sliding |= r.sliding;
    });
    system.bodies.fx[0] += pull;
    system.bodies.fy[0] -= load;
  }
  void step() {
    half_kick<true>(system);
    drift(system);
    if (moved_beyond_skin(system)) rebuild_pairs(system, grid);
    forces();
    half_kick<true>(system);
  }
  void run(double time) {
    const auto steps = static_cast<int>(time / system.constants.dt);
    for (int k = 0; k < steps; ++k) step();
  }
};

TEST(Friction, PulledBlockSlidesWithCoulombFriction) {
  const double mu = 0.4, load = 1.0, pull = 0.6;
  SlidingBlock block(mu, load, pull);
  block.run(2.0);
  const double t1 = block.system.time, v1 = block.system.bodies.vx[0];
  block.run(3.0);
  const double t2 = block.system.time, v2 = block.system.bodies.vx[0];
  // m a = F_pull − μp N
  const double expected = (pull - mu * load) / block.system.bodies.mass[0];
  EXPECT_NEAR((v2 - v1) / (t2 - t1) / expected, 1.0, 0.01);
  EXPECT_TRUE(block.saw_sliding);
  EXPECT_LE(block.worst_cap_ratio, 1.0 + 1e-12);
}

TEST(Friction, BlockPulledBelowTheCapSticks) {
  const double mu = 0.4, load = 1.0, pull = 0.15;  // a sudden pull overshoots the spring to 2F < μp N
  SlidingBlock block(mu, load, pull);
  const double x0 = block.system.bodies.x[0];
  block.run(5.0);
  // Only the tangential spring stretches: |Δx| <= 2 F/k_t (the undamped spring overshoots once).
  EXPECT_LE(std::abs(block.system.bodies.x[0] - x0), 2 * pull / block.system.constants.kt + 1e-12);
  EXPECT_FALSE(block.saw_sliding);
  EXPECT_LE(block.worst_cap_ratio, 1.0 + 1e-12);
}

// A compressed, sheared polydisperse packing from the engine's own cell builder.
struct Packing {
  RunParameters parameters;
  System system;
  CellGrid grid;
  explicit Packing(double friction, int grains = 60) {
    parameters.point.friction = friction;
    parameters.point.stiffness = 1000;
    parameters.system.grains = grains;
    parameters.system.height = 8;
    Random random(parameters.system.seed);
    system = build_cell(parameters, random);
    system.top.vx = 0.5;  // shear while it falls, so that contacts slide and rotate
    testing::prime<true>(system, grid);
  }
};

TEST(PairLoop, ContactForcesObeyNewtonsThirdLawAndTheCoulombCap) {
  Packing packing(0.4);
  System& s = packing.system;
  double worst_cap = 0, worst_imbalance = 0;
  int sliding = 0, contacts = 0;
  for (int step = 0; step < 20000; ++step) {
    verlet_step<true>(s, packing.grid, [&](const ContactRecord& r) {
      if (r.fn > 0) worst_cap = std::max(worst_cap, std::abs(r.ft) / (s.constants.friction * r.fn)), ++contacts;
      sliding += r.sliding;
    });
    double sum_x = 0, sum_y = 0, scale = 0;
    for (int b = 0; b < s.body_count(); ++b) {
      sum_x += s.bodies.fx[b];
      sum_y += s.bodies.fy[b];
      scale += std::abs(s.bodies.fx[b]) + std::abs(s.bodies.fy[b]);
    }
    if (scale > 0) worst_imbalance = std::max(worst_imbalance, (std::abs(sum_x) + std::abs(sum_y)) / scale);
  }
  EXPECT_GT(contacts, 1000);
  EXPECT_GT(sliding, 0);
  EXPECT_LE(worst_cap, 1.0 + 1e-12);
  EXPECT_LT(worst_imbalance, 1e-13);
}

TEST(PairLoop, ContactSpringsSurviveNeighbourListRebuilds) {
  Packing packing(0.4);
  System& s = packing.system;
  for (int step = 0; step < 3000; ++step) verlet_step<true>(s, packing.grid);
  std::map<std::pair<int, int>, double> before;
  int loaded = 0;
  for (std::size_t k = 0; k < s.pairs.i.size(); ++k) {
    before[{s.pairs.i[k], s.pairs.j[k]}] = s.pairs.spring[k];
    loaded += s.pairs.spring[k] != 0;
  }
  ASSERT_GE(loaded, 5);
  // A rebuild from the current positions: a new list, the same touching pairs.
  const auto rebuilds = s.pairs.rebuilds;
  rebuild_pairs(s, packing.grid);
  EXPECT_EQ(s.pairs.rebuilds, rebuilds + 1);
  int carried = 0;
  for (std::size_t k = 0; k < s.pairs.i.size(); ++k) {
    auto found = before.find({s.pairs.i[k], s.pairs.j[k]});
    if (found == before.end()) {
      EXPECT_EQ(s.pairs.spring[k], 0.0);
      continue;
    }
    EXPECT_EQ(s.pairs.spring[k], found->second);
    carried += found->second != 0;
  }
  EXPECT_EQ(carried, loaded);  // every loaded spring was a touching pair, still listed
}

TEST(PairLoop, SpringIsDroppedWhenThePairSeparates) {
  LawSpec law;
  law.friction = 0.4;
  // An oblique, spinning collision loads the spring; after the rebound it must be zero.
  System s = testing::make_system({{5.0, 5.0, 0.5, 0.1, 0.03, 0.5}, {6.02, 5.2, 0.5}}, {}, 20.0, 10.0, law);
  CellGrid grid;
  testing::prime<true>(s, grid);
  double largest_spring = 0;
  bool separated_after_contact = false;
  for (int step = 0; step < 200000 && !separated_after_contact; ++step) {
    bool touching = false;
    verlet_step<true>(s, grid, [&](const ContactRecord& r) {
      touching = r.overlap > 0;
      largest_spring = std::max(largest_spring, std::abs(r.spring));
    });
    separated_after_contact = largest_spring > 0 && !touching;
  }
  ASSERT_TRUE(separated_after_contact);
  ASSERT_EQ(s.pairs.spring.size(), 1u);
  EXPECT_EQ(s.pairs.spring[0], 0.0);
}

TEST(PairLoop, FrictionlessKernelHasNoTangentialForcesOrRotation) {
  Packing packing(0.0);
  System& s = packing.system;
  double largest_tangential = 0;
  for (int step = 0; step < 5000; ++step)
    verlet_step<false>(s, packing.grid, [&](const ContactRecord& r) {
      largest_tangential = std::max(largest_tangential, std::abs(r.ft));
    });
  EXPECT_EQ(largest_tangential, 0.0);
  for (int i = 0; i < s.grains(); ++i) EXPECT_EQ(s.bodies.omega[i], 0.0);
  for (double spring : s.pairs.spring) EXPECT_EQ(spring, 0.0);
}

// The recorded step's second half kick fused with D (energy_ledger.hpp) is the kick then D, bit
// for bit: every velocity and D itself, frictional and frictionless, with a grain count that
// leaves a tail after the four-grain lanes.
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <bool Frictional>
void expect_fused_kick_and_ledger_bit_identical(double friction) {
  Packing packing(friction, 61);
  System& s = packing.system;
  ASSERT_NE(s.grains() % 4, 0);
  for (int step = 0; step < 3000; ++step) verlet_step<Frictional>(s, packing.grid);  // into contact
  int dissipating = 0;
  for (int step = 0; step < 200; ++step) {
    half_kick<Frictional>(s);
    drift(s);
    if (moved_beyond_skin(s)) rebuild_pairs(s, packing.grid);
    contact_forces<Frictional, true>(s);
    wall_forces(s);
    System apart = s;
    half_kick<Frictional>(apart);
    const double expected = non_stored_power(apart);
    const double fused = half_kick_and_non_stored_power<Frictional>(s);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(fused), std::bit_cast<std::uint64_t>(expected))
        << "step " << step;
    ASSERT_TRUE(same_bits(s.bodies.vx, apart.bodies.vx));
    ASSERT_TRUE(same_bits(s.bodies.vy, apart.bodies.vy));
    ASSERT_TRUE(same_bits(s.bodies.omega, apart.bodies.omega));
    ASSERT_EQ(std::bit_cast<std::uint64_t>(s.top.vy), std::bit_cast<std::uint64_t>(apart.top.vy));
    dissipating += fused != 0.0;
  }
  EXPECT_EQ(dissipating, 200);
}

TEST(PairLoop, RecordedStepsFusedKickAndLedgerAreTheKickThenTheLedgerBitForBit) {
  expect_fused_kick_and_ledger_bit_identical<true>(0.4);
  expect_fused_kick_and_ledger_bit_identical<false>(0.0);
}

// A closed box (two glued rows, periodic in x) of elastic frictionless grains.
System elastic_gas(int grains, double width, double height, std::uint64_t seed) {
  LawSpec law;
  law.restitution = 1.0;
  Random random(seed);
  std::vector<GrainSpec> free, walls;
  const int columns = static_cast<int>(width / 1.3);
  for (int i = 0; i < grains; ++i) {
    const double r = random.uniform(0.4, 0.6);
    free.push_back({(i % columns + 0.5) * 1.3, 1.3 + (i / columns) * 1.3, r, random.uniform(-1, 1), random.uniform(-1, 1)});
  }
  for (double x = 0; x + 1.0 <= width + 1e-9; x += 1.0) {
    walls.push_back({x, 0.0, 0.5});
    walls.push_back({x, height, 0.5});
  }
  return testing::make_system(free, walls, width, height + 1.0, law);
}

double mechanical_energy(const System& s) {
  const Bodies& b = s.bodies;
  double elastic = 0;
  for (std::size_t k = 0; k < s.pairs.i.size(); ++k) {
    const int i = s.pairs.i[k], j = s.pairs.j[k];
    const double dx = nearest_image(b.x[j] - b.x[i], s.constants.width), dy = b.y[j] - b.y[i];
    const double overlap = b.radius[i] + b.radius[j] - std::sqrt(dx * dx + dy * dy);
    if (overlap > 0) elastic += 0.5 * s.constants.kn * overlap * overlap;
  }
  return kinetic_energy(s) + elastic;
}

TEST(SlowPairLoop, ElasticFrictionlessBoxConservesEnergyOverAMillionSteps) {
  System s = elastic_gas(40, 12.0, 10.0, 7);
  CellGrid grid;
  testing::prime<false>(s, grid);
  const double initial = mechanical_energy(s);
  double worst = 0;
  for (int chunk = 0; chunk < 1000; ++chunk) {
    for (int step = 0; step < 1000; ++step) verlet_step<false>(s, grid);
    worst = std::max(worst, std::abs(mechanical_energy(s) / initial - 1));
  }
  // Each collision's onset (the force's slope jumps at δ = 0) leaves a small energy error; they
  // add up like a slow random walk: measured 0.22 % after 10^6 steps at dt = t_c/50 (a
  // first-order integrator gains orders of magnitude more). Bound: 0.5 %.
  EXPECT_LT(worst, 5e-3);
  for (int i = 0; i < s.grains(); ++i) {
    EXPECT_GT(s.bodies.y[i], 0.0);
    EXPECT_LT(s.bodies.y[i], 10.0);
  }
}

}  // namespace
}  // namespace granular::engine
