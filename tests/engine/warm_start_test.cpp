// The warm start along I: the rescale of a sheared state to a new I (engine/dynamics/
// rescale_shear.hpp) and a whole run started from another run's end state.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/checkpoint/archive.hpp"
#include "engine/dynamics/rescale_shear.hpp"
#include "engine/identity.hpp"
#include "engine/simulation.hpp"
#include "tests/engine/dem_fixture.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::expect_identical;
using testing::run_to_end;
using testing::small_run;

TEST(RescaleShear, GivesTheAffineProfileAndWallSpeedOfTheNewIAndScalesTheFluctuations) {
  // Three grains across a gap H = 10 sheared at I_old = 0.1 (V = I H), each with its own
  // fluctuation about u(y) = V y/H; carried to I_new = 0.03.
  const double height = 10, old_rate = 0.1, new_rate = 0.03, factor = new_rate / old_rate;
  const double fluctuation_x[] = {0.02, -0.05, 0.01}, fluctuation_y[] = {-0.01, 0.03, 0.0};
  const double y[] = {2.0, 5.0, 8.5}, spin_fluctuation[] = {0.004, -0.02, 0.0};
  std::vector<testing::GrainSpec> grains;
  for (int k = 0; k < 3; ++k)
    grains.push_back({1.0 + 2.0 * k, y[k], 0.5, old_rate * y[k] + fluctuation_x[k],
                      fluctuation_y[k], -0.5 * old_rate + spin_fluctuation[k]});
  System system = testing::make_system(grains, {}, 10, height, {.friction = 0.4});
  system.top.vx = old_rate * height;
  system.top.vy = 0.002;

  rescale_shear(system, factor);

  // The wall speed of the new I: V = I_new H.
  EXPECT_NEAR(system.top.vx, new_rate * height, 1e-15);
  EXPECT_NEAR(system.top.vy, factor * 0.002, 1e-15);
  for (int k = 0; k < 3; ++k) {
    // v = u_new(y) + f δv, with u_new(y) = V_new (y − y_bottom)/H
    const double affine = system.top.vx * (y[k] - system.bottom.y) / height;
    EXPECT_NEAR(system.bodies.vx[k], affine + factor * fluctuation_x[k], 1e-15) << k;
    EXPECT_NEAR(system.bodies.vy[k], factor * fluctuation_y[k], 1e-15) << k;
    // ω = −γ̇_new/2 + f δω
    EXPECT_NEAR(system.bodies.omega[k], -0.5 * new_rate + factor * spin_fluctuation[k], 1e-15) << k;
    // Positions are kept.
    EXPECT_EQ(system.bodies.y[k], y[k]);
  }
}

// A finished run at I = 0.1 and the parameters of its neighbour at I = 0.05.
struct Neighbours {
  std::vector<std::byte> end_state;
  RunParameters next;
  RunResults source;
};

Neighbours finished_source() {
  Simulation source(small_run());
  run_to_end(source);
  RunParameters next = small_run();
  next.point.inertial_number = 0.05;
  return {source.checkpoint(), next, source.results()};
}

TEST(WarmStart, ContinuesTheSourcesFlowRescaledToTheNewI) {
  auto [end_state, next, source] = finished_source();
  next.measure.sample_strain = 0.000625;  // the 8 samples a run must at least take
  next.convergence.transient_strain = 0.005;
  next.convergence.min_strain = 0.005;
  next.convergence.max_strain = 0.01;
  next.convergence.rel_tol = 0;
  Simulation warm = Simulation::warm_start(next, end_state);
  EXPECT_EQ(warm.progress().phase, Phase::transient);
  EXPECT_EQ(warm.progress().strain, 0.0);
  run_to_end(warm);
  const RunResults r = warm.results();
  ASSERT_FALSE(r.series.empty()) << r.message;
  const Sample &first = r.series.front(), &last = source.series.back();
  // The grains are where the source left them (0.005 strain later): the same gap.
  EXPECT_NEAR(first.H, last.H, 0.01 * last.H);
  // Their fluctuations are the source's × I_new/I_old = 0.5: δE_k × 0.25 (a 40-grain snapshot
  // 0.1 time units later: within a factor 1.6, far from the source's own value, 4 times more).
  EXPECT_GT(first.Ek, 0.25 * last.Ek / 1.6);
  EXPECT_LT(first.Ek, 0.25 * last.Ek * 1.6);
  EXPECT_EQ(r.preparation_steps, 0u);  // nothing was prepared: the source's packing was sheared on
}

