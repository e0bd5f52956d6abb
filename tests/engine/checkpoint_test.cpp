// Checkpoints: a run stopped anywhere and restored finishes bit-identical; damaged blobs are
// refused with a reason.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::expect_identical;
using testing::run_to_end;
using testing::small_run;

// Steps at which a small run first is in each phase (found by stepping one at a time).
std::map<Phase, std::uint64_t> phase_starts() {
  Simulation probe(small_run());
  std::map<Phase, std::uint64_t> starts{{Phase::preparing, 0}};
  while (!probe.done()) {
    const Progress p = probe.advance(1);
    starts.emplace(p.phase, p.steps);
  }
  return starts;
}

TEST(Checkpoint, RestoredRunFinishesBitIdenticalFromAnyStopPoint) {
  Simulation reference(small_run());
  run_to_end(reference);
  const std::vector<std::byte> final_state = reference.checkpoint();

  // Stop points in preparation, right after it, in the transient, at and after the start of
  // measuring.
  auto starts = phase_starts();
  ASSERT_TRUE(starts.count(Phase::transient) && starts.count(Phase::measuring));
  const std::uint64_t transient = starts[Phase::transient], measuring = starts[Phase::measuring];
  const std::uint64_t stops[] = {1, transient / 2, transient, (transient + measuring) / 2, measuring,
                                 measuring + 123};
  for (std::uint64_t stop : stops) {
    Simulation first(small_run());
    first.advance(stop);
    ASSERT_FALSE(first.done());
    const std::vector<std::byte> blob = first.checkpoint();
    Simulation restored = Simulation::restore(blob);
    EXPECT_EQ(restored.checkpoint(), blob) << "stop " << stop;
    EXPECT_EQ(restored.progress().steps, stop);
    run_to_end(restored);
    EXPECT_EQ(restored.checkpoint(), final_state) << "stop " << stop << " phase " << to_string(first.progress().phase);
    expect_identical(restored.results(), reference.results());
  }
}

// A run with a measure key whose record field is part of the state, interrupted 123 steps into
// the record: the blob round-trips, the key survives it, and the resumed run ends bit-identical
// to the uninterrupted one; returns the uninterrupted run's results for the field's own check.
RunResults expect_keyed_record_resumes_bit_identical(const RunParameters& parameters,
                                                     bool MeasureParameters::*key) {
  Simulation reference(parameters);
  run_to_end(reference);
  Simulation first(parameters);
  while (first.progress().phase != Phase::measuring) first.advance(1);
  first.advance(123);
  EXPECT_FALSE(first.done());
  const std::vector<std::byte> blob = first.checkpoint();
  Simulation restored = Simulation::restore(blob);
  EXPECT_EQ(restored.checkpoint(), blob);
  EXPECT_TRUE(restored.parameters().measure.*key);
  run_to_end(restored);
  EXPECT_EQ(restored.checkpoint(), reference.checkpoint());
  expect_identical(restored.results(), reference.results());
  return reference.results();
}

TEST(Checkpoint, TheSeedsGammaReadingResumesBitIdentical) {
  // gamma_mean_rate's sums (record.gamma_mean_rate) are part of the state.
  RunParameters parameters = small_run();
  parameters.measure.gamma_mean_rate = true;
  const RunResults reference =
      expect_keyed_record_resumes_bit_identical(parameters, &MeasureParameters::gamma_mean_rate);
  EXPECT_TRUE(std::isfinite(reference.dGamma_mean_rate));
}

TEST(Checkpoint, TheRotationalEnergyResumesBitIdentical) {
  // rotational_energy's column (record.dEk_rot) is part of the state.
  RunParameters parameters = small_run();
  parameters.measure.rotational_energy = true;
  const RunResults reference =
      expect_keyed_record_resumes_bit_identical(parameters, &MeasureParameters::rotational_energy);
  EXPECT_TRUE(std::isfinite(reference.dEk_rot.mean));
}

TEST(Checkpoint, TheDisplacementGammaResumesBitIdentical) {
  // gamma_displacement's grain displacements (bodies.x_travel, 123 steps into a sample
  // interval here), their start time and their Γ̇ histogram are part of the state.
  RunParameters parameters = small_run();
  parameters.measure.gamma_displacement = true;
  const RunResults reference =
      expect_keyed_record_resumes_bit_identical(parameters, &MeasureParameters::gamma_displacement);
  EXPECT_TRUE(std::isfinite(reference.dGamma_displacement) &&
              std::isfinite(reference.dGamma_displacement_mean_rate));
}

TEST(Checkpoint, WithoutTheDisplacementGammaTheStateHoldsNoneOfItsFields) {
  Simulation simulation(small_run());
  while (simulation.progress().phase != Phase::measuring) simulation.advance(1);
  simulation.advance(123);
  const std::vector<std::byte> blob = simulation.checkpoint();
  const std::string text(reinterpret_cast<const char*>(blob.data()), blob.size());
  EXPECT_EQ(text.find("x_travel"), std::string::npos);
  EXPECT_EQ(text.find("travel_start_time"), std::string::npos);
  EXPECT_EQ(text.find("gamma_displacement_mean_rate"), std::string::npos);
  EXPECT_EQ(text.find("record.gamma_displacement"), std::string::npos);
}

TEST(Checkpoint, ASignStopRunResumesBitIdenticalAndStillStopsOnTheSign) {
  // sign_stop is a parameter of the state: interrupted in its record, the run resumes, keeps the
  // field and stops where the uninterrupted one stops.
  RunParameters p = testing::sign_stop_scene();
  p.convergence.sign_stop = kSignStopDZBulk;
  Simulation reference(p);
  run_to_end(reference);
  ASSERT_EQ(reference.results().status, RunStatus::converged) << reference.results().message;
  Simulation first(p);
  while (first.progress().phase != Phase::measuring) first.advance(1);
  first.advance((reference.progress().steps - first.progress().steps) / 2);  // midway in its record
  ASSERT_FALSE(first.done());
  const std::vector<std::byte> blob = first.checkpoint();
  Simulation restored = Simulation::restore(blob);
  EXPECT_EQ(restored.parameters().convergence.sign_stop, kSignStopDZBulk);
  run_to_end(restored);
  EXPECT_EQ(restored.checkpoint(), reference.checkpoint());
  expect_identical(restored.results(), reference.results());
}

TEST(Checkpoint, DamagedBlobsAreRefused) {
  Simulation simulation(small_run());
  simulation.advance(100);
  const std::vector<std::byte> blob = simulation.checkpoint();

  std::vector<std::byte> flipped = blob;
  flipped[flipped.size() / 2] ^= std::byte{1};
  EXPECT_THROW(Simulation::restore(flipped), CheckpointError);

  const std::vector<std::byte> truncated(blob.begin(), blob.end() - 8);
  EXPECT_THROW(Simulation::restore(truncated), CheckpointError);

  std::vector<std::byte> foreign = blob;
  foreign[0] = std::byte{'X'};
  EXPECT_THROW(Simulation::restore(foreign), CheckpointError);

  EXPECT_THROW(Simulation::restore({}), CheckpointError);

  run_to_end(simulation);
  EXPECT_THROW(Simulation::restore(simulation.prepared_packing()), CheckpointError);  // a packing, not a state
  try {
    Simulation::restore(flipped);
  } catch (const CheckpointError& error) {
    EXPECT_NE(std::string(error.what()).find("checksum"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace granular::engine
