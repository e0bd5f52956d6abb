#pragma once
// Small, fast runs of the whole simulation for the behaviour tests.
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>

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

inline void run_to_end(Simulation& simulation) {
  while (!simulation.done()) simulation.advance(1000);
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every number of two results, compared bit for bit (NaN equals NaN of the same bits).
inline void expect_identical(const RunResults& a, const RunResults& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_TRUE(same_bits(a.strain, b.strain));
  const Estimate RunResults::*estimates[] = {&RunResults::mu,  &RunResults::mu_top, &RunResults::mu_bot,
                                             &RunResults::mu_bulk, &RunResults::phi, &RunResults::I,
                                             &RunResults::Z,   &RunResults::Z_nr,   &RunResults::zeta,
                                             &RunResults::dZ,  &RunResults::dEk,    &RunResults::Ep,
                                             &RunResults::H,   &RunResults::I_lower, &RunResults::I_upper};
  for (auto member : estimates) {
    EXPECT_TRUE(same_bits((a.*member).mean, (b.*member).mean));
    EXPECT_TRUE(same_bits((a.*member).error, (b.*member).error));
  }
  for (auto member : {&RunResults::dEp, &RunResults::dEp_err, &RunResults::dH, &RunResults::dH_err, &RunResults::dEg,
                      &RunResults::dGamma, &RunResults::wall_pressure_ratio, &RunResults::energy_balance_residual,
                      &RunResults::measuring_start_strain, &RunResults::wall_imbalance,
                      &RunResults::wall_imbalance_err, &RunResults::overlap_max, &RunResults::overlap_mean})
    EXPECT_TRUE(same_bits(a.*member, b.*member));
  ASSERT_EQ(a.series.size(), b.series.size());
  for (std::size_t k = 0; k < a.series.size(); ++k) {
    EXPECT_TRUE(same_bits(a.series[k].mu, b.series[k].mu));
    EXPECT_TRUE(same_bits(a.series[k].H, b.series[k].H));
    EXPECT_TRUE(same_bits(a.series[k].Ep, b.series[k].Ep));
  }
}

}  // namespace granular::engine::testing
