// The record's energy ledger (engine/run/ledger.hpp): running sums over the recorded steps, a mark
// after every sample, and the steady part's wall load and energy balance as the differences from
// the mark before its first sample to the last one.
#include <gtest/gtest.h>

#include <array>

#include "engine/run/ledger.hpp"
#include "tests/engine/dem_fixture.hpp"

namespace granular::engine::run {
namespace {

// Marks 0, 1, 2 of a record by hand: wall work, non-stored work, the hold's work, energy, Σ F_y,
// steps.
// A mark's sums in LedgerMark's order.
std::array<double, 6> sums(const LedgerMark& m) {
  return {m.wall_work, m.non_stored_work, m.speed_change_work, m.energy, m.top_fy_sum, m.steps};
}

RecordLedger three_marks() {
  RecordLedger ledger;
  ledger.marks = {{0, 0, 0, 5, 0, 0}, {10, 6, 1, 8, 400, 100}, {30, 20, 2, 9, 1250, 300}};
  return ledger;
}

TEST(Ledger, TheSteadyPartsSumsAreTheDifferencesFromTheMarkBeforeItsFirstSample) {
  const RecordLedger ledger = three_marks();
  // from mark 1 (the steady part's first sample is sample 1) to mark 2
  const auto balance = steady_balance(ledger, 1, 4.0);
  ASSERT_TRUE(balance);
  // <F_y>/(P W) = (1250 − 400)/(300 − 100)/4
  EXPECT_DOUBLE_EQ(balance->wall_pressure_ratio, 850.0 / 200 / 4);
  // (W_walls + W_hold − D − ΔE)/W_walls = (20 + 1 − 14 − 1)/20
  EXPECT_DOUBLE_EQ(balance->energy_balance_residual, (20.0 + 1 - 14 - 1) / 20);
  // the whole record: from mark 0
  const auto whole = steady_balance(ledger, 0, 4.0);
  ASSERT_TRUE(whole);
  EXPECT_DOUBLE_EQ(whole->wall_pressure_ratio, 1250.0 / 300 / 4);
  EXPECT_DOUBLE_EQ(whole->energy_balance_residual, (30.0 + 2 - 20 - 4) / 30);
}

TEST(Ledger, APartWithoutRecordedStepsHasNoBalance) {
  const RecordLedger ledger = three_marks();
  // a start at or past the last mark leaves no step between the two marks
  EXPECT_FALSE(steady_balance(ledger, 2, 4.0));
  EXPECT_FALSE(steady_balance(ledger, 7, 4.0));
  EXPECT_FALSE(steady_balance(RecordLedger{}, 0, 4.0));
  RecordLedger started;
  started.begin(3.0);
  EXPECT_FALSE(steady_balance(started, 0, 4.0));
}

TEST(Ledger, TheRecordStartsFromZeroSumsWithItsFirstMark) {
  RecordLedger ledger = three_marks();
  ledger.top_fy_sum = ledger.wall_work = ledger.non_stored_work_sum = ledger.speed_change_work = 7;
  ledger.steps = 7;
  ledger.begin(3.0);
  ASSERT_EQ(ledger.marks.size(), 1u);
  EXPECT_EQ(sums(ledger.marks[0]), (std::array<double, 6>{0, 0, 0, 3, 0, 0}));
}

TEST(Ledger, ARecordedStepAddsTheTopWallsLoadAndWork) {
  System s = testing::make_system({{1, 1, 0.5}}, {}, 4, 4, {});
  s.constants.dt = 0.01;
  s.top.force_x = -2;
  s.top.force_y = 5;
  s.top.vx = 0.3;
  s.top.vy = 0.1;
  RecordLedger ledger;
  ledger.begin(0);
  ledger.add_wall_step(s);
  ledger.add_wall_step(s);
  EXPECT_EQ(ledger.steps, 2u);
  EXPECT_EQ(ledger.top_fy_sum, 10);
  // the grains' push on the wall is F, so the wall's work on the grains is −F·v dt
  EXPECT_DOUBLE_EQ(ledger.wall_work, 2 * -(-2 * 0.3 + 5 * 0.1) * 0.01);
  ledger.speed_change_work = 0.5;
  ledger.mark(4.0);
  ASSERT_EQ(ledger.marks.size(), 2u);
  EXPECT_EQ(ledger.energy_now, 4.0);
  EXPECT_EQ(sums(ledger.marks[1]), (std::array<double, 6>{ledger.wall_work, 0, 0.5, 4, 10, 2}));
}

}  // namespace
}  // namespace granular::engine::run
