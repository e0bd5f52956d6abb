// When the run stops (engine/run/stopping.hpp): the stopping rule holds the statistics the run
// names, over the record's steady part only; the physical test must pass too; and each way of
// stopping says what decided.
#include <gtest/gtest.h>

#include <vector>

#include "engine/run/stopping.hpp"
#include "record_fixture.hpp"

namespace granular::engine::run {
namespace {

// A steady record whose statistics are all within 1 % but I, whose relative error is about 10 %.
Record record_with_noisy_I(std::size_t n) { return testing::steady_record(n, 0.1); }

// I 0.1, sampled every 0.01 strain, held to 2 % from 1 strain of steady part on, until strain 10.
RunParameters stopping_on(std::uint64_t statistics) {
  RunParameters p;
  p.point.inertial_number = 0.1;
  p.convergence = {.min_strain = 1, .max_strain = 10, .rel_tol = 0.02, .stopping_statistics = statistics};
  p.measure.sample_strain = 0.01;
  return p;
}

TEST(Stopping, TheMessageNamesTheStatisticsTheRuleHeld) {
  EXPECT_EQ(held_statistics_text(0), "mu, I, phi, Z, dZ, Ep and dEk all");
  EXPECT_EQ(held_statistics_text(127), "mu, I, phi, Z, dZ, Ep and dEk all");
  EXPECT_EQ(held_statistics_text(1), "mu");
  EXPECT_EQ(held_statistics_text(3), "mu and I");
  EXPECT_EQ(held_statistics_text(1 | 4 | 64), "mu, phi and dEk");
}

TEST(Stopping, TheRuleHoldsOnlyTheStatisticsTheRunNames) {
  Record record = record_with_noisy_I(400);
  EXPECT_TRUE(convergence_verdict(record, stopping_on(1)).verdict.converged);
  const statistics::MultiVerdict all = convergence_verdict(record, stopping_on(0));
  EXPECT_FALSE(all.verdict.converged);
  EXPECT_EQ(all.statistic, "I");
}

TEST(Stopping, TheRuleHoldsTheSteadyPartOnly) {
  Record record = record_with_noisy_I(400);
  // μ was noisy over the first half only.
  const std::vector<double> early = testing::noisy(0.3, 0.5, 200, 11);
  for (std::size_t k = 0; k < 200; ++k) record["mu"][k] = early[k];
  EXPECT_FALSE(convergence_verdict(record, stopping_on(1)).verdict.converged);
  record.steady_first = 200;
  EXPECT_TRUE(convergence_verdict(record, stopping_on(1)).verdict.converged);
  // ... and its strain counts the steady part's samples
  record.steady_first = 350;
  const statistics::MultiVerdict short_part = convergence_verdict(record, stopping_on(1));
  EXPECT_FALSE(short_part.verdict.converged);
  EXPECT_NE(short_part.verdict.reason.find("measured strain 0.5 < min_strain 1"), std::string::npos)
      << short_part.verdict.reason;
}

TEST(Stopping, AConvergedSteadyRecordStopsAndSaysWhatDecided) {
  Record record = record_with_noisy_I(400);
  StoppingNotes notes;
  notes.last_unconverged = "phi";
  const auto message = stop_if_converged(record, notes, stopping_on(1), 100, "wall brake released at strain 1");
  ASSERT_TRUE(message);
  EXPECT_EQ(message->rfind("converged: ", 0), 0u) << *message;
  EXPECT_NE(message->find("; mu within tolerance and steady, phi the last to pass; walls agree"), std::string::npos)
      << *message;
  const std::string end = "; " + record.steady_note + "; wall brake released at strain 1";
  EXPECT_EQ(message->substr(message->size() - end.size()), end);
  // the steady start was decided on the whole record first
  EXPECT_EQ(record.next_truncation_at, 425u);
}

TEST(Stopping, ARecordThatFailsTheRuleOrThePhysicalTestGoesOnAndTheNotesSayWhy) {
  Record record = record_with_noisy_I(400);
  StoppingNotes notes;
  EXPECT_FALSE(stop_if_converged(record, notes, stopping_on(0), 100, ""));
  EXPECT_EQ(notes.last_unconverged, "I");
  // Walls that carry different stresses fail the physical test.
  for (double& mu : record["mu_top"]) mu += 0.1;
  EXPECT_FALSE(stop_if_converged(record, notes, stopping_on(1), 100, ""));
  EXPECT_EQ(notes.last_unconverged, "the steady test");
  EXPECT_NE(notes.steady_reason.find("walls disagree"), std::string::npos) << notes.steady_reason;
}

TEST(Stopping, AtMaxStrainTheMessageSaysWhatWasNotMetAndWhereItMeasuredFrom) {
  Record record = record_with_noisy_I(400);
  RunParameters p = stopping_on(0);
  const std::string message = stop_unconverged(record, p, 100, "");
  EXPECT_EQ(message.rfind("reached max_strain 10 without converging; relative error of I ", 0), 0u) << message;
  EXPECT_NE(message.find("walls agree"), std::string::npos) << message;
  EXPECT_EQ(message.substr(message.size() - record.steady_note.size()), record.steady_note);
  EXPECT_EQ(record.next_truncation_at, 425u);
  p.convergence.rel_tol = 0;
  const std::string asked = stop_unconverged(record, p, 100, "wall brake released at strain 1");
  EXPECT_EQ(asked.rfind("reached max_strain 10 without converging (rel_tol 0: ran to max_strain as asked); ", 0), 0u)
      << asked;
  EXPECT_EQ(asked.substr(asked.size() - 33), "; wall brake released at strain 1");
}

// sign_stop: the run placed only to show δZ_bulk's sign stops once it is settled, though I
// (10 % noisy) is not within rel_tol; not while δZ_bulk is within 3 errors of 0; and never
// without the field.
TEST(Stopping, ASignStopRunStopsOnceDZBulksSignIsSettledAndSaysSo) {
  RunParameters p = stopping_on(0);
  Record clear = record_with_noisy_I(400);
  clear["dZ_bulk"] = testing::noisy(0.02, 0.01, 400, 12);  // about 20 errors above 0
  Record at_zero = record_with_noisy_I(400);
  at_zero["dZ_bulk"] = testing::noisy(0.0, 0.01, 400, 13);
  StoppingNotes notes;
  EXPECT_FALSE(stop_if_converged(clear, notes, p, 100, ""));  // without the field: I decides
  p.convergence.sign_stop = kSignStopDZBulk;
  const auto message = stop_if_converged(clear, notes, p, 100, "");
  ASSERT_TRUE(message);
  EXPECT_EQ(message->rfind("dZ_bulk's sign settled: 0.02", 0), 0u) << *message;
  EXPECT_NE(
      message->find(
          "and steady (sign_stop dZ_bulk: mu, I, phi, Z, dZ, Ep and dEk all not held to rel_tol; "
          "relative error of I "),
      std::string::npos)
      << *message;
  EXPECT_NE(message->find("walls agree"), std::string::npos) << *message;
  EXPECT_FALSE(stop_if_converged(at_zero, notes, p, 100, ""));
  // At max_strain its message says why the sign did not settle either.
  const std::string unsettled = stop_unconverged(at_zero, p, 100, "");
  EXPECT_NE(unsettled.find("; dZ_bulk's sign unsettled: "), std::string::npos) << unsettled;
  // The steady test still holds it: walls that disagree keep a settled sign running.
  for (double& mu : clear["mu_top"]) mu += 0.1;
  EXPECT_FALSE(stop_if_converged(clear, notes, p, 100, ""));
  EXPECT_EQ(notes.last_unconverged, "the steady test");
}

}  // namespace
}  // namespace granular::engine::run
