// The refinement's additions (issue 25): a new S where a line's log-log interpolation is poor
// (analysis/refinement_new_S.hpp), a warm start from the nearest finished run when the sweep
// asks for it, and each added run stopping on what its target needs (sched/refine_spec.hpp),
// on synthetic columns and campaigns (no physics, no store).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "analysis/refinement.hpp"
#include "analysis/refinement_new_S.hpp"
#include "analysis/refinement_proposal.hpp"

namespace granular::analysis {
namespace {

// A line that bends at S 100: I* ∝ S^−0.5 below, S^−1.5 above.
double bent_I_star(double S) {
  return S <= 100 ? 0.1 / std::sqrt(S) : 0.01 * std::pow(S / 100, -1.5);
}

std::vector<LineColumn> columns_of(const std::vector<double>& S, double ln_error,
                                   double (*I_star)(double)) {
  std::vector<LineColumn> columns;
  for (double s : S) columns.push_back({s, I_star(s), ln_error, true});
  return columns;
}

const IRange kS{10, 10000}, kI{1e-5, 0.3};

TEST(RefinementNewS, ABendAddsTheGeometricMeanBracketingTheInterpolatedCrossing) {
  const auto steps =
      new_S_steps(columns_of({30, 100, 1000}, 0.02, bent_I_star), 0.05, std::nullopt, kS, kI);
  ASSERT_EQ(steps.size(), 2u);  // both intervals of the bend
  const NewSStep& wide = steps[1];
  EXPECT_EQ(wide.S_low, 100);
  EXPECT_EQ(wide.S_high, 1000);
  EXPECT_EQ(wide.S_mid, 316);  // √(100·1000), 3 significant digits
  EXPECT_NEAR(wide.I_predicted, std::sqrt(bent_I_star(100) * bent_I_star(1000)), 1e-12);
  // The slope changes by 1 over (ln 100/30 + ln 10)/2: the chord's error ln 10²·|c|/8.
  const double c = 2.0 / (std::log(100.0 / 30) + std::log(10.0));
  EXPECT_NEAR(wide.predicted_error, c * std::pow(std::log(10.0), 2) / 8, 1e-9);
  ASSERT_EQ(wide.I_runs.size(), 2u);
  EXPECT_LT(wide.I_runs[0], wide.I_predicted);
  EXPECT_GT(wide.I_runs[1], wide.I_predicted);
  // The true I* at S_mid is inside the bracket the two runs make.
  EXPECT_LT(wide.I_runs[0], bent_I_star(316));
  EXPECT_GT(wide.I_runs[1], bent_I_star(316));
  EXPECT_NE(wide.reason.find("the line bends"), std::string::npos) << wide.reason;
  EXPECT_NE(wide.reason.find("> the precision 5 %"), std::string::npos) << wide.reason;
}

TEST(RefinementNewS, AStraightLineOrANoisyBendOrAWideOneWithinPrecisionAddsNothing) {
  auto straight = [](double S) { return 0.1 / std::sqrt(S); };
  EXPECT_TRUE(new_S_steps(columns_of({30, 100, 1000}, 0.02, +straight), 0.05, std::nullopt, kS, kI)
                  .empty());
  // The same bend measured to ±50 %: the slopes do not differ by twice their error.
  EXPECT_TRUE(new_S_steps(columns_of({30, 100, 1000}, 0.5, bent_I_star), 0.05, std::nullopt, kS, kI)
                  .empty());
  // A precision looser than the chord's error.
  EXPECT_TRUE(new_S_steps(columns_of({30, 100, 1000}, 0.02, bent_I_star), 0.5, std::nullopt, kS, kI)
                  .empty());
  // Two columns: no slope to compare with.
  EXPECT_TRUE(
      new_S_steps(columns_of({100, 1000}, 0.02, bent_I_star), 0.05, std::nullopt, kS, kI).empty());
}

TEST(RefinementNewS, AStraightLineMetToItsPrecisionRarelyAsksForAnS) {
  // Columns a decade apart, each I* off the line by its own error (σ = the precision, as a
  // column just met has): how often the noise alone reads as a bend worth an S.
  std::mt19937_64 random(5);
  std::normal_distribution<double> normal(0, 1);
  const double precision = 0.05;
  int intervals = 0, added = 0;
  for (int draw = 0; draw < 500; ++draw) {
    std::vector<LineColumn> columns;
    for (double S : {10.0, 100.0, 1000.0, 10000.0})
      columns.push_back({S, 0.1 / std::pow(S, 1.5) * std::exp(precision * normal(random)),
                         precision, true});
    intervals += 3;
    added += static_cast<int>(new_S_steps(columns, precision, std::nullopt, {1, 1e5}, kI).size());
  }
  EXPECT_LT(added, intervals / 100) << added << " of " << intervals;  // under 1 %
}

TEST(RefinementNewS, AGapWiderThanMaxSRatioAddsItsMidpoint) {
  auto straight = [](double S) { return 0.1 / std::sqrt(S); };
  const auto steps = new_S_steps(columns_of({20, 2000}, 0.02, +straight), 0.05, 4.0, kS, kI);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].S_mid, 200);
  EXPECT_EQ(steps[0].predicted_error, 0);
  EXPECT_NE(steps[0].reason.find("S ratio 100 > max_S_ratio 4"), std::string::npos)
      << steps[0].reason;
  EXPECT_TRUE(new_S_steps(columns_of({20, 2000}, 0.02, +straight), 0.05, 200.0, kS, kI).empty());
}

