// The end of preparation (engine/run/preparation.hpp): the rest test and when it is made, the
// prepared packing's blob, and the check that a packing was made with this run's preparation.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/checkpoint/archive.hpp"
#include "engine/run/preparation.hpp"
#include "tests/engine/dem_fixture.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine::run {
namespace {

// Two grains at rest under a top wall that carries P W = 4.
System resting() {
  System s = testing::make_system({{1, 1, 0.5}, {3, 1, 0.5}}, {}, 4, 4, {});
  s.constants.pressure = 1;
  s.constants.dt = 1.0 / 128;
  s.top.force_y = 4;
  return s;
}

TEST(Preparation, APackingIsAtRestWithItsGrainsAndWallStillAndTheWallCarryingTheLoad) {
  EXPECT_TRUE(at_rest(resting()));
  System moving = resting();
  // ½ m v² per grain above 1e-6
  moving.bodies.vx[0] = 3e-3;
  EXPECT_FALSE(at_rest(moving));
  System spinning = resting();
  spinning.bodies.omega[0] = 1;  // a rattler may spin for ever
  EXPECT_TRUE(at_rest(spinning));
  System wall_moving = resting();
  wall_moving.top.vy = 2e-4;
  EXPECT_FALSE(at_rest(wall_moving));
  System underloaded = resting();
  underloaded.top.force_y = 4 * (1 - 2e-3);
  EXPECT_FALSE(at_rest(underloaded));
}

TEST(Preparation, RestIsCheckedEveryHalfTimeUnitAndPreparationGivesUpAfterItsMaximumTime) {
  const System s = resting();  // dt 1/128: a check every 64 steps
  EXPECT_FALSE(preparation_over(s, 63));
  EXPECT_TRUE(preparation_over(s, 64));
  EXPECT_TRUE(preparation_over(s, 128));
  System moving = resting();
  moving.bodies.vx[0] = 1;
  EXPECT_FALSE(preparation_over(moving, 64));
  moving.time = kMaxPreparationTime;
  EXPECT_TRUE(preparation_over(moving, 64));
  EXPECT_FALSE(preparation_over(moving, 65));
}

TEST(Preparation, APackingBlobReadsBackWhatWasWritten) {
  PreparedPacking packing{testing::small_run(), resting(), 4.5, 1234};
  const std::vector<std::byte> blob = packing_blob(packing);
  const PreparedPacking back = read_packing(blob);
  EXPECT_EQ(back.built_height, 4.5);
  EXPECT_EQ(back.preparation_steps, 1234u);
  EXPECT_EQ(back.system.grains(), 2);
  EXPECT_EQ(back.made_for.system.grains, testing::small_run().system.grains);
  EXPECT_EQ(packing_blob(back), blob);
  // Another kind of blob is refused.
  checkpoint::Writer other;
  other(packing.built_height);
  EXPECT_THROW(read_packing(other.finish(checkpoint::Kind::full_state)), CheckpointError);
}

TEST(Preparation, APackingServesARunThatDiffersOnlyInWhatPreparationDoesNotRead) {
  const RunParameters made_for = testing::small_run();
  RunParameters other_shear = made_for;
  other_shear.point.inertial_number = 0.03;
  other_shear.convergence.max_strain = 7;
  other_shear.system.bulk_margin = 2;
  EXPECT_NO_THROW(check_same_preparation(made_for, other_shear));
  RunParameters other_friction = made_for;
  other_friction.point.friction = 0.1;
  try {
    check_same_preparation(made_for, other_friction, "warm start source");
    FAIL() << "a packing of another mu_p was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()), "warm start source: made with mu_p = 0.4, this run has 0.1");
  }
}

}  // namespace
}  // namespace granular::engine::run
