// The walls' backing lines (engine/dynamics/wall_backing.hpp): felt only by a grain squeezing
// through a wall row, with the reaction on the wall (the S 20 run a grain crossed is
// tests/e2e/simulate_test.cpp's SlowSimulateCommand.NoGrainPassesThroughAWallAtS20).
#include "engine/dynamics/wall_backing.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/contact/restitution.hpp"
#include "engine/system.hpp"

namespace granular::engine {
namespace {

// One free grain of radius 0.5 between walls at y 0 and 10, no wall grains (the lines do not
// read them).
System one_grain(double y, double vy) {
  System s;
  s.constants.grains = 1;
  s.constants.kn = 20;
  s.constants.zeta = contact::damping_ratio(0.5);
  s.bodies.resize(1);
  s.bodies.radius[0] = 0.5;
  s.bodies.mass[0] = 1;
  s.bodies.y[0] = y;
  s.bodies.vy[0] = vy;
  s.bottom.y = 0;
  s.top.y = 10;
  return s;
}

TEST(WallBacking, AGrainClearOfTheLinesFeelsNothing) {
  System s = one_grain(0.5, -1.0);  // touching the bottom line exactly: δ = 0
  EXPECT_EQ(backing_line_forces(s), 0);
  EXPECT_EQ(s.bodies.fy[0], 0.0);
  EXPECT_EQ(s.bottom.force_y, 0.0);
}

TEST(WallBacking, AGrainAcrossTheBottomLineIsPushedBackAndTheWallFeelsTheReaction) {
  System s = one_grain(0.3, -0.1);
  ASSERT_EQ(backing_line_forces(s), 1);
  // F = k_n δ + γ_n δ̇ with δ = 0.2, δ̇ = 0.1, γ_n from the grain's mass
  const double gamma = contact::normal_damping(1.0, 20, s.constants.zeta);
  EXPECT_DOUBLE_EQ(s.bodies.fy[0], 20 * 0.2 + gamma * 0.1);
  EXPECT_DOUBLE_EQ(s.bottom.force_y, -s.bodies.fy[0]);  // Newton's third law
}

TEST(WallBacking, AGrainAcrossTheTopLineIsPushedDownAndTheTopWallFeelsIt) {
  System s = one_grain(9.8, 0.0);
  s.top.vy = -0.05;  // the wall moving onto the grain: δ̇ = v_y − V_y = 0.05
  ASSERT_EQ(backing_line_forces(s), 1);
  const double gamma = contact::normal_damping(1.0, 20, s.constants.zeta);
  EXPECT_NEAR(s.bodies.fy[0], -(20 * 0.3 + gamma * 0.05), 1e-12);
  EXPECT_DOUBLE_EQ(s.top.force_y, -s.bodies.fy[0]);
}

TEST(WallBacking, NoAttractionWhileTheGrainLeavesTheLine) {
  System s = one_grain(0.45, 10.0);  // δ = 0.05, moving away fast: k δ + γ δ̇ < 0 is clipped
  backing_line_forces(s);
  EXPECT_EQ(s.bodies.fy[0], 0.0);
}

// A grain resting in the widest gap of a row (d_min / 2 between two grains of the smallest
// radius r_min, both of d = 0.8) sits above the line: sqrt((2 r)² − (r + gap/2)²) > r.
TEST(WallBacking, AGrainRestingInTheWidestGapDoesNotReachTheLine) {
  const double r = 0.4, gap = 0.4;
  const double height = std::sqrt((2 * r) * (2 * r) - (r + gap / 2) * (r + gap / 2));
  System s = one_grain(height, 0.0);
  s.bodies.radius[0] = r;
  EXPECT_EQ(backing_line_forces(s), 0);
}

}  // namespace
}  // namespace granular::engine