TEST(RefinementNewS, OnlyBetweenLocatedSettledColumnsAndWithinTheSBounds) {
  auto columns = columns_of({30, 100, 1000}, 0.02, bent_I_star);
  EXPECT_EQ(new_S_steps(columns, 0.05, std::nullopt, {10, 200}, kI).size(), 1u);  // 316 is out
  columns[2].settled = false;  // S 1000 still being narrowed
  EXPECT_EQ(new_S_steps(columns, 0.05, std::nullopt, kS, kI).size(), 0u);
  columns[2].settled = true;
  columns[1].I_star = std::nan("");  // no crossing located at S 100
  EXPECT_TRUE(new_S_steps(columns, 0.05, 2.0, kS, kI).empty());
  // Columns too close for a distinct S between them.
  EXPECT_TRUE(
      new_S_steps(columns_of({100, 100.5}, 0.02, bent_I_star), 0.05, 1.001, kS, kI).empty());
}

// A campaign of the isostatic line over a synthetic g = ln(I/I*(S)) with a small error.
struct Campaign {
  std::vector<GridSample> runs;
  double spent = 0;
  RunCost cost = [](double, double S, double I, std::uint64_t, double) {
    return 1e-5 * std::sqrt(S) / I;
  };
  void run(double S, double I) {
    runs.push_back({S, I, std::log(I / bent_I_star(S)), 0.01, 0});
    spent += cost(0, S, I, 0, 0);
  }
  CampaignAnalysis analysis() const {
    MuPAnalysis a;
    for (const auto& r : runs)
      if (std::find(a.S_values.begin(), a.S_values.end(), r.S) == a.S_values.end())
        a.S_values.push_back(r.S);
    std::sort(a.S_values.begin(), a.S_values.end());
    a.crossovers.isostatic.samples = runs;
    CampaignAnalysis c;
    c.by_mu_p.push_back(a);
    return c;
  }
  std::vector<ExistingPoint> existing() const {
    std::vector<ExistingPoint> points;
    for (std::size_t k = 0; k < runs.size(); ++k)
      points.push_back({0, runs[k].S, runs[k].I, "", "run" + std::to_string(k), true});
    return points;
  }
};

sched::RefineSpec line_spec(bool S_bounds) {
  sched::RefineSpec s;
  s.budget_core_hours = 100;
  s.targets = {{sched::RefineTarget::Kind::line, "isostatic", 0.05}};
  s.I_bounds = {1e-5, 0.3};
  if (S_bounds) s.S_bounds = {{10, 10000}};
  return s;
}

std::vector<Proposal> refine_all(Campaign& campaign, const sched::RefineSpec& s) {
  std::vector<Proposal> added;
  for (int round = 0; round < 60; ++round) {
    const auto decision = decide_refinement(s, campaign.analysis(), campaign.existing(),
                                            campaign.spent, campaign.cost);
    if (decision.runs.empty()) {
      EXPECT_TRUE(decision.all_met());
      return added;
    }
    for (const auto& p : decision.runs) {
      campaign.run(p.S, p.I);
      added.push_back(p);
    }
  }
  ADD_FAILURE() << "no end after 60 rounds";
  return added;
}

