// Where the grid cannot constrain a quantity the analysis says so — insufficient_data with a
// reason — and never returns NaN or crashes: one point, a single I, zero or NaN errors, no runs.
#include <gtest/gtest.h>

#include "analysis/campaign_analysis.hpp"
#include "tests/analysis/synthetic_runs.hpp"

namespace granular::analysis {
namespace {

using testing::logspace;

void expect_finite(const Parameter& p, const std::string& what) {
  EXPECT_TRUE(std::isfinite(p.value) && std::isfinite(p.error)) << what;
}
void expect_finite(const FitStatus& f, const std::string& what) {
  EXPECT_TRUE(std::isfinite(f.chi2) && std::isfinite(f.chi2_per_dof) && std::isfinite(f.error_scale)) << what;
  if (f.insufficient_data) {
    EXPECT_FALSE(f.reason.empty()) << what;
  }
}
void expect_flagged_line(const CrossoverLine& line) {
  EXPECT_TRUE(line.fit.fit.insufficient_data) << line.name;
  expect_finite(line.fit.fit, line.name);
  expect_finite(line.beta, line.name);
  for (const CrossingPoint& p : line.points) EXPECT_TRUE(std::isfinite(p.I) && std::isfinite(p.I_error)) << line.name;
}

// Every number of the analysis is finite, and every fit is flagged insufficient.
void expect_all_flagged(const MuPAnalysis& a) {
  EXPECT_TRUE(a.mu_global.fit.insufficient_data);
  EXPECT_TRUE(a.mu_collapse.fit.insufficient_data);
  EXPECT_TRUE(a.dEk_vs_I.fit.insufficient_data);
  EXPECT_TRUE(a.minus_dZ0_vs_S.fit.insufficient_data);
  for (const Parameter& p : {a.mu_global.mu_c, a.mu_global.a, a.mu_global.alpha, a.mu_collapse.a,
                             a.mu_collapse.alpha, a.dEk_vs_I.prefactor, a.dEk_vs_I.exponent,
                             a.minus_dZ0_vs_S.prefactor, a.minus_dZ0_vs_S.exponent}) {
    expect_finite(p, "global parameter");
  }
  for (const FitStatus* f : {&a.mu_global.fit, &a.mu_collapse.fit, &a.dEk_vs_I.fit, &a.minus_dZ0_vs_S.fit}) {
    expect_finite(*f, "global fit");
  }
  for (const auto& at : a.mu_per_S) {
    EXPECT_TRUE(at.fit.fit.insufficient_data);
    for (const Parameter& p : {at.fit.mu_c, at.fit.a, at.fit.alpha}) expect_finite(p, "mu per S");
  }
  for (const auto& at : a.phi_per_S) {
    EXPECT_TRUE(at.fit.fit.insufficient_data);
    for (const Parameter& p : {at.fit.phi_c, at.fit.b, at.fit.beta}) expect_finite(p, "phi per S");
  }
  for (const auto& at : a.dZ_per_S) {
    EXPECT_TRUE(at.fit.fit.insufficient_data);
    for (const Parameter& p : {at.fit.dZ0, at.fit.c, at.fit.gamma}) expect_finite(p, "dZ per S");
  }
  for (const CrossoverLine* line : {&a.crossovers.isostatic, &a.crossovers.kinetic_potential,
                                    &a.crossovers.potential_geometric, &a.crossovers.gamma_tails,
                                    &a.crossovers.mu_doubling}) {
    expect_flagged_line(*line);
  }
}

RunPoint good_run(double S, double I) {
  RunPoint r;
  r.S = S;
  r.I = I;
  r.status = "converged";
  r.mu = {0.1 + 0.5 * std::sqrt(I), 1e-3};
  r.phi = {0.84 - 0.3 * std::pow(I, 0.6), 1e-4};
  r.*fit_count().value = {-0.1 + std::sqrt(I), 1e-3};  // the count the fits use
  r.dEk = {0.8 * I, 0.02 * I};
  r.Ep = {0.5 / S, 0.01 / S};
  r.dEp = 0.3 / S;
  r.dEg = 0.01;
  r.dGamma = std::pow(I / 2e-3, -0.5);
  return r;
}

TEST(AnalysisInsufficient, NoRunsGiveNoMuP) {
  const CampaignAnalysis a = analyse_campaign({});
  EXPECT_TRUE(a.by_mu_p.empty());
  EXPECT_EQ(a.n_runs, 0);
}

TEST(AnalysisInsufficient, OnlyUnstableRunsAreSkipped) {
  RunPoint r = good_run(100, 1e-3);
  r.status = "unstable";
  const CampaignAnalysis a = analyse_campaign({r, r});
  EXPECT_TRUE(a.by_mu_p.empty());
  EXPECT_EQ(a.n_skipped, 2);
}

TEST(AnalysisInsufficient, OnePointIsFlaggedEverywhere) {
  const CampaignAnalysis a = analyse_campaign({good_run(100, 1e-3)});
  ASSERT_EQ(a.by_mu_p.size(), 1u);
  expect_all_flagged(a.by_mu_p[0]);
  EXPECT_NE(a.by_mu_p[0].mu_global.fit.reason.find("need at least 4 points"), std::string::npos)
      << a.by_mu_p[0].mu_global.fit.reason;
}

TEST(AnalysisInsufficient, SingleIValueCannotGiveAnExponent) {
  // Many S, one I: no μ(I) shape, no crossing in I.
  std::vector<RunPoint> runs;
  for (double S : {10.0, 100.0, 1000.0, 1e4, 1e5}) {
    for (int repeat = 0; repeat < 2; ++repeat) runs.push_back(good_run(S, 1e-3));
  }
  const MuPAnalysis a = analyse_campaign(runs).by_mu_p.at(0);
  expect_all_flagged(a);
  EXPECT_NE(a.mu_global.fit.reason.find("distinct x"), std::string::npos) << a.mu_global.fit.reason;
  EXPECT_NE(a.dEk_vs_I.fit.reason.find("one x"), std::string::npos) << a.dEk_vs_I.fit.reason;
  for (const MissingCrossing& m : a.crossovers.isostatic.missing) EXPECT_FALSE(m.reason.empty());
}

TEST(AnalysisInsufficient, OneSValueGivesNoSLaws) {
  // A full I range at one S: μ(I) is fitted, but δZ0(S) and the crossover lines need an S range.
  std::vector<RunPoint> runs;
  for (double I : logspace(1e-5, 1e-1, 9)) runs.push_back(good_run(100, I));
  const MuPAnalysis a = analyse_campaign(runs).by_mu_p.at(0);
  EXPECT_FALSE(a.mu_global.fit.insufficient_data) << a.mu_global.fit.reason;
  EXPECT_FALSE(a.dZ_per_S.at(0).fit.fit.insufficient_data);
  EXPECT_TRUE(a.minus_dZ0_vs_S.fit.insufficient_data);
  EXPECT_EQ(a.crossovers.isostatic.points.size(), 1u);  // δZ = 0 at I = 0.01
  EXPECT_NEAR(a.crossovers.isostatic.points[0].I, 0.01, 3 * a.crossovers.isostatic.points[0].I_error);
  expect_flagged_line(a.crossovers.isostatic);
}

TEST(AnalysisInsufficient, ZeroErrorsAreNotWeights) {
  std::vector<RunPoint> runs;
  for (double I : logspace(1e-5, 1e-1, 9)) {
    RunPoint r = good_run(100, I);
    r.mu.error = 0;
    r.phi.error = 0;
    (r.*fit_count().value).error = 0;
    r.dEk.error = 0;
    runs.push_back(r);
  }
  const MuPAnalysis a = analyse_campaign(runs).by_mu_p.at(0);
  EXPECT_TRUE(a.mu_global.fit.insufficient_data);
  EXPECT_EQ(a.mu_global.fit.n_excluded, 9);
  EXPECT_NE(a.mu_global.fit.reason.find("usable error"), std::string::npos) << a.mu_global.fit.reason;
  EXPECT_TRUE(a.dEk_vs_I.fit.insufficient_data);
  EXPECT_TRUE(a.phi_per_S.at(0).fit.fit.insufficient_data);
  expect_finite(a.mu_global.mu_c, "mu_c");
  // The crossing still exists; with no errors its uncertainty is the bracket's resolution.
  ASSERT_EQ(a.crossovers.isostatic.points.size(), 1u);
  EXPECT_TRUE(a.crossovers.isostatic.points[0].error_from_bracket);
}

TEST(AnalysisInsufficient, NaNValuesAndErrorsAreLeftOut) {
  std::vector<RunPoint> runs;
  for (double I : logspace(1e-5, 1e-1, 9)) runs.push_back(good_run(100, I));
  const double nan = std::nan("");
  runs[2].mu = {nan, 1e-3};
  runs[4].mu = {0.2, nan};
  runs[6].I = nan;
  runs[7].mu.error = -1;
  const MuPAnalysis a = analyse_campaign(runs).by_mu_p.at(0);
  EXPECT_FALSE(a.mu_global.fit.insufficient_data) << a.mu_global.fit.reason;
  EXPECT_EQ(a.mu_global.fit.n_points, 5);
  // The run whose μ is NaN measured nothing: left out of every fit (simple_shear.hpp), the three
  // others only out of the fits their NaN or negative error spoils.
  EXPECT_EQ(a.n_excluded, 1);
  EXPECT_EQ(a.mu_global.fit.n_excluded, 3);
  EXPECT_NEAR(a.mu_global.alpha.value, 0.5, 3 * a.mu_global.alpha.error);

  // All NaN: flagged, finite.
  for (RunPoint& r : runs) r.mu = {nan, nan};
  const MuPAnalysis b = analyse_campaign(runs).by_mu_p.at(0);
  EXPECT_TRUE(b.mu_global.fit.insufficient_data);
  expect_finite(b.mu_global.mu_c, "mu_c");
  expect_finite(b.mu_global.fit, "mu fit");
}

TEST(AnalysisInsufficient, ThreeIValuesAreTooFewForThreeParameters) {
  // The demo grid: 3 I values per S. Per-S μ(I) needs 4 points; the collapse over 2 S has
  // 6 points for 4 parameters and is fitted.
  std::vector<RunPoint> runs;
  for (double S : {100.0, 1000.0}) {
    for (double I : logspace(1e-3, 1e-1, 3)) runs.push_back(good_run(S, I));
  }
  const MuPAnalysis a = analyse_campaign(runs).by_mu_p.at(0);
  for (const auto& at : a.mu_per_S) EXPECT_TRUE(at.fit.fit.insufficient_data);
  EXPECT_FALSE(a.mu_collapse.fit.insufficient_data) << a.mu_collapse.fit.reason;
  EXPECT_EQ(a.mu_collapse.fit.dof, 2);
  EXPECT_FALSE(a.mu_global.fit.insufficient_data) << a.mu_global.fit.reason;
}

}  // namespace
}  // namespace granular::analysis
