// The seed's top wall (wall_control pressure_feedback, engine/dynamics/wall_feedback.hpp): no
// inertia, moved each step by ΔH = dt (P_wall − P) W / ζ_w; ours (the default) untouched.
#include "engine/dynamics/wall_feedback.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/dynamics/verlet_step.hpp"
#include "engine/identity.hpp"
#include "engine/run/preparation.hpp"
#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::expect_identical;
using testing::results_of;
using testing::run_to_end;
using testing::small_run;

RunParameters feedback_run() {
  RunParameters p = small_run();
  p.system.wall_control = kPressureFeedbackWall;
  return p;
}

// The small run's packing, at rest under P (prepared under the inertial wall in both modes),
// with the feedback wall on, the preparation's drag off (as while measuring) and the top wall
// sheared at I H.
System sheared_packing(const RunParameters& p) {
  Simulation simulation(p);
  while (simulation.progress().phase == Phase::preparing) simulation.advance(1);
  System system = run::read_packing(simulation.prepared_packing()).system;
  apply_wall_control(system, p);
  system.top.drag = 0;
  system.top.vx = p.point.inertial_number * system.height();
  place_wall_grains(system);
  return system;
}

TEST(WallFeedback, TheGainIsTheImpedanceOfTheColumnsUnderTheWall) {
  const System system = sheared_packing(feedback_run());
  double mass = 0;
  for (int i = 0; i < system.grains(); ++i) mass += system.bodies.mass[i];
  // ζ_w = (W/d) sqrt(k_n m̄)
  const double impedance =
      system.constants.width * std::sqrt(system.constants.kn * mass / system.grains());
  EXPECT_DOUBLE_EQ(system.top.feedback, impedance);
  // wall_feedback_time scales it
  RunParameters slower = feedback_run();
  slower.system.wall_feedback_time = 5;
  System scaled = system;
  apply_wall_control(scaled, slower);
  EXPECT_DOUBLE_EQ(scaled.top.feedback, 5 * impedance);
  System inertial = system;
  apply_wall_control(inertial, small_run());
  EXPECT_EQ(inertial.top.feedback, 0.0);
}

TEST(WallFeedback,
     EachStepMovesTheWallByDtTimesThePressureErrorOverTheGainAndKeepsNewtonsThirdLaw) {
  const RunParameters p = feedback_run();
  System system = sheared_packing(p);
  CellGrid grid;
  rebuild_pairs(system, grid);
  contact_forces<true>(system);
  wall_forces(system);
  const double load = system.constants.pressure * system.constants.width, dt = system.constants.dt;
  for (int step = 0; step < 2000; ++step) {
    const double y_before = system.top.y, f_before = system.top.force_y;
    const double wall_x = system.top.force_x + system.bottom.force_x;
    const double wall_y = system.top.force_y + system.bottom.force_y;
    double px = 0, py = 0;
    for (int i = 0; i < system.grains(); ++i) {
      px += system.bodies.mass[i] * system.bodies.vx[i];
      py += system.bodies.mass[i] * system.bodies.vy[i];
    }
    verlet_step<true>(system, grid);
    // ΔH = dt (F_y − P W)/ζ_w, F_y the grains' force on the wall at the step's start
    ASSERT_NEAR(system.top.y - y_before, dt * (f_before - load) / system.top.feedback,
                1e-12 * system.height())
        << "step " << step;
    // and the wall's velocity is that of the new forces
    ASSERT_EQ(system.top.vy, (system.top.force_y - load) / system.top.feedback);
    // The grains' momentum changes by the walls' reaction, dt/2 (F_n + F_n+1) (velocity Verlet).
    double qx = 0, qy = 0;
    for (int i = 0; i < system.grains(); ++i) {
      qx += system.bodies.mass[i] * system.bodies.vx[i];
      qy += system.bodies.mass[i] * system.bodies.vy[i];
    }
    const double scale = 1e-9 * (load * dt + std::abs(px) + std::abs(py));
    ASSERT_NEAR(qx - px, -0.5 * dt * (wall_x + system.top.force_x + system.bottom.force_x), scale)
        << "step " << step;
    ASSERT_NEAR(qy - py, -0.5 * dt * (wall_y + system.top.force_y + system.bottom.force_y), scale)
        << "step " << step;
  }
}

// 40 grains at S 100, I 0.1: 1 strain of transient, 3 measured (about 11000 steps).
RunParameters steady_feedback_run() {
  RunParameters p = feedback_run();
  p.convergence.transient_strain = 1;
  p.convergence.max_strain = 4;
  p.convergence.rel_tol = 0;
  p.measure.gamma_pdf = false;
  return p;
}

TEST(WallFeedback, TheMeanWallPressureIsPAndBothWallsCarryTheSameShearStress) {
  const RunResults r = results_of(steady_feedback_run());
  ASSERT_EQ(r.status, RunStatus::unconverged) << r.message;
  // ⟨P_wall⟩/P − 1 = ζ_w ⟨dH/dt⟩/(P W): the gap's drift over the window, in units of the wall's
  // pressure error it costs.
  EXPECT_NEAR(r.wall_pressure_ratio, 1.0, 0.01);
  EXPECT_NEAR(r.mu_top.mean, r.mu_bot.mean, 3 * std::hypot(r.mu_top.error, r.mu_bot.error) + 1e-3);
  EXPECT_LT(std::abs(r.energy_balance_residual), 0.01);
  EXPECT_GT(r.dH, 0.0);
}