TEST(RefinementNewS, ACampaignAddsSWhereTheLineBendsAndLocatesItThereToo) {
  Campaign campaign;
  for (double S : {30.0, 100.0, 1000.0})
    for (double I : {0.1, 1e-4}) campaign.run(S, I);
  Campaign without = campaign;
  const auto added = refine_all(campaign, line_spec(true));
  std::vector<double> new_S;
  for (const auto& p : added)
    if (p.reason.rfind("new S", 0) == 0) new_S.push_back(p.S);
  ASSERT_FALSE(new_S.empty());
  EXPECT_NE(std::find(new_S.begin(), new_S.end(), 316.0), new_S.end());
  // Every S of the campaign located to the precision at the end (refine_all: all met).
  const auto last = decide_refinement(line_spec(true), campaign.analysis(), campaign.existing(),
                                      campaign.spent, campaign.cost);
  for (const auto& column : last.columns)
    EXPECT_NEAR(std::log(column.I_star / bent_I_star(column.S)), 0, 3 * column.now) << column.S;
  // Without bounds on S no S is added.
  for (const auto& p : refine_all(without, line_spec(false)))
    EXPECT_TRUE(p.S == 30 || p.S == 100 || p.S == 1000) << p.S;
}

TEST(RefinementNewS, ANewSWhoseRunsDoNotFitTheBudgetIsNotHalfAdded) {
  // Every column met; the new S's two runs together cost more than is left.
  Campaign campaign;
  for (double S : {30.0, 100.0, 1000.0}) {
    const double I = bent_I_star(S);
    for (double f : {0.98, 1.02}) campaign.run(S, I * f);
  }
  auto s = line_spec(true);
  const auto open =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(open.runs.size(), 4u);  // two new S, two runs each
  const double one_pair = open.runs[2].predicted_core_hours + open.runs[3].predicted_core_hours;
  s.budget_core_hours = one_pair * 0.99;
  const auto tight =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  for (const auto& p : tight.runs) EXPECT_NE(p.S, 316) << "half a pair admitted";
  EXPECT_TRUE(tight.budget_exhausted);
}

TEST(RefinementNewS, TwoLinesAskingForTheSameSAddItOnce) {
  Campaign campaign;
  for (double S : {30.0, 100.0, 1000.0}) {
    const double I = bent_I_star(S);
    for (double f : {0.98, 1.02}) campaign.run(S, I * f);
  }
  CampaignAnalysis analysis = campaign.analysis();
  analysis.by_mu_p[0].crossovers.gamma_tails.samples = campaign.runs;  // the same line twice
  auto s = line_spec(true);
  s.targets.push_back({sched::RefineTarget::Kind::line, "gamma_tails", 0.05});
  const auto decision = decide_refinement(s, analysis, campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(decision.runs.size(), 4u);  // S 54.8 and 316, two runs each, for the first target
  for (const auto& p : decision.runs) EXPECT_EQ(p.target, "isostatic");
}

TEST(RefinementWarmStart, FromTheFinishedUsedRunNearestInIOnlyWhenAsked) {
  const std::vector<ExistingPoint> existing = {
      {0.4, 100, 0.1, "", "high", true},          {0.4, 100, 0.01, "", "low", true},
      {0.4, 100, 0.02, "localized", "loc", true}, {0.4, 100, 0.015, "", "pending", false},
      {0.4, 200, 0.03, "", "other S", true},      {0, 100, 0.03, "", "other mu_p", true}};
  Proposal p{"isostatic", 0.4, 100, 0.03, 0.01, 0.1, 1, "bisect", 0};
  const Proposal cold = with_stopping_and_start(p, false, existing);
  EXPECT_TRUE(cold.warm_start_from.empty());
  EXPECT_EQ(cold.reason, "bisect; stops on mu, I, phi, Z, dZ, Ep, dEk");
  const Proposal warm = with_stopping_and_start(p, true, existing);
  EXPECT_EQ(warm.warm_start_from, "low");  // |ln(0.03/0.01)| < |ln(0.1/0.03)|
  EXPECT_EQ(warm.warm_start_I, 0.01);
  EXPECT_NE(warm.reason.find("; warm start from run low (I 0.01)"), std::string::npos);
  p.I = std::sqrt(0.1 * 0.01);  // equally near both: the higher I
  EXPECT_EQ(with_stopping_and_start(p, true, existing).warm_start_from, "high");
  p.S = 300;
  const Proposal nothing = with_stopping_and_start(p, true, existing);
  EXPECT_TRUE(nothing.warm_start_from.empty());
  EXPECT_NE(nothing.reason.find("cold start"), std::string::npos);
}

TEST(RefinementWarmStart, TheDecisionNamesItsSourceAndTheSameInputsTheSameSource) {
  Campaign campaign;
  for (double I : {0.3, 0.1}) campaign.run(100, I);  // above the line: extend down
  auto s = line_spec(false);
  s.warm_start = true;
  const auto first =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  const auto again =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(first.runs.size(), 1u);
  EXPECT_FALSE(first.runs[0].warm_start_from.empty());
  EXPECT_EQ(first.runs[0].warm_start_from, again.runs[0].warm_start_from);
  EXPECT_EQ(first.runs[0].reason, again.runs[0].reason);
  s.warm_start = false;
  EXPECT_TRUE(decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost)
                  .runs[0]
                  .warm_start_from.empty());
}