TEST(WarmStart, IsDeterministicAndCheckpointsLikeAnyRun) {
  auto [end_state, next, source] = finished_source();
  (void)source;
  Simulation a = Simulation::warm_start(next, end_state),
             b = Simulation::warm_start(next, end_state);
  a.advance(500);
  Simulation resumed = Simulation::restore(a.checkpoint());
  run_to_end(resumed);
  run_to_end(b);
  expect_identical(resumed.results(), b.results());
}

// The named entries of a format-10 state, in their order.
std::vector<std::pair<std::string, std::vector<std::byte>>> entries_of(
    const std::vector<std::byte>& blob) {
  checkpoint::Reader body(blob, checkpoint::Kind::full_state);
  std::vector<std::pair<std::string, std::vector<std::byte>>> entries;
  while (!body.at_end()) {
    auto& entry = entries.emplace_back();
    body(entry.first);
    body(entry.second);
  }
  return entries;
}

TEST(WarmStart, StartsItsOwnDisplacementsWhateverTheSourceMeasured) {
  // A source measured with gamma_displacement ends with its grains' displacements in its state;
  // a warm start drops them: without the key it runs bit for bit as from a source without it,
  // with the key it measures from its own record's start, and resumes like any run.
  RunParameters measured = small_run();
  measured.measure.gamma_displacement = true;
  Simulation source(measured);
  run_to_end(source);
  auto [plain_end_state, next, plain_source] = finished_source();
  (void)plain_source;
  Simulation from_measured = Simulation::warm_start(next, source.checkpoint()),
             from_plain = Simulation::warm_start(next, plain_end_state);
  run_to_end(from_measured);
  run_to_end(from_plain);
  expect_identical(from_measured.results(), from_plain.results());
  // Their states differ only in the prepared packing they carry, which names the parameters it
  // was made for, the source's key among them.
  const auto measured_entries = entries_of(from_measured.checkpoint()),
             plain_entries = entries_of(from_plain.checkpoint());
  ASSERT_EQ(measured_entries.size(), plain_entries.size());
  for (std::size_t k = 0; k < plain_entries.size(); ++k) {
    EXPECT_EQ(measured_entries[k].first, plain_entries[k].first);
    if (plain_entries[k].first == "prepared") continue;
    EXPECT_EQ(measured_entries[k].second, plain_entries[k].second) << plain_entries[k].first;
  }

  next.measure.gamma_displacement = true;
  Simulation a = Simulation::warm_start(next, source.checkpoint()),
             b = Simulation::warm_start(next, source.checkpoint());
  a.advance(500);
  Simulation resumed = Simulation::restore(a.checkpoint());
  run_to_end(resumed);
  run_to_end(b);
  expect_identical(resumed.results(), b.results());
  EXPECT_TRUE(std::isfinite(b.results().dGamma_displacement));
}

TEST(WarmStart, RefusesASourceOfAnotherPreparationNamingTheField) {
  auto [end_state, next, source] = finished_source();
  (void)source;
  next.point.stiffness = 200;
  try {
    (void)Simulation::warm_start(next, end_state);
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("warm start source: made with S = 100"), std::string::npos)
        << e.what();
  }
  Simulation unsheared(small_run());
  EXPECT_THROW((void)Simulation::warm_start(small_run(), unsheared.checkpoint()), CheckpointError);
}

TEST(WarmStart, IdentityNamesTheSourceAndItsMaxStrain) {
  const RunParameters p = small_run();
  const std::string cold = run_identity(p), warm = warm_start_identity(p, "0123456789abcdef", 20);
  EXPECT_NE(warm, cold);
  EXPECT_EQ(warm, warm_start_identity(p, "0123456789abcdef", 20));
  EXPECT_NE(warm, warm_start_identity(p, "0123456789abcdee", 20));
  EXPECT_NE(warm, warm_start_identity(p, "0123456789abcdef", 40));
  EXPECT_EQ(warm.size(), 16u);
}

}  // namespace
}  // namespace granular::engine
