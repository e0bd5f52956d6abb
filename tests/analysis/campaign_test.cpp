// A whole synthetic campaign through analyse_campaign: runs generated from the paper's laws with
// known parameters and noise, over S × I × μp; every fit and crossover line comes back with the
// parameters it was made from.
#include <gtest/gtest.h>

#include "analysis/campaign_analysis.hpp"
#include "tests/analysis/synthetic_runs.hpp"

namespace granular::analysis {
namespace {

using testing::logspace;

const std::vector<double> kS = {20, 100, 500, 2000, 10000};

struct Rheology {
  double mu_p, a, alpha;
  double mu_c(double S) const { return (mu_p == 0 ? 0.1 : 0.28) * (1 + 0.5 / std::sqrt(S)); }
};
const Rheology kFrictionless{0.0, 0.5, 0.5};
const Rheology kFrictional{0.4, 0.8, 1.0};

// δZ = −2·S^−1/2 + 1.5·I^0.3: crossing I* = (2/1.5)^{1/0.3}·S^{−1/(2·0.3)}.
double dZ_of(double S, double I) { return -2 / std::sqrt(S) + 1.5 * std::pow(I, 0.3); }
double isostatic_I(double S) { return std::pow(2 / 1.5, 1 / 0.3) * std::pow(S, -1 / 0.6); }

// The count the fits use (counting_rules.hpp) follows dZ_of; the two others the same law shifted
// by known offsets, +0.05 and −1/√S in the order of kCountingRules (a count's δZ0 differs, its
// exponent in I does not).
double count_shift(std::size_t rule, double S) {
  if (rule == kFitCount) return 0;
  const bool first_other = rule == (kFitCount == 0 ? 1 : 0);
  return first_other ? 0.05 : -1 / std::sqrt(S);
}

std::vector<RunPoint> synthetic_campaign(std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::mt19937_64 count_noise(12);
  std::vector<RunPoint> runs;
  for (const Rheology& law : {kFrictionless, kFrictional}) {
    for (double S : kS) {
      for (double I : logspace(1e-7, 1e-1, 13)) {
        RunPoint r;
        r.S = S;
        r.I = I;
        r.mu_p = law.mu_p;
        r.status = "converged";
        const double mu = law.mu_c(S) + law.a * std::pow(I, law.alpha);
        r.mu = {mu + 0.005 * mu * unit(rng), 0.005 * mu};
        const double phi = 0.84 + 0.5 / S - 0.3 * std::pow(I, 0.6);
        r.phi = {phi + 2e-4 * unit(rng), 2e-4};
        // The fit count draws from rng, the others from their own stream, so that the other
        // statistics keep their realization whichever count the fits use.
        for (std::size_t rule = 0; rule < kCountingRules.size(); ++rule) {
          const double noise = 0.002 * (rule == kFitCount ? unit(rng) : unit(count_noise));
          r.*kCountingRules[rule].value = {dZ_of(S, I) + count_shift(rule, S) + noise, 0.002};
        }
        const double dEk = 0.8 * I;  // δE_k ~ P d² I
        r.dEk = {dEk * (1 + 0.03 * unit(rng)), 0.03 * dEk};
        r.Ep = {0.5 / S, 0.01 / S};
        r.dEp = 0.3 / S;                   // δE_k = δE_p at I* = 0.375/S
        r.dEg = 0.1 * std::sqrt(I);  // δE_p = δE_g at I* = (3/S)²
        r.dGamma = std::pow(I / 2e-3, -0.5);  // tails vanish at I = 2e-3 for every S
        if (S == 100 && law.mu_p == 0) {
          r.gamma_pdf.edges = logspace(1e-3, 1e3, 31);
          const GammaPdfParameters shape{0.4, 0.05 + 10 * I, 0.5, 3.0, 1.5};
          for (std::size_t k = 0; k + 1 < r.gamma_pdf.edges.size(); ++k) {
            const double x = 0.5 * std::log(r.gamma_pdf.edges[k] * r.gamma_pdf.edges[k + 1]);
            r.gamma_pdf.density.push_back(gamma_pdf_model(shape, x) * std::exp(0.03 * unit(rng)));
          }
        } else if (law.mu_p == 0) {
          // Γ̇⁻² tails of weight w = 3W_G/(1 − 3W_G)·(2·10⁻³/I), W_G = erfc(3/√2): beyond 3σ they
          // weigh twice a Gaussian's at I = 2·10⁻³, for every S.
          const double W_G = std::erfc(3 / std::sqrt(2.0));
          const double w = std::min(0.5, 3 * W_G / (1 - 3 * W_G) * 2e-3 / I);
          r.gamma_pdf = testing::gaussian_with_tails<engine::GammaHistogram>(0.5, w, 0.5, 0.03, rng);
        }
        runs.push_back(r);
      }
    }
  }
  // Runs that must not enter: an unstable one with garbage, a still-running one.
  RunPoint unstable;
  unstable.S = 100;
  unstable.I = 1e-3;
  unstable.status = "unstable";
  unstable.mu = {50.0, 0.001};
  runs.push_back(unstable);
  RunPoint running = unstable;
  running.status = "running";
  runs.push_back(running);
  return runs;
}

class AnalysisCampaign : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::mt19937_64 rng(2017);
    analysis_ = new CampaignAnalysis(analyse_campaign(synthetic_campaign(rng)));
  }
  static void TearDownTestSuite() { delete analysis_; }
  static const MuPAnalysis& of(double mu_p) {
    for (const MuPAnalysis& a : analysis_->by_mu_p) {
      if (a.mu_p == mu_p) return a;
    }
    throw std::runtime_error("no mu_p");
  }
  static CampaignAnalysis* analysis_;
};
CampaignAnalysis* AnalysisCampaign::analysis_ = nullptr;