TEST(WallFeedback, RunsAreDeterministicAndDifferFromTheInertialWall) {
  const RunResults a = results_of(feedback_run()), b = results_of(feedback_run());
  expect_identical(a, b);
  const RunResults inertial = results_of(small_run());
  // The same packing (prepared under the inertial wall in both), another shear.
  EXPECT_EQ(a.preparation_steps, inertial.preparation_steps);
  EXPECT_NE(a.H.mean, inertial.H.mean);
}

TEST(WallFeedback, ACheckpointResumesBitIdenticalInEveryPhase) {
  Simulation reference(feedback_run());
  run_to_end(reference);
  const std::vector<std::byte> final_state = reference.checkpoint();
  std::uint64_t transient = 0, measuring = 0;
  for (Simulation probe(feedback_run()); !probe.done();) {
    const Progress progress = probe.advance(1);
    if (progress.phase == Phase::transient && transient == 0) transient = progress.steps;
    if (progress.phase == Phase::measuring && measuring == 0) measuring = progress.steps;
  }
  ASSERT_GT(transient, 0u);
  ASSERT_GT(measuring, transient);
  for (std::uint64_t stop :
       {transient / 2, transient + 7, (transient + measuring) / 2, measuring + 123}) {
    Simulation first(feedback_run());
    first.advance(stop);
    const std::vector<std::byte> blob = first.checkpoint();
    Simulation restored = Simulation::restore(blob);
    EXPECT_EQ(restored.checkpoint(), blob) << "stop " << stop;
    run_to_end(restored);
    EXPECT_EQ(restored.checkpoint(), final_state) << "stop " << stop;
    expect_identical(restored.results(), reference.results());
  }
}

TEST(WallFeedback, AWarmStartTakesItsOwnWallControl) {
  // From an inertial run's end state, a feedback run: the same as it would be from a
  // feedback source (the wall's state is its position, not its mass).
  Simulation source(small_run());
  run_to_end(source);
  RunParameters next = feedback_run();
  next.point.inertial_number = 0.05;
  Simulation warm = Simulation::warm_start(next, source.checkpoint());
  run_to_end(warm);
  EXPECT_NEAR(warm.results().wall_pressure_ratio, 1.0, 0.1);
}

TEST(WallFeedback, TheDefaultLeavesTheIdentityAsItWasAndTheFeedbackWallEntersIt) {
  const RunParameters ours = small_run();
  EXPECT_EQ(canonical_text(ours).find("wall_control"), std::string::npos);
  const std::string text = canonical_text(feedback_run());
  EXPECT_NE(text.find("wall_control=1;"), std::string::npos) << text;
  EXPECT_NE(run_identity(feedback_run()), run_identity(ours));
  // Not a preparation field: both walls shear the same packing.
  EXPECT_EQ(preparation_text(feedback_run()), preparation_text(ours));
}

TEST(WallFeedback, TheGainIsRefusedWithOurWallAndWhereItWouldOvershoot) {
  RunParameters p = small_run();
  p.system.wall_feedback_time = 2;
  try {
    validate(p);
    ADD_FAILURE() << "wall_feedback_time with the inertial wall accepted";
  } catch (const ParameterError& error) {
    EXPECT_EQ(error.field(), "wall_feedback_time");
    EXPECT_EQ(error.rule(), "applies to wall_control pressure_feedback only (leave it at 1)");
  }
  p.system.wall_control = kPressureFeedbackWall;
  EXPECT_NO_THROW(validate(p));
  // dt sqrt(k_n/m) ≈ 0.037 here: 3 × that is the shortest
  p.system.wall_feedback_time = 0.1;
  try {
    validate(p);
    ADD_FAILURE() << "an overshooting gain accepted";
  } catch (const ParameterError& error) {
    EXPECT_EQ(error.field(), "wall_feedback_time");
    EXPECT_EQ(error.rule().rfind("must be >= 3 dt sqrt(k_n/m) = 0.1", 0), 0u) << error.rule();
  }
  // Left at its default it leaves the identity as it was; set, it enters it.
  EXPECT_EQ(canonical_text(feedback_run()).find("wall_feedback_time"), std::string::npos);
  p.system.wall_feedback_time = 5;
  EXPECT_NE(canonical_text(p).find("wall_feedback_time=5;"), std::string::npos);
}

TEST(WallFeedback, AValueThatNamesNoWallIsRefusedWithFieldValueAndRule) {
  RunParameters p = small_run();
  p.system.wall_control = 2;
  try {
    validate(p);
    ADD_FAILURE() << "wall_control 2 accepted";
  } catch (const ParameterError& error) {
    EXPECT_EQ(error.field(), "wall_control");
    EXPECT_EQ(error.value(), "2");
    EXPECT_EQ(error.rule(), "must be in [0, 1] (0 inertial, 1 pressure_feedback)");
  }
}

}  // namespace
}  // namespace granular::engine
