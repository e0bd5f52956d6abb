// Spatial sorting (engine/neighbour/spatial_order.hpp): the renumbering is a relabelling only.
// Every grain keeps its state, every contact spring follows its pair, the next forces are the
// same grain by grain, and the grains end up in cell order.
#include <gtest/gtest.h>

#include <map>
#include <utility>

#include "engine/dynamics/cell_builder.hpp"
#include "engine/dynamics/verlet_step.hpp"
#include "engine/neighbour/spatial_order.hpp"
#include "tests/engine/dem_fixture.hpp"

namespace granular::engine {
namespace {

// A sheared, falling 120-grain packing with loaded contact springs, numbered as built.
System sheared_packing() {
  System s = testing::shearing_cell(0.4, 120, 10);
  CellGrid grid;
  testing::prime<true>(s, grid);
  for (int step = 0; step < 4000; ++step) {
    half_kick<true>(s);
    drift(s);
    if (moved_beyond_skin(s)) rebuild_pairs(s, grid);  // no renumbering: keep the build order
    contact_forces<true>(s);
    wall_forces(s);
    half_kick<true>(s);
  }
  return s;
}

// A grain is known by its position (identical bits before and after a relabelling).
using Key = std::pair<double, double>;

TEST(SpatialOrder, RenumberingKeepsEveryGrainSpringAndForce) {
  System original = sheared_packing();
  // gamma_displacement's per-grain displacements, one distinct value per grain.
  original.bodies.x_travel.resize(static_cast<std::size_t>(original.grains()));
  for (int i = 0; i < original.grains(); ++i) original.bodies.x_travel[i] = 1e-3 * i;
  System sorted = original;
  CellGrid grid_a, grid_b;
  rebuild_pairs(original, grid_a);
  sort_grains_by_cell(sorted, grid_b);
  rebuild_pairs(sorted, grid_b);

  // The same grains (positions, velocities, radii) under other numbers.
  std::map<Key, int> index_in_original;
  for (int i = 0; i < original.grains(); ++i) index_in_original[{original.bodies.x[i], original.bodies.y[i]}] = i;
  ASSERT_EQ(static_cast<int>(index_in_original.size()), original.grains());
  std::vector<int> to_original(sorted.body_count());
  bool renumbered = false;
  for (int i = 0; i < sorted.body_count(); ++i) {
    if (i >= sorted.grains()) {
      to_original[i] = i;  // wall grains keep their numbers
      continue;
    }
    auto found = index_in_original.find({sorted.bodies.x[i], sorted.bodies.y[i]});
    ASSERT_NE(found, index_in_original.end());
    to_original[i] = found->second;
    renumbered |= found->second != i;
    EXPECT_EQ(sorted.bodies.vx[i], original.bodies.vx[found->second]);
    EXPECT_EQ(sorted.bodies.omega[i], original.bodies.omega[found->second]);
    EXPECT_EQ(sorted.bodies.radius[i], original.bodies.radius[found->second]);
    EXPECT_EQ(sorted.bodies.x_travel[i], original.bodies.x_travel[found->second]);
  }
  EXPECT_TRUE(renumbered);

  // Every loaded spring is carried to its pair, with the same value.
  std::map<std::pair<int, int>, double> springs;
  int loaded = 0;
  for (std::size_t k = 0; k < original.pairs.i.size(); ++k) {
    springs[{original.pairs.i[k], original.pairs.j[k]}] = original.pairs.spring[k];
    loaded += original.pairs.spring[k] != 0;
  }
  ASSERT_GE(loaded, 20);
  int carried = 0;
  for (std::size_t k = 0; k < sorted.pairs.i.size(); ++k) {
    int i = to_original[sorted.pairs.i[k]], j = to_original[sorted.pairs.j[k]];
    if (i > j) std::swap(i, j);
    const double spring = springs.count({i, j}) ? springs[{i, j}] : 0.0;
    EXPECT_EQ(sorted.pairs.spring[k], spring);
    carried += spring != 0;
  }
  EXPECT_EQ(carried, loaded);

  // The next contact forces agree grain by grain (to rounding: the sums run in another order).
  contact_forces<true>(original);
  contact_forces<true>(sorted);
  for (int i = 0; i < sorted.body_count(); ++i) {
    const int o = to_original[i];
    EXPECT_NEAR(sorted.bodies.fx[i], original.bodies.fx[o], 1e-12 * (1 + std::abs(original.bodies.fx[o])));
    EXPECT_NEAR(sorted.bodies.fy[i], original.bodies.fy[o], 1e-12 * (1 + std::abs(original.bodies.fy[o])));
    EXPECT_NEAR(sorted.bodies.torque[i], original.bodies.torque[o], 1e-12 * (1 + std::abs(original.bodies.torque[o])));
  }
}

TEST(SpatialOrder, GrainsEndUpInCellOrder) {
  System s = sheared_packing();
  CellGrid grid;
  sort_grains_by_cell(s, grid);
  rebuild_pairs(s, grid);  // builds the grid again from the renumbered positions
  // Each cell's free grains are the next consecutive numbers.
  int next = 0;
  for (int cell = 0; cell < grid.cell_count(); ++cell) {
    for (std::int32_t body : grid.bodies_in(cell)) {
      if (body >= s.grains()) continue;
      EXPECT_EQ(body, next++) << "cell " << cell;
    }
  }
  EXPECT_EQ(next, s.grains());
}

TEST(SpatialOrder, WithoutTheDisplacementsTheRenumberingLeavesThemEmpty) {
  System sorted = sheared_packing();
  CellGrid grid;
  sort_grains_by_cell(sorted, grid);
  EXPECT_TRUE(sorted.bodies.x_travel.empty());
}

TEST(Drift, TheDisplacementsAreEachGrainsUnwrappedXTravel) {
  // Two grains moving along x, one across the periodic edge many times: x wraps, x_travel does not.
  System s = testing::make_system({{1, 2, 0.5, 0.7}, {5, 4, 0.5, -0.3}}, {}, 8, 6, {});
  s.bodies.x_travel.assign(2, 0.0);
  const int steps = 20000;
  for (int step = 0; step < steps; ++step) drift(s);
  const double elapsed = steps * s.constants.dt;
  EXPECT_NEAR(s.bodies.x_travel[0], 0.7 * elapsed, 1e-9 * elapsed);
  EXPECT_NEAR(s.bodies.x_travel[1], -0.3 * elapsed, 1e-9 * elapsed);
  ASSERT_GT(0.7 * elapsed, 8.0);  // wrapped at least once
  EXPECT_NEAR(wrap(1 + s.bodies.x_travel[0] - 8 * std::floor((1 + s.bodies.x_travel[0]) / 8), 8),
              s.bodies.x[0], 1e-9);
  EXPECT_GE(s.bodies.x[0], 0.0);
  EXPECT_LT(s.bodies.x[0], 8.0);
}

}  // namespace
}  // namespace granular::engine