#define EXPECT_WITHIN_3_ERRORS(parameter, truth)                   \
  do {                                                              \
    EXPECT_NEAR((parameter).value, (truth), 3 * (parameter).error); \
    EXPECT_GT((parameter).error, 0);                                \
  } while (false)

TEST_F(AnalysisCampaign, GroupsByMuPAndSkipsUnfinishedRuns) {
  ASSERT_EQ(analysis_->by_mu_p.size(), 2u);
  EXPECT_EQ(analysis_->n_skipped, 2);
  EXPECT_EQ(of(0.0).n_usable, 65);
  EXPECT_EQ(of(0.4).n_usable, 65);
  EXPECT_EQ(of(0.0).S_values, kS);
}

TEST_F(AnalysisCampaign, CollapseGivesMuCOfSAndAlphaOfMuP) {
  for (const Rheology& law : {kFrictionless, kFrictional}) {
    const MuCollapseFit& fit = of(law.mu_p).mu_collapse;
    ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
    EXPECT_EQ(fit.fit.n_points, 65);
    ASSERT_EQ(fit.S, kS);
    for (std::size_t k = 0; k < kS.size(); ++k) EXPECT_WITHIN_3_ERRORS(fit.mu_c[k], law.mu_c(kS[k]));
    EXPECT_WITHIN_3_ERRORS(fit.a, law.a);
    EXPECT_WITHIN_3_ERRORS(fit.alpha, law.alpha);  // Fig. 1c: α(μp)
  }
}

TEST_F(AnalysisCampaign, PerSFitsGiveMuCOfS) {
  for (const Rheology& law : {kFrictionless, kFrictional}) {
    const auto& per_S = of(law.mu_p).mu_per_S;
    ASSERT_EQ(per_S.size(), kS.size());
    for (const auto& at : per_S) {
      ASSERT_FALSE(at.fit.fit.insufficient_data) << at.fit.fit.reason;
      EXPECT_EQ(at.n_runs, 13);
      EXPECT_WITHIN_3_ERRORS(at.fit.mu_c, law.mu_c(at.S));
      EXPECT_WITHIN_3_ERRORS(at.fit.alpha, law.alpha);
    }
    // μc(S) gently decreases with S and saturates (Fig. 1b), as built in.
    EXPECT_GT(per_S.front().fit.mu_c.value, per_S.back().fit.mu_c.value);
  }
  // The one-μc global fit sees μc(S) vary by 10 % at S = 20: a worse model than the collapse.
  EXPECT_GT(of(0.0).mu_global.fit.chi2_per_dof, of(0.0).mu_collapse.fit.chi2_per_dof);
}

TEST_F(AnalysisCampaign, PackingFractionPerS) {
  for (const auto& at : of(0.0).phi_per_S) {
    ASSERT_FALSE(at.fit.fit.insufficient_data) << at.fit.fit.reason;
    EXPECT_WITHIN_3_ERRORS(at.fit.phi_c, 0.84 + 0.5 / at.S);
    EXPECT_WITHIN_3_ERRORS(at.fit.b, 0.3);
    EXPECT_WITHIN_3_ERRORS(at.fit.beta, 0.6);
  }
}