TEST(RefinementStopping, EveryTargetHasItsStatisticsAndTheRunIsPricedOnThem) {
  std::vector<std::string> targets(std::begin(sched::kRefineLines), std::end(sched::kRefineLines));
  targets.insert(targets.end(), std::begin(sched::kRefineFits), std::end(sched::kRefineFits));
  for (const auto& target : targets) {
    const std::uint64_t bits = sched::stopping_statistics_for(target);
    EXPECT_NE(bits, 0u) << target;  // never "every statistic"
    EXPECT_LT(bits, std::uint64_t{1} << engine::statistics::kStoppingStatistics.size()) << target;
    for (const auto& row : sched::kTargetStatistics) {  // every name is one the rule holds
      if (row.target != target) continue;
      for (auto name : row.statistics) {
        EXPECT_TRUE(name.empty() || std::any_of(engine::statistics::kStoppingStatistics.begin(),
                                                engine::statistics::kStoppingStatistics.end(),
                                                [&](const auto& s) { return s.name == name; }))
            << target << ": " << name;
      }
    }
  }
  EXPECT_EQ(stopping_text(sched::stopping_statistics_for("isostatic")), "I, dZ");
  EXPECT_EQ(stopping_text(sched::stopping_statistics_for("dEk_eq_dEp")), "I, Ep, dEk");
  EXPECT_EQ(stopping_text(sched::stopping_statistics_for("mu_c")), "mu");
  EXPECT_EQ(sched::stopping_statistics_for("no such target"), 0u);

  // The decision carries the bits and the cost of a run stopping on them.
  Campaign campaign;
  campaign.cost = [](double, double, double I, std::uint64_t bits, double) {
    return (bits == 0 ? 2e-3 : 1e-3) / I;
  };
  for (double I : {0.3, 0.1}) campaign.run(100, I);  // above the line: extend down
  const auto decision = decide_refinement(line_spec(false), campaign.analysis(),
                                          campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(decision.runs.size(), 1u);
  const Proposal& p = decision.runs[0];
  EXPECT_EQ(p.stopping_statistics, sched::stopping_statistics_for("isostatic"));
  EXPECT_DOUBLE_EQ(p.predicted_core_hours, 1e-3 / p.I);
  EXPECT_NE(p.reason.find("; stops on I, dZ"), std::string::npos) << p.reason;
}

// A run added for the isostatic line holds I (and δZ) to a third of the line's precision, and is
// priced at it; a line whose g the rule holds keeps the sweep's (0); a run two targets share
// stops at the tighter of theirs (0, the sweep's, where one of them asks for it).
TEST(RefinementStopping, AnIsostaticRunHoldsItsStatisticsToAThirdOfThePrecision) {
  EXPECT_DOUBLE_EQ(sched::rel_tol_for("isostatic", 0.1), 0.1 / 3);
  EXPECT_EQ(sched::rel_tol_for("dEk_eq_dEp", 0.1), 0);
  EXPECT_EQ(sched::rel_tol_for("mu_c", 0.003), 0);

  Campaign campaign;
  std::vector<double> priced_at;
  campaign.cost = [&](double, double, double I, std::uint64_t, double rel_tol) {
    priced_at.push_back(rel_tol);
    return (rel_tol > 0 ? 1e-3 : 2e-3) / I;
  };
  for (double I : {0.3, 0.1}) campaign.run(100, I);  // above the line: extend down
  priced_at.clear();
  auto s = line_spec(false);  // precision 0.05
  const auto decision =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_DOUBLE_EQ(decision.runs[0].rel_tol, 0.05 / 3);
  EXPECT_NE(decision.runs[0].reason.find("; stops on I, dZ at rel_tol 0.0167"), std::string::npos)
      << decision.runs[0].reason;
  EXPECT_DOUBLE_EQ(decision.runs[0].predicted_core_hours, 1e-3 / decision.runs[0].I);
  EXPECT_TRUE(
      std::all_of(priced_at.begin(), priced_at.end(), [](double r) { return r == 0.05 / 3; }));

  // δE_k = δE_p on the same straight g extends to the same I (neither line's shape applies):
  // one run serves both, on the union of their statistics and at the sweep's rel_tol, which
  // δE_k = δE_p keeps.
  s.targets.push_back({sched::RefineTarget::Kind::line, "dEk_eq_dEp", 0.05});
  CampaignAnalysis both = campaign.analysis();
  both.by_mu_p[0].crossovers.kinetic_potential.samples = campaign.runs;
  const auto shared = decide_refinement(s, both, campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(shared.runs.size(), 1u);
  EXPECT_EQ(shared.runs[0].stopping_statistics, sched::stopping_statistics_for("isostatic") |
                                                    sched::stopping_statistics_for("dEk_eq_dEp"));
  EXPECT_EQ(shared.runs[0].rel_tol, 0);
}

// An isostatic extension that reaches the I bound needs only δZ_bulk's sign there (the crossing
// bracketed, or none within the bounds): its run asks for sign_stop, and says so. An extension
// short of the bound, and a run at the bound another line shares, stop on their rel_tol only.
TEST(RefinementStopping, AnIsostaticExtensionToTheIBoundStopsOnTheSignOnly) {
  EXPECT_EQ(sched::sign_stop_for("isostatic"), engine::kSignStopDZBulk);
  EXPECT_EQ(sched::sign_stop_for("dEk_eq_dEp"), engine::kSignStopNone);
  Campaign campaign;
  for (double I : {0.3, 0.1}) campaign.run(100, I);  // I* 0.01 below: extend down
  auto s = line_spec(false);
  const auto short_of_bound =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(short_of_bound.runs.size(), 1u);
  EXPECT_GT(short_of_bound.runs[0].I, s.I_bounds.first);
  EXPECT_EQ(short_of_bound.runs[0].sign_stop, engine::kSignStopNone);
  EXPECT_EQ(short_of_bound.runs[0].reason.find("sign"), std::string::npos)
      << short_of_bound.runs[0].reason;

  s.I_bounds = {0.02, 0.3};  // the crossing lies beyond the bound
  const auto at_bound =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(at_bound.runs.size(), 1u);
  EXPECT_DOUBLE_EQ(at_bound.runs[0].I, 0.02);
  EXPECT_EQ(at_bound.runs[0].sign_stop, engine::kSignStopDZBulk);
  EXPECT_NE(at_bound.runs[0].reason.find("; at the I bound, where g's sign decides"),
            std::string::npos)
      << at_bound.runs[0].reason;
  EXPECT_NE(
      at_bound.runs[0].reason.find(", or once dZ_bulk's sign is 3 errors clear of 0 (sign_stop)"),
      std::string::npos)
      << at_bound.runs[0].reason;

  // δE_k = δE_p extends to the same bound: the shared run must measure both lines' g, not a sign.
  s.targets.push_back({sched::RefineTarget::Kind::line, "dEk_eq_dEp", 0.05});
  CampaignAnalysis both = campaign.analysis();
  both.by_mu_p[0].crossovers.kinetic_potential.samples = campaign.runs;
  const auto shared = decide_refinement(s, both, campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(shared.runs.size(), 1u);
  EXPECT_EQ(shared.runs[0].sign_stop, engine::kSignStopNone);
}

}  // namespace
}  // namespace granular::analysis
