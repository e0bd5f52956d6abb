#pragma once
// Small, fast runs of the whole simulation for the behaviour tests.
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>

#include "engine/schema/statistic_fields.hpp"
#include "engine/simulation.hpp"

namespace granular::engine::testing {

// 40 grains, H = 6, soft (S = 100) and fast (I = 0.1): a few thousand steps in all.
inline RunParameters small_run(double friction = 0.4) {
  RunParameters p;
  p.point.stiffness = 100;
  p.point.inertial_number = 0.1;
  p.point.friction = friction;
  p.system.grains = 40;
  p.system.height = 6;
  p.system.bulk_margin = 1.5;
  p.convergence.transient_strain = 0.1;
  // A fixed transient: these cells are too small and short for the steady-state tests (a window
  // of 5 samples); steady_state_test.cpp and simulation_test.cpp test those.
  p.convergence.max_transient_strain = 0;
  p.convergence.min_strain = 0.1;
  p.convergence.max_strain = 0.3;
  p.convergence.rel_tol = 0.01;
  p.measure.sample_strain = 0.02;
  return p;
}

// The small cell at S 100, I 0.1, where δZ_bulk is far from zero, held to an unreachable
// rel_tol: it runs to max_strain 4 unless a sign_stop ends it (sampled every 0.005, enough
// independent samples of δZ_bulk within a strain).
inline RunParameters sign_stop_scene() {
  RunParameters p = small_run();
  p.convergence.transient_strain = 0.2;
  p.convergence.min_strain = 0.5;
  p.convergence.max_strain = 4.0;
  p.convergence.rel_tol = 1e-4;
  p.measure.sample_strain = 0.005;
  p.measure.gamma_pdf = false;
  return p;
}

inline void run_to_end(Simulation& simulation) {
  while (!simulation.done()) simulation.advance(1000);
}

// The results of a whole run, for tests that need nothing else of the simulation.
inline RunResults results_of(const RunParameters& parameters) {
  Simulation simulation(parameters);
  run_to_end(simulation);
  return simulation.results();
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every number of two results, compared bit for bit (NaN equals NaN of the same bits).
inline void expect_identical(const RunResults& a, const RunResults& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_TRUE(same_bits(a.strain, b.strain));
  // Every statistic of the table, so a new one is compared without a line here.
  for (const auto& field : schema::statistic_fields()) {
    if (field.estimate) {
      EXPECT_TRUE(same_bits((a.*field.estimate).mean, (b.*field.estimate).mean)) << field.key;
      EXPECT_TRUE(same_bits((a.*field.estimate).error, (b.*field.estimate).error)) << field.key;
    } else {
      EXPECT_TRUE(same_bits(a.*field.scalar, b.*field.scalar)) << field.key;
    }
  }
  ASSERT_EQ(a.gamma_pdf.edges.size(), b.gamma_pdf.edges.size());
  for (std::size_t k = 0; k < a.gamma_pdf.edges.size(); ++k) EXPECT_TRUE(same_bits(a.gamma_pdf.edges[k], b.gamma_pdf.edges[k]));
  ASSERT_EQ(a.gamma_pdf.density.size(), b.gamma_pdf.density.size());
  for (std::size_t k = 0; k < a.gamma_pdf.density.size(); ++k)
    EXPECT_TRUE(same_bits(a.gamma_pdf.density[k], b.gamma_pdf.density[k]));
  ASSERT_EQ(a.series.size(), b.series.size());
  for (std::size_t k = 0; k < a.series.size(); ++k) {
    for (const auto& field : schema::sample_fields())
      EXPECT_TRUE(same_bits(a.series[k].*field.member, b.series[k].*field.member)) << field.key << " at " << k;
  }
}

}  // namespace granular::engine::testing