TEST_F(AnalysisCampaign, KineticEnergyIsLinearInI) {
  const PowerLawFit& fit = of(0.0).dEk_vs_I;
  ASSERT_FALSE(fit.fit.insufficient_data) << fit.fit.reason;
  EXPECT_WITHIN_3_ERRORS(fit.exponent, 1.0);
  EXPECT_WITHIN_3_ERRORS(fit.prefactor, 0.8);
}

TEST_F(AnalysisCampaign, DistanceToIsostaticityAndInverseSquareRootLaw) {
  const MuPAnalysis& a = of(0.0);
  for (const auto& at : a.dZ_per_S) {
    ASSERT_FALSE(at.fit.fit.insufficient_data) << at.fit.fit.reason;
    EXPECT_WITHIN_3_ERRORS(at.fit.dZ0, -2 / std::sqrt(at.S));
    EXPECT_WITHIN_3_ERRORS(at.fit.gamma, 0.3);
  }
  ASSERT_FALSE(a.minus_dZ0_vs_S.fit.insufficient_data) << a.minus_dZ0_vs_S.fit.reason;
  EXPECT_WITHIN_3_ERRORS(a.minus_dZ0_vs_S.exponent, -0.5);
  EXPECT_WITHIN_3_ERRORS(a.minus_dZ0_vs_S.prefactor, 2.0);
}

TEST_F(AnalysisCampaign, EachCountingRuleGetsItsOwnDeltaZ0) {
  const MuPAnalysis& a = of(0.0);
  ASSERT_EQ(a.dZ_by_count.size(), kCountingRules.size());
  for (std::size_t rule = 0; rule < kCountingRules.size(); ++rule) {
    const DeltaZByCount& count = a.dZ_by_count[rule];
    SCOPED_TRACE(count.count);
    EXPECT_EQ(count.count, kCountingRules[rule].key);
    ASSERT_EQ(count.per_S.size(), kS.size());
    for (std::size_t k = 0; k < kS.size(); ++k) {
      const double S = kS[k];
      ASSERT_FALSE(count.per_S[k].fit.fit.insufficient_data) << count.per_S[k].fit.fit.reason;
      EXPECT_WITHIN_3_ERRORS(count.per_S[k].fit.dZ0, -2 / std::sqrt(S) + count_shift(rule, S));
      EXPECT_WITHIN_3_ERRORS(count.per_S[k].fit.gamma, 0.3);
    }
  }
  // The fits of Fig. 4 are the chosen count's; for the count shifted by −1/√S, −δZ0 = 3·S^−1/2.
  EXPECT_EQ(a.dZ_per_S.size(), a.dZ_by_count[kFitCount].per_S.size());
  EXPECT_EQ(a.minus_dZ0_vs_S.exponent.value, a.dZ_by_count[kFitCount].minus_dZ0_vs_S.exponent.value);
  const DeltaZByCount& shifted = a.dZ_by_count[kFitCount == 2 ? 1 : 2];  // the second other
  EXPECT_WITHIN_3_ERRORS(shifted.minus_dZ0_vs_S.exponent, -0.5);
  EXPECT_WITHIN_3_ERRORS(shifted.minus_dZ0_vs_S.prefactor, 3.0);
}

TEST_F(AnalysisCampaign, GammaPdfFittedPerRunWithHistogram) {
  std::vector<RunGammaPdfFit> fits;  // the runs at S = 100 carry the appendix's form
  for (const RunGammaPdfFit& run : of(0.0).gamma_pdf) {
    if (run.S == 100) fits.push_back(run);
  }
  ASSERT_EQ(fits.size(), 13u);
  for (const RunGammaPdfFit& run : fits) {
    EXPECT_EQ(run.S, 100);
    ASSERT_FALSE(run.fit.fit.insufficient_data) << run.fit.fit.reason;
    EXPECT_NEAR(run.fit.B.value, 0.05 + 10 * run.I, 3 * run.fit.B.error + 1e-3) << "I = " << run.I;
  }
  EXPECT_TRUE(of(0.4).gamma_pdf.empty());
}

// The points where the line crosses one S (the contour also passes between S values).
std::vector<CrossingPoint> along_I(const CrossoverLine& line) {
  std::vector<CrossingPoint> out;
  for (const CrossingPoint& p : line.points) {
    if (!p.along_S) out.push_back(p);
  }
  return out;
}

