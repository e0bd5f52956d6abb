// Two-body collisions: the restitution and contact time every pair actually gets.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/dynamics/verlet_step.hpp"
#include "tests/engine/dem_fixture.hpp"

namespace granular::engine {
namespace {

using testing::GrainSpec;
using testing::LawSpec;

struct Collision {
  double restitution;   // −(relative normal velocity after)/(before)
  double contact_time;  // time with overlap > 0, end points interpolated
  double min_normal_force;
  double reduced_mass;
  double dt;
};

// Grain 0 moves at speed v towards body 1 (a free grain or, if wall, a glued wall grain) along x.
Collision collide(double radius_a, double radius_b, bool wall, const LawSpec& law, double gap = 0.02) {
  const double speed = 0.1;
  std::vector<GrainSpec> free{{5.0, 5.0, radius_a, speed, 0.0}};
  std::vector<GrainSpec> walls;
  GrainSpec other{5.0 + radius_a + radius_b + gap, 5.0, radius_b};
  (wall ? walls : free).push_back(other);
  System s = testing::make_system(free, walls, 20.0, 10.0, law);
  CellGrid grid;
  testing::prime<false>(s, grid);

  auto separation = [&] {
    return std::abs(s.bodies.x[1] - s.bodies.x[0]) - radius_a - radius_b;  // < 0 while touching
  };
  double min_force = 1e300;
  bool touched = false;
  double start = 0, end = 0, previous = separation(), previous_time = 0;
  for (int step = 0; step < 1000000; ++step) {
    verlet_step<false>(s, grid, [&](const ContactRecord& r) { min_force = std::min(min_force, r.fn); });
    const double now = separation();
    // Linear interpolation of the crossing of separation 0 within the step.
    if (!touched && now < 0) {
      touched = true;
      start = previous_time + s.constants.dt * previous / (previous - now);
    } else if (touched && now >= 0) {
      end = previous_time + s.constants.dt * previous / (previous - now);
      break;
    }
    previous = now;
    previous_time = s.time;
  }
  const double after = s.bodies.vx[1] - s.bodies.vx[0];
  const double m_r = contact::reduced_mass(s.bodies.inverse_mass[0], s.bodies.inverse_mass[1]);
  return {after / speed, end - start, min_force, m_r, s.constants.dt};
}

double formula_contact_time(double m_r, const LawSpec& law) {
  const double zeta = contact::damping_ratio(law.restitution);
  return contact::contact_time(m_r, law.kn, contact::normal_damping(m_r, law.kn, zeta));
}

struct PairCase {
  const char* name;
  double radius_a, radius_b;
  bool wall;
};
const PairCase kPairs[] = {
    {"smallest", 0.4, 0.4, false}, {"mean", 0.5, 0.5, false},   {"largest", 0.6, 0.6, false},
    {"unequal", 0.4, 0.6, false},  {"wall grain", 0.5, 0.5, true}, {"small on wall", 0.4, 0.6, true},
};

TEST(ContactLaw, RestitutionIsTheSameForEveryPair) {
  // Resolved in time (500 steps per lightest contact) every pair rebounds with the e asked for.
  for (double e : {0.5, 0.9}) {
    LawSpec law;
    law.restitution = e;
    law.dt_fraction = 0.002;
    for (const PairCase& pair : kPairs) {
      const Collision c = collide(pair.radius_a, pair.radius_b, pair.wall, law);
      EXPECT_NEAR(c.restitution / e, 1.0, 0.005) << pair.name << " e=" << e;
    }
  }
}

TEST(ContactLaw, RestitutionAtTheRunTimeStepIsWithinOnePercentOverContactPhases) {
  // At dt = t_c/50 a single collision's e depends on where in a step the contact begins (the
  // dashpot force jumps to γ v₀ at first touch): ±1.5 % for e = 0.5. Averaged over the phase of
  // the first touch what remains is the O(dt) lag of the dashpot, which sees the half-step
  // velocity: e comes out 0.55 % low at dt_fraction 0.02 (measured here, within 1 %).
  LawSpec law;
  const int phases = 20;
  for (const PairCase& pair : kPairs) {
    double sum = 0, worst = 0;
    for (int k = 0; k < phases; ++k) {
      const double dt = collide(pair.radius_a, pair.radius_b, pair.wall, law).dt;
      const double e = collide(pair.radius_a, pair.radius_b, pair.wall, law, 0.02 + 0.1 * dt * k / phases).restitution;
      sum += e;
      worst = std::max(worst, std::abs(e / law.restitution - 1));
    }
    EXPECT_NEAR(sum / phases / law.restitution, 1.0, 0.01) << pair.name;
    EXPECT_LT(sum / phases / law.restitution, 1.0) << pair.name;  // the lag only damps more
    EXPECT_LT(worst, 0.025) << pair.name;
  }
}

TEST(ContactLaw, ElasticContactConservesTheRelativeSpeed) {
  LawSpec law;
  law.restitution = 1.0;
  const Collision c = collide(0.5, 0.5, false, law);
  EXPECT_NEAR(c.restitution, 1.0, 1e-3);
}

TEST(ContactLaw, ContactTimeMatchesTheFormula) {
  // The clip ends the contact slightly before t_c = π/sqrt(k/m_r − (γ/2m_r)²): by the time the
  // clipped force reaches zero, the remaining overlap is crossed at the rebound speed. For
  // e = 0.5 that is 0.5 % early (clipped_restitution's θ), well inside the 1 % asked here.
  LawSpec law;
  law.dt_fraction = 0.002;
  for (const PairCase& pair : kPairs) {
    const Collision c = collide(pair.radius_a, pair.radius_b, pair.wall, law);
    EXPECT_NEAR(c.contact_time / formula_contact_time(c.reduced_mass, law), 1.0, 0.01) << pair.name;
  }
  law.restitution = 0.95;  // nearly no clip: the formula holds to the time resolution
  for (const PairCase& pair : kPairs) {
    const Collision c = collide(pair.radius_a, pair.radius_b, pair.wall, law);
    EXPECT_NEAR(c.contact_time / formula_contact_time(c.reduced_mass, law), 1.0, 0.002) << pair.name;
  }
}

TEST(ContactLaw, NormalForceNeverPulls) {
  LawSpec law;
  law.restitution = 0.2;  // strong damping: the unclipped force would pull at the end
  const Collision c = collide(0.5, 0.5, false, law);
  EXPECT_GE(c.min_normal_force, 0.0);
}

TEST(ContactLaw, TimeStepIsTheFractionOfTheLightestPairsContactTime) {
  LawSpec law;
  const Collision c = collide(0.4, 0.4, false, law);
  EXPECT_NEAR(c.dt, law.dt_fraction * formula_contact_time(c.reduced_mass, law), 1e-15);
}

TEST(ContactLaw, ClippedRestitutionInvertsTheDampingRatio) {
  for (double e : {0.14, 0.3, 0.5, 0.8, 0.999}) {
    EXPECT_NEAR(contact::clipped_restitution(contact::damping_ratio(e)), e, 1e-12);
  }
  // Without the clip, ζ(e) = −ln e / sqrt(π² + ln² e); the clip needs more damping for the same e.
  const double unclipped = -std::log(0.5) / std::sqrt(M_PI * M_PI + std::log(0.5) * std::log(0.5));
  EXPECT_GT(contact::damping_ratio(0.5), unclipped);
}

}  // namespace
}  // namespace granular::engine