TEST_F(AnalysisCampaign, IsostaticLine) {
  const CrossoverLine& line = of(0.0).crossovers.isostatic;
  EXPECT_EQ(line.shape, "function of S");
  ASSERT_EQ(along_I(line).size(), kS.size());
  for (const CrossingPoint& p : along_I(line)) {
    // Interpolating the curved δZ(ln I) between runs half a decade apart biases I* by a few %.
    EXPECT_NEAR(p.I, isostatic_I(p.S), 3 * p.I_error + 0.06 * isostatic_I(p.S)) << "S = " << p.S;
    EXPECT_FALSE(p.error_from_bracket);
  }
  ASSERT_FALSE(line.fit.fit.insufficient_data) << line.fit.fit.reason;
  EXPECT_NEAR(line.beta.value, 1 / 0.6, 3 * line.beta.error + 0.03);
}

TEST_F(AnalysisCampaign, EnergyLines) {
  const Crossovers& c = of(0.0).crossovers;
  ASSERT_EQ(along_I(c.kinetic_potential).size(), kS.size());
  for (const CrossingPoint& p : along_I(c.kinetic_potential)) {
    EXPECT_TRUE(p.error_from_bracket);
    EXPECT_NEAR(p.I, 0.375 / p.S, 3 * p.I_error);
  }
  EXPECT_WITHIN_3_ERRORS(c.kinetic_potential.beta, 1.0);

  // δE_p = δE_g at I* = (3/S)², which for S = 10⁴ is below the grid.
  ASSERT_EQ(along_I(c.potential_geometric).size(), kS.size() - 1);
  ASSERT_EQ(c.potential_geometric.missing.size(), 1u);
  EXPECT_EQ(c.potential_geometric.missing[0].S, 10000);
  EXPECT_WITHIN_3_ERRORS(c.potential_geometric.beta, 2.0);
  EXPECT_WITHIN_3_ERRORS(c.potential_geometric.fit.prefactor, 9.0);
}

TEST_F(AnalysisCampaign, GammaTailsLineIsIndependentOfS) {
  const CrossoverLine& line = of(0.0).crossovers.gamma_tails;
  int checked = 0;
  for (const CrossingPoint& p : along_I(line)) {
    if (p.S == 100) continue;  // its histograms follow the appendix's form, not a tail weight
    EXPECT_NEAR(p.I, 2e-3, 3 * p.I_error + 0.1 * 2e-3) << "S = " << p.S;
    EXPECT_FALSE(p.error_from_bracket);
    ++checked;
  }
  EXPECT_EQ(checked, int(kS.size()) - 1);
  // μp = 0.4 has no histogram: no tails line, and the reason says so.
  EXPECT_TRUE(of(0.4).crossovers.gamma_tails.points.empty());
  EXPECT_FALSE(of(0.4).crossovers.gamma_tails.not_found_reason.empty());
}

TEST_F(AnalysisCampaign, MuDoublingLine) {
  // μc + a I^α = 2μc  ⇒  I* = (μc/a)^{1/α}: about 0.05 for frictionless grains, inside the grid.
  const CrossoverLine& line = of(0.0).crossovers.mu_doubling;
  ASSERT_EQ(line.points.size(), kS.size()) << (line.missing.empty() ? "" : line.missing[0].reason);
  for (const CrossingPoint& p : line.points) {
    const double truth = std::pow(kFrictionless.mu_c(p.S) / kFrictionless.a, 1 / kFrictionless.alpha);
    // Interpolation bias of a few % on a √I curve between runs half a decade apart.
    EXPECT_NEAR(p.I, truth, 3 * p.I_error + 0.03 * truth) << "S = " << p.S;
    EXPECT_FALSE(p.error_from_bracket);
  }
  EXPECT_FALSE(line.fit.fit.insufficient_data) << line.fit.fit.reason;

  // Frictional: I* = μc/a ≈ 0.39, beyond the largest I = 0.1: no crossing, and no line.
  const CrossoverLine& frictional = of(0.4).crossovers.mu_doubling;
  EXPECT_TRUE(frictional.points.empty());
  ASSERT_EQ(frictional.missing.size(), kS.size());
  EXPECT_NE(frictional.missing[0].reason.find("below zero at every run"), std::string::npos);
  EXPECT_TRUE(frictional.fit.fit.insufficient_data);
}

}  // namespace
}  // namespace granular::analysis
