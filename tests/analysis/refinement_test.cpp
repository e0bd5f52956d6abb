// The refinement policy on synthetic campaigns: a known crossing with noise, located to the
// precision asked for; never over the budget; the same inputs, the same decisions; fits
// pinned by lower-I runs; stalls at the bounds and at the noise floor.
#include "analysis/refinement.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>

#include "analysis/refinement_extension.hpp"

namespace granular::analysis {
namespace {

// I*(S) = 0.1 S^-0.5; g = ln(I*/I) + noise (g > 0 below the line), noise from a hash of the
// point so that a run repeated gives the same value, as a deterministic engine does.
double true_I_star(double S) { return 0.1 / std::sqrt(S); }
double noise(double S, double I, double sigma) {
  std::uint64_t h = 1469598103934665603ull;
  for (double x : {S, I}) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
  }
  const double u1 = ((h >> 11) & 0xFFFFF) / double(0x100000) + 1e-7,
               u2 = (h >> 40) / double(1ull << 24);
  return sigma * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

struct Synthetic {
  double sigma = 0.02;
  double mu_p = 0;
  std::vector<GridSample> runs;  // g of the isostatic line
  double spent = 0;
  RunCost cost = [](double, double S, double I, std::uint64_t, double) {
    return 1e-4 * std::sqrt(S) / I;
  };

  void run(double S, double I) {
    runs.push_back({S, I, std::log(true_I_star(S) / I) + noise(S, I, sigma), sigma, 0});
    spent += cost(mu_p, S, I, 0, 0);
  }
  CampaignAnalysis analysis() const {
    MuPAnalysis a;
    a.mu_p = mu_p;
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
    for (const auto& r : runs) points.push_back({mu_p, r.S, r.I});
    return points;
  }
};

sched::RefineSpec spec(double precision, double budget) {
  sched::RefineSpec s;
  s.budget_core_hours = budget;
  s.targets = {{sched::RefineTarget::Kind::line, "isostatic", precision}};
  s.I_bounds = {1e-4, 0.3};
  return s;
}

// Rounds until the policy adds nothing; returns the last decision.
RefinementDecision refine(Synthetic& campaign, const sched::RefineSpec& s, int* rounds = nullptr) {
  RefinementDecision decision;
  for (int round = 0; round < 100; ++round) {
    decision = decide_refinement(s, campaign.analysis(), campaign.existing(), campaign.spent,
                                 campaign.cost);
    if (rounds) *rounds = round;
    if (decision.runs.empty()) return decision;
    for (const auto& p : decision.runs) campaign.run(p.S, p.I);
  }
  ADD_FAILURE() << "no end after 100 rounds";
  return decision;
}

TEST(Refinement, BracketsFromAboveThenLocatesTheCrossingWithinPrecision) {
  Synthetic campaign;
  for (double S : {100.0, 1000.0})
    for (double I : {0.3, 0.1}) campaign.run(S, I);  // the grid: above the line at both S
  const auto s = spec(0.05, 10);
  int rounds = 0;
  const RefinementDecision last = refine(campaign, s, &rounds);
  EXPECT_TRUE(last.all_met());
  ASSERT_EQ(last.columns.size(), 2u);
  for (const auto& c : last.columns) {
    EXPECT_EQ(c.state, "met") << c.S << ": " << c.reason;
    EXPECT_LE(c.now, 0.05);
    // Within three of its own standard errors of the truth (and the error within precision).
    EXPECT_NEAR(std::log(c.I_star / true_I_star(c.S)), 0, 3 * c.now) << c.S;
  }
  EXPECT_LE(campaign.spent, s.budget_core_hours);
  EXPECT_LT(campaign.runs.size(), 16u) << "runs used";
}

TEST(Refinement, ALocatedCrossingCarriesItsBracketAndItsError) {
  // What the dashboard draws per column (web/figures.js): the bracket [I_low, I_high] about I*.
  Synthetic campaign;
  for (double S : {100.0, 1000.0})
    for (double I : {0.3, 0.1}) campaign.run(S, I);
  const RefinementDecision before =
      decide_refinement(spec(0.05, 10), campaign.analysis(), campaign.existing(), 0, campaign.cost);
  for (const auto& c : before.columns) {  // no sign change yet: nothing bracketed
    EXPECT_TRUE(std::isnan(c.I_low) && std::isnan(c.I_high) && std::isnan(c.I_err)) << c.S;
  }
  const RefinementDecision last = refine(campaign, spec(0.05, 10));
  ASSERT_EQ(last.columns.size(), 2u);
  for (const auto& c : last.columns) {
    EXPECT_LT(c.I_low, c.I_star) << c.S;
    EXPECT_LT(c.I_star, c.I_high) << c.S;
    EXPECT_NEAR(c.I_err, c.now * c.I_star, 1e-12 * c.I_star) << c.S;
  }
}

TEST(Refinement, NeverExceedsTheBudgetAndSaysSo) {
  Synthetic campaign;
  for (double S : {100.0, 1000.0})
    for (double I : {0.3, 0.1}) campaign.run(S, I);
  const double budget = campaign.spent + 0.05;  // room for a few cheap runs only
  const RefinementDecision last = refine(campaign, spec(0.01, budget));
  EXPECT_LE(campaign.spent, budget);
  EXPECT_FALSE(last.all_met());
  EXPECT_TRUE(last.budget_exhausted);
  bool budget_column = false;
  for (const auto& c : last.columns) budget_column = budget_column || c.state == "budget";
  EXPECT_TRUE(budget_column);
}

TEST(Refinement, SameInputsSameDecisions) {
  Synthetic a, b;
  for (auto* c : {&a, &b})
    for (double S : {100.0, 1000.0})
      for (double I : {0.3, 0.1, 0.01}) c->run(S, I);
  const auto s = spec(0.05, 10);
  const auto first = decide_refinement(s, a.analysis(), a.existing(), a.spent, a.cost);
  const auto again = decide_refinement(s, b.analysis(), b.existing(), b.spent, b.cost);
  ASSERT_EQ(first.runs.size(), again.runs.size());
  ASSERT_FALSE(first.runs.empty());
  for (std::size_t k = 0; k < first.runs.size(); ++k) {
    EXPECT_EQ(first.runs[k].I, again.runs[k].I);
    EXPECT_EQ(first.runs[k].S, again.runs[k].S);
    EXPECT_EQ(first.runs[k].reason, again.runs[k].reason);
  }
  // Whole campaigns replayed from the start make the same runs in the same order.
  refine(a, s);
  refine(b, s);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t k = 0; k < a.runs.size(); ++k) EXPECT_EQ(a.runs[k].I, b.runs[k].I);
}

TEST(Refinement, AColumnWithARunStillToEndWaitsAndTheOtherIsDecidedAsWithEveryRunEnded) {
  Synthetic campaign;
  for (double S : {100.0, 1000.0})
    for (double I : {0.3, 0.1}) campaign.run(S, I);
  const auto s = spec(0.05, 10);
  const auto settled =
      decide_refinement(s, campaign.analysis(), campaign.existing(), 0, campaign.cost);
  ASSERT_EQ(settled.runs.size(), 2u);  // one per column
  EXPECT_EQ(settled.waiting, 0u);
  auto existing = campaign.existing();
  ExistingPoint going{0, 1000, 0.05};  // S 1000's run still running: no sample yet
  going.settled = false;
  existing.push_back(going);
  const auto partial = decide_refinement(s, campaign.analysis(), existing, 0, campaign.cost);
  ASSERT_EQ(partial.runs.size(), 1u);
  EXPECT_EQ(partial.runs[0].S, 100);
  const auto at_100 = std::find_if(settled.runs.begin(), settled.runs.end(),
                                   [](const Proposal& p) { return p.S == 100; });
  ASSERT_NE(at_100, settled.runs.end());
  EXPECT_EQ(partial.runs[0].I, at_100->I);
  EXPECT_EQ(partial.runs[0].reason, at_100->reason);
  EXPECT_EQ(partial.waiting, 1u);
  for (const auto& c : partial.columns)
    EXPECT_EQ(c.state, c.S == 1000 ? "waiting" : "add") << c.S << ": " << c.reason;
}

TEST(Refinement, AColumnDecidedOnItsOwnRunsGivesTheSameRunsInWhateverOrderTheColumnsFinish) {
  // Round by round (every run ended before each decision) against a decision after each single
  // run's end with the other column's run still going, in two opposite finishing orders.
  const auto s = spec(0.02, 100);
  const auto grid = [](Synthetic& c) {
    for (double S : {100.0, 1000.0})
      for (double I : {0.3, 0.1}) c.run(S, I);
  };
  const auto per_S = [](const Synthetic& c) {
    std::map<double, std::vector<double>> I;
    for (const auto& r : c.runs) I[r.S].push_back(r.I);
    for (auto& [S, values] : I) std::sort(values.begin(), values.end());
    return I;
  };
  Synthetic by_rounds;
  grid(by_rounds);
  refine(by_rounds, s);
  for (double first : {100.0, 1000.0}) {
    Synthetic one_by_one;
    grid(one_by_one);
    std::vector<std::pair<double, double>> going;  // (S, I) of the runs not ended yet
    for (int ends = 0; ends < 200; ++ends) {
      auto existing = one_by_one.existing();
      double committed = one_by_one.spent;
      for (const auto& [S, I] : going) {
        ExistingPoint point{0, S, I};
        point.settled = false;
        existing.push_back(point);
        committed += one_by_one.cost(0, S, I, 0, 0);
      }
      for (const auto& p :
           decide_refinement(s, one_by_one.analysis(), existing, committed, one_by_one.cost).runs)
        going.push_back({p.S, p.I});
      if (going.empty()) break;
      // The run of the column `first` ends first whenever that column has one going.
      auto ending =
          std::find_if(going.begin(), going.end(), [&](const auto& g) { return g.first == first; });
      if (ending == going.end()) ending = going.begin();
      one_by_one.run(ending->first, ending->second);
      going.erase(ending);
    }
    EXPECT_TRUE(going.empty());
    EXPECT_EQ(per_S(one_by_one), per_S(by_rounds)) << "S " << first << " first";
  }
  EXPECT_GT(by_rounds.runs.size(), 6u);  // both columns needed several steps
}

TEST(Refinement, ProposalsAreRoundedAndNeverRepeatARun) {
  Synthetic campaign;
  for (double I : {0.3, 0.1, 0.01}) campaign.run(25, I);  // I* = 0.02
  const auto decision = decide_refinement(spec(0.005, 10), campaign.analysis(), campaign.existing(),
                                          0, campaign.cost);
  ASSERT_EQ(decision.runs.size(), 1u);
  const double I = decision.runs[0].I;
  EXPECT_EQ(I, round_significant(I));
  EXPECT_GT(I, 0.01);
  EXPECT_LT(I, 0.1);
  EXPECT_EQ(decision.runs[0].bracket_lo, campaign.runs[2].I);
  EXPECT_EQ(decision.runs[0].bracket_hi, campaign.runs[1].I);
  // The same column with that run already there (left out, so not in the samples): stalled, not
  // repeated, and told why that run did not help.
  auto existing = campaign.existing();
  existing.push_back({0, 25, I, "localized"});
  const auto again =
      decide_refinement(spec(0.005, 10), campaign.analysis(), existing, 0, campaign.cost);
  EXPECT_TRUE(again.runs.empty());
  EXPECT_EQ(again.columns.at(0).state, "stalled");
  EXPECT_NE(again.columns.at(0).reason.find("would repeat the run at I"), std::string::npos);
  EXPECT_NE(again.columns.at(0).reason.find("(left out of the analysis: localized)"),
            std::string::npos);
}

TEST(Refinement, StallsAtTheBoundsAndAtTheNoiseFloor) {
  const IRange bounds{0.05, 0.3};
  auto cost = [](double I) { return 1 / I; };
  // g > 0 and growing downward... falling toward low I, but the bound is reached.
  std::vector<CrossingSample> above = {{0.05, 0.5, 0.01}, {0.3, 2, 0.01}};
  EXPECT_EQ(crossing_step(100, above, 0, 0.1, bounds, cost, {0.05, 0.3}).kind,
            ColumnStep::Kind::stalled);
  // Very noisy runs across a tight bracket: no point helps.
  std::vector<CrossingSample> noisy = {{0.1, 0.05, 1}, {0.104, -0.05, 1}};
  const ColumnStep step = crossing_step(100, noisy, 0, 0.1, {1e-4, 1}, cost, {0.1, 0.104});
  EXPECT_EQ(step.kind, ColumnStep::Kind::stalled) << step.reason;
  EXPECT_NE(step.reason.find("noise"), std::string::npos);
}

TEST(Refinement, ANonMonotoneColumnIsTheNoiseFloor) {
  // g + − + − across the column: no further point resolves it.
  const std::vector<CrossingSample> noisy = {
      {0.01, 0.3, 0.2}, {0.012, -0.1, 0.2}, {0.014, 0.1, 0.2}, {0.02, -0.4, 0.2}};
  const ColumnStep step = crossing_step(100, noisy, 0, 0.01, {1e-4, 1},
                                        [](double I) { return 1 / I; }, {0.01, 0.012, 0.014, 0.02});
  EXPECT_EQ(step.kind, ColumnStep::Kind::stalled);
  EXPECT_NE(step.reason.find("changes sign 3 times"), std::string::npos) << step.reason;
}

TEST(Refinement, OneRunExtendsToTheCheaperSideFirst) {
  auto cheap_high = [](double I) { return 1 / I; };
  const ColumnStep step =
      crossing_step(100, {{0.01, 1, 0.1}}, 0, 0.1, {1e-4, 1}, cheap_high, {0.01});
  ASSERT_EQ(step.kind, ColumnStep::Kind::add);
  EXPECT_GT(step.I_next, 0.01);
}

// μp 0.4, S 100 with μc fitted to ±0.01, and a μc target of ±0.003 within I [10⁻³, 0.3].
CampaignAnalysis mu_c_at_S_100() {
  MuPAnalysis a;
  a.mu_p = 0.4;
  a.S_values = {100};
  AtS<MuFit> fit;
  fit.S = 100;
  fit.fit.fit.insufficient_data = false;
  fit.fit.mu_c = {0.3, 0.01};
  a.mu_per_S.push_back(fit);
  CampaignAnalysis c;
  c.by_mu_p.push_back(a);
  return c;
}

sched::RefineSpec mu_c_target() {
  sched::RefineSpec s;
  s.budget_core_hours = 100;
  s.targets = {{sched::RefineTarget::Kind::fit, "mu_c", 0.003}};
  s.I_bounds = {1e-3, 0.3};
  return s;
}

TEST(Refinement, MuCErrorAddsLowerIUntilMetOrAtTheBound) {
  CampaignAnalysis c = mu_c_at_S_100();
  sched::RefineSpec s = mu_c_target();
  RunCost cost = [](double, double, double I, std::uint64_t, double) { return 1e-3 / I; };
  const auto decision = decide_refinement(s, c, {{0.4, 100, 0.01}, {0.4, 100, 0.1}}, 0, cost);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_EQ(decision.runs[0].target, "mu_c");
  EXPECT_NEAR(decision.runs[0].I, 0.00316, 1e-9);
  const auto at_bound = decide_refinement(s, c, {{0.4, 100, 0.001}}, 0, cost);
  EXPECT_TRUE(at_bound.runs.empty());
  c.by_mu_p[0].mu_per_S[0].fit.mu_c.error = 0.002;
  const auto met = decide_refinement(s, c, {{0.4, 100, 0.01}}, 0, cost);
  EXPECT_TRUE(met.runs.empty());
  EXPECT_TRUE(met.all_met());
  // A fit's column has no crossing: its I_star is not known (null in the API, web/API_SHAPES.md).
  ASSERT_EQ(met.columns.size(), 1u);
  EXPECT_TRUE(std::isnan(met.columns[0].I_star));
  EXPECT_TRUE(std::isnan(met.columns[0].I_low));
}

TEST(Refinement, AFitAtTheLowerBoundAsksTheSameIAgainWithHalfTheTolerance) {
  // μc's error 0.01 > 0.003 with its lowest run at the bound: the error there is that run's noise.
  CampaignAnalysis c = mu_c_at_S_100();
  sched::RefineSpec s = mu_c_target();
  s.warm_start = true;
  // σ ∝ 1/√strain: a run's strain, and so its cost, ∝ 1/rel_tol² (rel_tol 0: the sweep's 0.02).
  RunCost cost = [](double, double, double I, std::uint64_t, double rel_tol) {
    const double r = rel_tol > 0 ? rel_tol : 0.02;
    return 1e-3 / I * (0.02 / r) * (0.02 / r);
  };
  ExistingPoint at_bound{0.4, 100, 0.001, "", "run-at-bound", true, true, 0.02, false};
  const ExistingPoint higher{0.4, 100, 0.01, "", "run-higher", true, true, 0.02, false};
  auto decision = decide_refinement(s, c, {higher, at_bound}, 0, cost);
  ASSERT_EQ(decision.runs.size(), 1u);
  const Proposal& again = decision.runs[0];
  EXPECT_EQ(again.I, 0.001);
  EXPECT_EQ(again.rel_tol, 0.01);
  EXPECT_NEAR(again.predicted_core_hours, 4.0, 1e-9);  // priced at its own tolerance
  EXPECT_EQ(again.warm_start_from, "run-at-bound");
  EXPECT_NE(again.reason.find("the same I again with rel_tol 0.01"), std::string::npos)
      << again.reason;

  // Once that run exists it is the tightest there: the next asks half of its tolerance.
  ExistingPoint tighter{0.4, 100, 0.001, "", "run-tighter", true, true, 0.01, false};
  decision = decide_refinement(s, c, {higher, at_bound, tighter}, 0, cost);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_EQ(decision.runs[0].rel_tol, 0.005);
  // Stalled: the tightest run there ended without converging (at its max_strain or its overlap
  // bound: the same run again stops where it stopped),
  tighter.strain_capped = true;
  decision = decide_refinement(s, c, {higher, at_bound, tighter}, 0, cost);
  EXPECT_TRUE(decision.runs.empty());
  ASSERT_EQ(decision.columns.size(), 1u);
  EXPECT_EQ(decision.columns[0].state, "stalled");
  EXPECT_NE(decision.columns[0].reason.find("ended without converging"), std::string::npos);
  // or it has the finest tolerance the policy asks for already,
  tighter.strain_capped = false;
  tighter.rel_tol = 0.004;
  decision = decide_refinement(s, c, {higher, at_bound, tighter}, 0, cost);
  EXPECT_TRUE(decision.runs.empty());
  // and while it runs, the column waits.
  tighter.rel_tol = 0.01;
  tighter.settled = false;
  decision = decide_refinement(s, c, {higher, at_bound, tighter}, 0, cost);
  EXPECT_TRUE(decision.runs.empty());
  EXPECT_EQ(decision.columns[0].state, "waiting");
}

}  // namespace
}  // namespace granular::analysis

namespace granular::analysis {
namespace {

// δZ_bulk flattens toward low I: g = (I/I*)^0.47 − 1 (the shape fitted on the validation
// campaign's runs), sampled at S 1000 on the grid I 0.1, 0.01, 0.001, on the line `line` of the
// analysis.
CampaignAnalysis convex_column(double I_star, CrossoverLine Crossovers::*line,
                               std::vector<ExistingPoint>& existing) {
  std::vector<GridSample> runs;
  for (double I : {0.1, 0.01, 0.001})
    runs.push_back({1000, I, -(std::pow(I / I_star, 0.47) - 1), 0.01, 0});
  MuPAnalysis a;
  a.S_values = {1000};
  (a.crossovers.*line).samples = runs;
  CampaignAnalysis c;
  c.by_mu_p.push_back(a);
  for (const auto& r : runs) existing.push_back({0, r.S, r.I});
  return c;
}
const RunCost kCheapHighI = [](double, double S, double I, std::uint64_t, double) {
  return 1e-6 * std::sqrt(S) / I;
};

// A line without a shape (here δE_k = δE_p, whose g are logarithms) extends on the slope at its
// low end (its run and its neighbour), which points further than the chord through the column's
// two ends; the chord's step there is 1.25 × 0.39 in ln I, clamped to a factor 2 (I 5·10⁻⁴), the
// local slope's 1.25 × 0.78 (I 3.8·10⁻⁴). (Before the isostatic line read its shape this test
// ran on it.)
TEST(Refinement, AnExtensionReadsTheSlopeAtItsEndWhereTheColumnBends) {
  const double I_star = 1e-4;
  std::vector<ExistingPoint> existing;
  const CampaignAnalysis c = convex_column(I_star, &Crossovers::kinetic_potential, existing);
  auto s = spec(0.1, 10);
  s.targets = {{sched::RefineTarget::Kind::line, "dEk_eq_dEp", 0.1}};
  const auto decision = decide_refinement(s, c, existing, 0, kCheapHighI);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_NE(decision.runs[0].reason.find("extend down"), std::string::npos) << decision.runs[0].reason;
  EXPECT_NE(decision.runs[0].reason.find("on the slope in ln I"), std::string::npos);
  EXPECT_LT(decision.runs[0].I, 4.5e-4) << "the chord's step (a factor 2, I 5e-4)";
  EXPECT_GT(decision.runs[0].I, I_star) << "not past the crossing in one step";
}

// The isostatic line reads its shape, g = A((I/I*)^0.47 − 1), solved for A and I* from the end
// run and its neighbour: from I 10⁻³ the next run lands 25 % past the zero (ln 5 × 1.25: I
// 1.34·10⁻⁴) and brackets the crossing at 2·10⁻⁴ in one step, where the end's slope in ln I
// (I 4.57·10⁻⁴) would still be above it and creep down.
TEST(Refinement, AnIsostaticExtensionReadsTheLineShapeAndBracketsInOneStep) {
  const double I_star = 2e-4;
  std::vector<ExistingPoint> existing;
  const CampaignAnalysis c = convex_column(I_star, &Crossovers::isostatic, existing);
  const auto decision = decide_refinement(spec(0.1, 10), c, existing, 0, kCheapHighI);
  ASSERT_EQ(decision.runs.size(), 1u);
  const Proposal& run = decision.runs[0];
  EXPECT_NE(run.reason.find("extend down from I 0.001"), std::string::npos) << run.reason;
  EXPECT_NE(run.reason.find("g = 0 near I 0.0002 on the line's shape (I/I*)^0.47 - 1"),
            std::string::npos)
      << run.reason;
  EXPECT_LT(run.I, I_star) << "bracketed in one step";
  EXPECT_NEAR(std::log(run.I / I_star), -0.25 * std::log(5.0), 0.01) << "25 % past the zero";

  // The same runs without the shape: the slope's step stays above the crossing.
  std::vector<CrossingSample> samples;
  for (const auto& r : c.by_mu_p[0].crossovers.isostatic.samples)
    samples.push_back({r.I, r.g, r.g_error});
  const ColumnStep by_slope = crossing_step(1000, samples, 0, 0.1, {1e-4, 0.3},
                                            [](double I) { return 1 / I; }, {0.001, 0.01, 0.1});
  ASSERT_EQ(by_slope.kind, ColumnStep::Kind::add);
  EXPECT_GT(by_slope.I_next, I_star);
}

// A bracket a decade wide on the bending isostatic line: the chord's zero lies 30 % below I*
// (2.2·10⁻³ for 3·10⁻³), which g's errors (0.01 each) alone would call ±2 % and met. With the
// interpolation's error the column's error covers that and the column is narrowed, not met.
TEST(Refinement, AWideBracketOnABendingLineIsNarrowedNotMet) {
  const double I_star = 3e-3;
  std::vector<ExistingPoint> existing;
  const CampaignAnalysis c = convex_column(I_star, &Crossovers::isostatic, existing);
  const auto decision = decide_refinement(spec(0.1, 10), c, existing, 0, kCheapHighI);
  ASSERT_EQ(decision.runs.size(), 1u);
  const Proposal& run = decision.runs[0];
  EXPECT_NE(run.reason.find("in the bracket [0.001, 0.01]"), std::string::npos) << run.reason;
  ASSERT_EQ(decision.columns.size(), 1u);
  const double chord_bias = std::log(I_star / decision.columns[0].I_star);
  EXPECT_GT(chord_bias, 0.2);
  EXPECT_GE(decision.columns[0].now, chord_bias);
}

// Where the shape gives no zero beyond the end (a g that does not follow it, or noise), the end's
// slope; where that points nowhere either, the chord. The reason says which.
TEST(Refinement, AnExtensionFallsBackFromTheShapeToTheSlopeToTheChord) {
  const auto cost = [](double I) { return 1 / I; };
  const auto step_of = [&](std::vector<CrossingSample> samples) {
    std::vector<double> I;
    for (const auto& s : samples) I.push_back(s.I);
    return crossing_step(1000, samples, 0, 0.1, {1e-6, 0.3}, cost, I, kIsostaticShapeExponent);
  };
  // g straight in ln I, its zero at 10⁻⁵: the shape's plateau would stay above zero.
  const ColumnStep slope =
      step_of({{0.001, std::log(100.0), 0.01}, {0.01, std::log(1000.0), 0.01}});
  ASSERT_EQ(slope.kind, ColumnStep::Kind::add);
  EXPECT_NE(slope.reason.find("g = 0 near I 1e-05 on the slope in ln I"), std::string::npos)
      << slope.reason;
  EXPECT_NEAR(slope.I_next, 1e-4, 1e-12) << "a factor 10 at most";
  // The end run and its neighbour point upward (noise); the column's ends point down.
  const ColumnStep chord = step_of({{0.001, 1, 0.01}, {0.01, 0.9, 0.01}, {0.1, 3, 0.01}});
  ASSERT_EQ(chord.kind, ColumnStep::Kind::add);
  EXPECT_NE(chord.reason.find("on the chord through the column's two ends"), std::string::npos)
      << chord.reason;
  EXPECT_LT(chord.I_next, 0.001);
}

// isostatic_stiff's μp 0.4, S 1000 column at its low end: δZ_bulk 0.0041 ± 0.0056 at I 5.55·10⁻⁵
// and 0.0025 ± 0.005 at 9.7·10⁻⁵, at zero within the noise and flat. The steepest slope the two
// runs allow is 0.030 per e-fold, so a crossing below is located to ±13 % at best (midway
// between two runs of that noise): stalled, where the same end with a steep neighbour extends.
// The claim is checked: on a line with that slope, a run a factor 1.5–10 below, as noisy, gives
// a median I_err/I* (locate_crossing's error) above 10 % at every factor.
TEST(Refinement, AnExtensionStallsWhereGIsFlatAtZeroWithinItsNoise) {
  const auto cost = [](double I) { return 1 / I; };
  const CrossingSample end{5.55e-5, 0.0041, 0.0056}, flat{9.7e-5, 0.0025, 0.005},
      steep{9.7e-5, 0.06, 0.005}, far{1e-3, 0.095, 0.0046};
  const auto step_of = [&](std::vector<CrossingSample> samples) {
    std::vector<double> I;
    for (const auto& s : samples) I.push_back(s.I);
    return crossing_step(1000, samples, 0, 0.1, {1e-5, 0.3}, cost, I, kIsostaticShapeExponent);
  };
  const ColumnStep stalled = step_of({end, flat, far});
  EXPECT_EQ(stalled.kind, ColumnStep::Kind::stalled) << stalled.reason;
  EXPECT_NE(stalled.reason.find("at zero within its noise at I 5.55e-05"), std::string::npos)
      << stalled.reason;
  EXPECT_NE(stalled.reason.find("+- 13.3 % at best (its noise over sqrt 2 times that), not 10 %"),
            std::string::npos)
      << stalled.reason;
  // The same end with a steep neighbour: a crossing below is resolvable, so extend.
  EXPECT_EQ(step_of({end, steep, far}).kind, ColumnStep::Kind::add);
  // Runs that store no error extend (an end far from zero does too: the chord test above).
  EXPECT_EQ(step_of({{end.I, end.g, 0}, {flat.I, flat.g, 0}, {far.I, far.g, 0}}).kind,
            ColumnStep::Kind::add);

  // The claim: g = s ln(I/I₀) with the steepest slope allowed, s = 0.030, its zero midway in ln I
  // between the end and the new run, runs of σ 0.0056.
  const double s = 0.0300, sigma = 0.0056;
  for (double factor : {1.5, 2.0, 3.0, 5.0, 10.0}) {
    const double I_new = end.I / factor, I0 = end.I / std::sqrt(factor);
    std::vector<double> precision;
    for (int replica = 0; replica < 101; ++replica) {
      const double g_end = s * std::log(end.I / I0) + noise(1, end.I + replica, sigma),
                   g_new = s * std::log(I_new / I0) + noise(2, I_new + replica, sigma);
      const CrossingSearch search =
          locate_crossing(1000, {{I_new, g_new, sigma}, {end.I, g_end, sigma}}, 0);
      precision.push_back(search.found ? search.point.I_error / search.point.I
                                       : std::numeric_limits<double>::infinity());
    }
    std::nth_element(precision.begin(), precision.begin() + 50, precision.end());
    EXPECT_GT(precision[50], 0.1) << "a factor " << factor << " below";
  }
}

TEST(Refinement, AnExtensionToARunAtTheBoundStallsAsNoCrossingWithinTheBounds) {
  // The run at the lower bound's target measured a slightly higher I; g keeps its sign there.
  const std::vector<CrossingSample> samples = {{0.00107, 0.3, 0.01}, {0.01, 0.8, 0.01}};
  const ColumnStep step = crossing_step(1000, samples, 0, 0.1, {0.001, 0.3},
                                        [](double I) { return 1 / I; }, {0.001, 0.01});
  EXPECT_EQ(step.kind, ColumnStep::Kind::stalled);
  EXPECT_NE(step.reason.find("no crossing within the I bounds"), std::string::npos) << step.reason;
}

// An extension that would land within 25 % of the I bound goes to the bound itself, where only
// g's sign decides (sign_only): not a run at 1.15e-3 and then, g keeping its sign, a second dear
// one at the bound 1e-3. Farther from the bound it lands where the slope puts it.
TEST(Refinement, AnExtensionWithin25PercentOfTheBoundGoesToTheBoundOnTheSign) {
  // g straight in ln I: zero 1.73 e-folds below I 0.01, the step 1.25 x that: I 1.15e-3.
  const double slope = 0.8 / 1.73;
  const std::vector<CrossingSample> samples = {{0.01, 0.8, 0.01}, {0.03, 0.8 + slope * std::log(3.0), 0.01}};
  const auto cost = [](double I) { return 1 / I; };
  const ColumnStep far = crossing_step(1000, samples, 0, 0.1, {5e-4, 0.3}, cost, {0.01, 0.03});
  ASSERT_EQ(far.kind, ColumnStep::Kind::add) << far.reason;
  EXPECT_NEAR(far.I_next, 1.15e-3, 0.01e-3);
  EXPECT_FALSE(far.sign_only);
  EXPECT_EQ(far.reason.find("at the I bound"), std::string::npos) << far.reason;
  const ColumnStep near = crossing_step(1000, samples, 0, 0.1, {1e-3, 0.3}, cost, {0.01, 0.03});
  ASSERT_EQ(near.kind, ColumnStep::Kind::add) << near.reason;
  EXPECT_DOUBLE_EQ(near.I_next, 1e-3);
  EXPECT_TRUE(near.sign_only);
  EXPECT_NE(near.reason.find("; at the I bound, where g's sign decides"), std::string::npos) << near.reason;
}

}  // namespace
}  // namespace granular::analysis

namespace granular::analysis {
namespace {

// The μp 0.4, S 1000 column of isostatic_stiff: δZ_bulk at zero within its noise at its lowest
// run and flat toward its neighbour, so no run below could locate I* to 10 %
// (AnExtensionStallsWhereGIsFlatAtZeroWithinItsNoise). With a price for more strain the policy
// takes that lowest run on to a larger max_strain instead: just enough measured strain
// (1.25^k times) that, its noise ∝ 1/√strain, the same rule no longer stalls.
struct NoisyColumn {
  const CrossingSample end{5.55e-5, 0.0041, 0.0056}, flat{9.7e-5, 0.0025, 0.005},
      far{1e-3, 0.095, 0.0046};
  CampaignAnalysis analysis;
  std::vector<ExistingPoint> existing;
  NoisyColumn() {
    MuPAnalysis a;
    a.mu_p = 0.4;
    a.S_values = {1000};
    for (auto [s, target] : {std::pair{end, 5.33e-5}, {flat, 1e-4}, {far, 1e-3}})
      a.crossovers.isostatic.samples.push_back({1000, s.I, s.g, s.g_error, 0, 0, target});
    analysis.by_mu_p.push_back(a);
    for (auto [I, id] : {std::pair{5.33e-5, "lowest"}, {1e-4, "middle"}, {1e-3, "grid"}}) {
      ExistingPoint p{0.4, 1000, I, "", id, false, true, 0.033, true};
      p.strain = 20;
      p.measuring_start_strain = 2;
      p.max_strain = 20;
      p.continuable = true;
      p.checkpointed = true;
      existing.push_back(p);
    }
  }
  // The column's step with the lowest run's noise divided by √factor.
  ColumnStep step_with_lowest_quieter(double factor) const {
    std::vector<CrossingSample> samples = {end, flat, far};
    samples[0].g_error /= std::sqrt(factor);
    return crossing_step(
        1000, samples, 0, 0.1, {1e-5, 0.3}, [](double I) { return 1 / I; }, {5.33e-5, 1e-4, 1e-3},
        kIsostaticShapeExponent);
  }
};

sched::RefineSpec noisy_spec(double max_strain) {
  sched::RefineSpec s = spec(0.1, 100);
  s.I_bounds = {1e-5, 0.3};
  s.max_strain = max_strain;
  return s;
}

// Core-hours: 0.05 per strain from where the run goes on.
const ContinuationCost kPerStrain = [](const ExistingPoint& run, double max_strain) {
  return 0.05 * (max_strain - (run.checkpointed ? run.strain : 0));
};

TEST(Refinement, ACrossingStalledOnItsNoiseTakesItsNoisiestRunOnToMoreStrain) {
  NoisyColumn column;
  RefinementDecision decision = decide_refinement(noisy_spec(80), column.analysis, column.existing,
                                                  0, kCheapHighI, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  const Proposal& more = decision.runs[0];
  EXPECT_EQ(more.continues_run, "lowest");
  EXPECT_EQ(more.I, 5.33e-5);
  ASSERT_GT(more.max_strain, 20);
  EXPECT_EQ(more.max_strain, std::ceil(more.max_strain));  // a whole strain
  EXPECT_NEAR(more.predicted_core_hours, 0.05 * (more.max_strain - 20), 1e-12);
  EXPECT_NE(more.reason.find("so its run at I 5.33e-05 goes on to max_strain"), std::string::npos)
      << more.reason;
  EXPECT_NE(more.reason.find("from its checkpoint at strain 20"), std::string::npos) << more.reason;
  EXPECT_EQ(more.reason.rfind(more_strain_prefix(more.max_strain), 0), 0u) << more.reason;
  EXPECT_EQ(more_strain_of(more.reason), more.max_strain);
  EXPECT_FALSE(more_strain_of("secant step in the bracket"));
  // Enough: with its measured strain that many times, its noise ÷ √ of it, the column no longer
  // stalls on the noise; with a factor 1.25 less it would.
  const double factor = (more.max_strain - 2) / 18;
  EXPECT_NE(column.step_with_lowest_quieter(factor).kind, ColumnStep::Kind::stalled);
  EXPECT_EQ(column.step_with_lowest_quieter(factor / 1.25 / 1.06).kind, ColumnStep::Kind::stalled);
  ASSERT_EQ(decision.columns.size(), 1u);
  EXPECT_EQ(decision.columns[0].state, "add");

  // Without its checkpoint it runs again from the start: priced from strain 0.
  column.existing[0].checkpointed = false;
  decision = decide_refinement(noisy_spec(80), column.analysis, column.existing, 0, kCheapHighI,
                               kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_NEAR(decision.runs[0].predicted_core_hours, 0.05 * decision.runs[0].max_strain, 1e-12);
  EXPECT_NE(decision.runs[0].reason.find("from the start: its checkpoint was not kept"),
            std::string::npos);
  column.existing[0].checkpointed = true;

  // The run is the sample's by its target I, not the nearest target to its measured I: here
  // the middle run's target, 5.6e-5, lies nearer the lowest's measured 5.55e-5.
  NoisyColumn moved;
  moved.existing[1].I_target = 5.6e-5;
  moved.analysis.by_mu_p[0].crossovers.isostatic.samples[1].I_target = 5.6e-5;
  decision =
      decide_refinement(noisy_spec(80), moved.analysis, moved.existing, 0, kCheapHighI, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_EQ(decision.runs[0].continues_run, "lowest");
  EXPECT_EQ(decision.runs[0].bracket_lo, 5.55e-5);  // extended from, as an extension's

  // Within the budget only: the column's state says so.
  decision = decide_refinement(noisy_spec(80), column.analysis, column.existing, 99.9, kCheapHighI,
                               kPerStrain);
  EXPECT_TRUE(decision.runs.empty());
  EXPECT_EQ(decision.columns[0].state, "budget");
}

TEST(Refinement, MoreStrainStopsAtRefineMaxStrainAndOnlyForARunThatCanGoOn) {
  NoisyColumn column;
  // Capped at refine.max_strain, and said so.
  RefinementDecision decision = decide_refinement(noisy_spec(30), column.analysis, column.existing,
                                                  0, kCheapHighI, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_EQ(decision.runs[0].max_strain, 30);
  EXPECT_NE(decision.runs[0].reason.find("the refinement's most (refine.max_strain)"),
            std::string::npos)
      << decision.runs[0].reason;
  // At the cap already: stalled.
  column.existing[0].max_strain = column.existing[0].strain = 30;
  decision = decide_refinement(noisy_spec(30), column.analysis, column.existing, 0, kCheapHighI,
                               kPerStrain);
  EXPECT_TRUE(decision.runs.empty());
  EXPECT_EQ(decision.columns[0].state, "stalled");
  EXPECT_NE(decision.columns[0].reason.find("has max_strain 30, the refinement's most"),
            std::string::npos)
      << decision.columns[0].reason;
  // A run that converged or crossed its overlap bound does not go on.
  column.existing[0].max_strain = column.existing[0].strain = 20;
  column.existing[0].continuable = false;
  decision = decide_refinement(noisy_spec(80), column.analysis, column.existing, 0, kCheapHighI,
                               kPerStrain);
  EXPECT_TRUE(decision.runs.empty());
  EXPECT_NE(decision.columns[0].reason.find("cannot go on"), std::string::npos);
  // refine.max_strain 0, or no price for more strain: the column stalls on its noise as before.
  column.existing[0].continuable = true;
  for (const auto& [cap, price] : {std::pair{0.0, kPerStrain}, {80.0, ContinuationCost{}}}) {
    decision =
        decide_refinement(noisy_spec(cap), column.analysis, column.existing, 0, kCheapHighI, price);
    EXPECT_TRUE(decision.runs.empty());
    EXPECT_EQ(decision.columns[0].state, "stalled");
    EXPECT_EQ(decision.columns[0].reason.find("goes on"), std::string::npos);
  }
}

// A bracket narrower than the precision has its noisier run go on: 2 (error / precision)²
// times its measured strain.
TEST(Refinement, ABracketNarrowerThanThePrecisionTakesItsNoisierRunOnToMoreStrain) {
  MuPAnalysis a;
  a.mu_p = 0;
  a.S_values = {100};
  // g = ln(I*/I) with I* 0.0104, runs 8 % apart, the one below the noisier, both noisy enough
  // that I* is known to worse than 10 %.
  a.crossovers.isostatic.samples = {{100, 0.0100, 0.04, 0.3, 0, 0},
                                    {100, 0.0108, -0.04, 0.2, 0, 0},
                                    {100, 0.03, -1.0, 0.02, 0, 0}};
  CampaignAnalysis c;
  c.by_mu_p.push_back(a);
  std::vector<ExistingPoint> existing;
  for (auto [I, id] : {std::pair{0.01, "below"}, {0.0108, "above"}, {0.03, "grid"}}) {
    ExistingPoint p{0, 100, I, "", id, false, true, 0.033, true};
    p.strain = p.max_strain = 20;
    p.measuring_start_strain = 0;
    p.continuable = p.checkpointed = true;
    existing.push_back(p);
  }
  const RefinementDecision decision =
      decide_refinement(noisy_spec(80), c, existing, 0, kCheapHighI, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u) << decision.columns[0].reason;
  EXPECT_EQ(decision.runs[0].continues_run, "below");
  EXPECT_GE(decision.runs[0].max_strain, 40);  // at least twice
  EXPECT_NE(decision.runs[0].reason.find("narrower than the precision"), std::string::npos);
}

// The runs measure I 10 % below their targets (as at I < 1e-4 and N 500; by 45 % at 60
// grains): the secant step is in measured I, and the run it adds is asked for by the target that
// measures there. Before, the measured I was asked for as a target: a run measuring 10 % lower,
// and where that value was a run's target already (a run left out, here), "would repeat the run".
TEST(Refinement, ASecantStepAsksForTheTargetThatMeasuresWhereTheStepIs) {
  MuPAnalysis a;
  a.mu_p = 0;
  a.S_values = {100};
  // g = ln(I*/I) with I* at measured 0.03: the secant's zero (within the middle half of the
  // bracket in ln I) is at measured 0.03.
  a.crossovers.isostatic.samples = {{100, 0.009, std::log(0.03 / 0.009), 0.3, 0, 0, 0.01},
                                    {100, 0.09, std::log(0.03 / 0.09), 0.3, 0, 0, 0.1}};
  CampaignAnalysis c;
  c.by_mu_p.push_back(a);
  std::vector<ExistingPoint> existing{{0, 100, 0.01}, {0, 100, 0.1}, {0, 100, 0.03, "localized"}};
  const RefinementDecision decision =
      decide_refinement(spec(0.1, 100), c, existing, 0, kCheapHighI);
  ASSERT_EQ(decision.runs.size(), 1u) << decision.columns[0].reason;
  const Proposal& secant = decision.runs[0];
  // measured 0.03 is target 0.03 / 0.9 = 0.0333
  EXPECT_EQ(secant.I, 0.0333);
  EXPECT_NE(secant.reason.find("secant step in the bracket [0.009, 0.09]"), std::string::npos)
      << secant.reason;
  EXPECT_NE(secant.reason.find("asked at I 0.0333 to measure I 0.03"), std::string::npos)
      << secant.reason;
  EXPECT_EQ(secant.bracket_lo, 0.009);  // the bracket stays the measured one

  // Runs that measure within 5 % of their targets (3 % here, within a measured I's own error):
  // asked at the measured I, and said nothing of; a run left out there is repeated as before.
  a.crossovers.isostatic.samples[0].I_target = 0.009 * 1.03;
  a.crossovers.isostatic.samples[1].I_target = 0.09 * 1.03;
  c.by_mu_p[0] = a;
  const RefinementDecision on_target =
      decide_refinement(spec(0.1, 100), c, {{0, 100, 0.00927}, {0, 100, 0.0927}}, 0, kCheapHighI);
  ASSERT_EQ(on_target.runs.size(), 1u);
  EXPECT_EQ(on_target.runs[0].I, 0.03);
  EXPECT_EQ(on_target.runs[0].reason.find("asked at"), std::string::npos);
  const RefinementDecision left_out = decide_refinement(
      spec(0.1, 100), c, {{0, 100, 0.00927}, {0, 100, 0.0927}, {0, 100, 0.03, "localized"}}, 0,
      kCheapHighI);
  EXPECT_TRUE(left_out.runs.empty());
  EXPECT_NE(left_out.columns[0].reason.find("would repeat the run at I 0.03"), std::string::npos);
}

}  // namespace
}  // namespace granular::analysis

namespace granular::analysis {
namespace {

// isostatic_stiff's μp 0, S 2000 column at this session's stop: δZ_bulk +0.0678 ± 0.0018 at its
// lowest run (measured I 2.06e-5, 19 measured strain), +0.128 at 1.32e-4. Its extension goes to
// the I bound 1e-5 on the sign; a full run there costs 5.4 core-hours, more than was left. The
// slope in ln I of the two runs puts g near +0.044 at the bound, so 3 errors of the end run's
// noise need 19 × (3 × 0.0018 / 0.044)² ≈ 0.28 measured strain: the run is priced at that (the
// sign cost adds the transient and min_strain), not at its full rel_tol's strain.
TEST(Refinement, ASignStopRunAtTheBoundIsPricedAtTheStrainItsSignIsPredictedToNeed) {
  MuPAnalysis a;
  a.mu_p = 0;
  a.S_values = {2000};
  a.crossovers.isostatic.samples = {{2000, 2.06e-5, 0.0678, 0.0018, 0, 0, 2.43e-5},
                                    {2000, 1.32e-4, 0.128, 0.0026, 0, 0, 1.26e-4},
                                    {2000, 1.02e-3, 0.25, 0.003, 0, 0, 1e-3}};
  CampaignAnalysis c;
  c.by_mu_p.push_back(a);
  std::vector<ExistingPoint> existing;
  for (double I : {2.43e-5, 1.26e-4, 1e-3}) {
    ExistingPoint p{0, 2000, I, "", "run" + std::to_string(I), false, true, 0.033, true};
    p.strain = p.max_strain = 20;
    p.measuring_start_strain = 1.03;
    existing.push_back(p);
  }
  sched::RefineSpec s = spec(0.1, 100);
  s.I_bounds = {1e-5, 0.3};
  const RunCost full = [](double, double, double, std::uint64_t, double) { return 5.4; };
  double asked = 0;
  const SignStopCost at_sign = [&](double, double, double I, std::uint64_t, double,
                                   double measured) {
    EXPECT_EQ(I, 1e-5);
    asked = measured;
    return 0.5 + 0.1 * measured;
  };
  RefinementDecision decision = decide_refinement(s, c, existing, 0, full, nullptr, at_sign);
  ASSERT_EQ(decision.runs.size(), 1u);
  const Proposal& bound = decision.runs[0];
  EXPECT_EQ(bound.I, 1e-5);
  EXPECT_EQ(bound.sign_stop, engine::kSignStopDZBulk);
  // g at the bound on the slope through the two lowest runs, and 3 of the end's errors there
  const double slope = (0.128 - 0.0678) / std::log(1.32e-4 / 2.06e-5);
  const double g_there = 0.0678 - slope * std::log(2.06e-5 / 1e-5);
  EXPECT_NEAR(asked, (20 - 1.03) * std::pow(3 * 0.0018 / g_there, 2), 1e-3);
  EXPECT_NEAR(bound.predicted_core_hours, 0.5 + 0.1 * asked, 1e-12);
  EXPECT_NE(bound.reason.find("; priced for its sign: "), std::string::npos) << bound.reason;
  // Never above the full run's price, and without a sign cost, the full run's.
  decision =
      decide_refinement(s, c, existing, 0, full, nullptr,
                        [](double, double, double, std::uint64_t, double, double) { return 9.0; });
  EXPECT_EQ(decision.runs.at(0).predicted_core_hours, 5.4);
  EXPECT_EQ(decision.runs[0].reason.find("priced for its sign"), std::string::npos);
  decision = decide_refinement(s, c, existing, 0, full);
  EXPECT_EQ(decision.runs.at(0).predicted_core_hours, 5.4);
  // Within what is left only at the sign's price: 5.4 does not fit in 4.8, 0.53 does.
  EXPECT_EQ(decide_refinement(s, c, existing, 95.2, full).runs.size(), 0u);
  EXPECT_EQ(decide_refinement(s, c, existing, 95.2, full, nullptr, at_sign).runs.size(), 1u);
}

// A fit stalled at the lower I bound whose run there crossed its overlap bound (μc at μp 0.4,
// S 20 in isostatic_refine: 0.00334 against 0.003): the column's lowest run that reached its
// max_strain goes on, its measured strain 2 (error/tolerance)² times; the run at the bound
// itself where it can go on; stalled, saying why, where none can or more strain is not priced.
TEST(Refinement, AFitStalledAtTheBoundTakesItsLowestRunThatCanGoOnToMoreStrain) {
  CampaignAnalysis c = mu_c_at_S_100();
  c.by_mu_p[0].mu_per_S[0].fit.mu_c.error = 0.00334;
  sched::RefineSpec s = mu_c_target();
  s.max_strain = 80;
  const RunCost cost = [](double, double, double I, std::uint64_t, double) { return 1e-3 / I; };
  const auto run = [](const char* id, double I, double strain, bool continuable) {
    ExistingPoint p{0.4, 100, I, "", id, true, true, 0.02, true};
    p.strain = strain;
    p.measuring_start_strain = 2;
    p.max_strain = 20;
    p.continuable = continuable;
    p.checkpointed = true;
    return p;
  };
  std::vector<ExistingPoint> existing{run("bound", 0.001, 4.7, false), run("next", 0.003, 20, true),
                                      run("higher", 0.01, 20, true)};
  auto decision = decide_refinement(s, c, existing, 0, cost, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  const Proposal& more = decision.runs[0];
  EXPECT_EQ(more.target, "mu_c");
  EXPECT_EQ(more.continues_run, "next");
  EXPECT_EQ(more.I, 0.003);
  // 2 (0.00334/0.003)² = 2.48 times its measured 18 strain from strain 2: 46.6, a whole 47.
  EXPECT_EQ(more.max_strain, 47);
  EXPECT_EQ(more.bracket_lo, 0.003);
  EXPECT_EQ(more.bracket_hi, 0.003);
  EXPECT_NEAR(more.predicted_core_hours, 0.05 * (47 - 20), 1e-12);
  EXPECT_EQ(more_strain_of(more.reason), 47);
  EXPECT_NE(more.reason.find("more strain is not to be had there; so its run at I 0.003 goes on"),
            std::string::npos)
      << more.reason;

  // The run at the bound reached its max_strain: it is the one that goes on.
  existing[0] = run("bound", 0.001, 20, true);
  decision = decide_refinement(s, c, existing, 0, cost, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_EQ(decision.runs[0].continues_run, "bound");
  EXPECT_NE(decision.runs[0].reason.find("reached its max_strain without converging; so its run"),
            std::string::npos)
      << decision.runs[0].reason;
  // A run left out of the analysis does not go on; the next one does.
  existing[0].left_out = "localized";
  decision = decide_refinement(s, c, existing, 0, cost, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  EXPECT_EQ(decision.runs[0].continues_run, "next");

  // None can go on, or more strain is not priced or capped at 0: stalled as before.
  for (auto& p : existing) p.continuable = false;
  decision = decide_refinement(s, c, existing, 0, cost, kPerStrain);
  EXPECT_TRUE(decision.runs.empty());
  EXPECT_EQ(decision.columns[0].state, "stalled");
  EXPECT_NE(decision.columns[0].reason.find("no run of the column can go on to more strain"),
            std::string::npos)
      << decision.columns[0].reason;
  for (auto& p : existing) p.continuable = true;
  s.max_strain = 0;
  decision = decide_refinement(s, c, existing, 0, cost, kPerStrain);
  EXPECT_TRUE(decision.runs.empty());
  s.max_strain = 80;
  decision = decide_refinement(s, c, existing, 0, cost);
  EXPECT_TRUE(decision.runs.empty());
  EXPECT_EQ(decision.columns[0].state, "stalled");
  // Met: nothing goes on.
  c.by_mu_p[0].mu_per_S[0].fit.mu_c.error = 0.0029;
  decision = decide_refinement(s, c, existing, 0, cost, kPerStrain);
  EXPECT_TRUE(decision.runs.empty());
  EXPECT_TRUE(decision.all_met());
}

}  // namespace
}  // namespace granular::analysis

namespace granular::analysis {
namespace {

// isostatic_stiff's μp 0, S 1000 column at this session's start: δZ_bulk −0.0027 ± 0.0025 at
// measured I 4.0531e-5 (ε = I_err/I 19 %: 9.5 measured strain of an intermittent flow), +0.031 at
// 1.02e-4 (ε 9 %): I* 4.36e-5 ± 19 %, nearly all of it the lower run's ε (t 0.08). A secant step
// at a quarter of the bracket would pair with that run, ε 16 % interpolated there: ±12 % at
// best. So not another run but more strain on the lower run, 2 (19/10)² = 7.3 times its
// measured strain: from strain 10.5, max_strain 80 (refine.max_strain).
struct MeasuredINoiseColumn {
  CampaignAnalysis analysis;
  std::vector<ExistingPoint> existing;
  MeasuredINoiseColumn(double epsilon_scale = 1) {
    MuPAnalysis a;
    a.mu_p = 0;
    a.S_values = {1000};
    struct Run {
      const char* id;
      double target, I, I_error, g, g_error, start;
    };
    for (const Run& r : {Run{"3.62e-5", 3.62e-5, 3.424e-5, 5.546e-6, -0.0045, 0.00227, 5.32},
                         Run{"4.5e-5", 4.5e-5, 4.0529e-5, 4.725e-6, -0.00136, 0.00198, 1.4},
                         Run{"5.11e-5", 5.11e-5, 4.0531e-5, 7.806e-6, -0.00266, 0.00249, 10.5},
                         Run{"9.9e-5", 9.9e-5, 1.02e-4, 9.235e-6, 0.031, 0.00197, 3.8},
                         Run{"1e-3", 1e-3, 9.897e-4, 4.627e-5, 0.215, 0.00375, 9.56}}) {
      a.crossovers.isostatic.samples.push_back(
          {1000, r.I, r.g, r.g_error, 0, r.I_error * epsilon_scale, r.target});
      ExistingPoint p{0, 1000, r.target, "", r.id, true, true, 0.0333, true};
      p.strain = p.max_strain = 20;
      p.measuring_start_strain = r.start;
      p.continuable = p.checkpointed = true;
      existing.push_back(p);
    }
    analysis.by_mu_p.push_back(a);
  }
};

TEST(Refinement, ACrossingWhoseErrorIsTheMeasuredINoiseTakesItsRunOnToMoreStrain) {
  const MeasuredINoiseColumn column;
  sched::RefineSpec s = noisy_spec(80);
  RefinementDecision decision =
      decide_refinement(s, column.analysis, column.existing, 0, kCheapHighI, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u) << decision.columns[0].reason;
  const Proposal& more = decision.runs[0];
  EXPECT_EQ(more.continues_run, "5.11e-5");
  EXPECT_EQ(more.max_strain, 80);
  EXPECT_NE(more.reason.find("measure I to +- 19.3 % and 9.05 %"), std::string::npos)
      << more.reason;
  EXPECT_NE(more.reason.find("the measured I's noise sets the error"), std::string::npos);

  // Below the cap it asks 2 (now/precision)² times the measured strain, a whole strain.
  s.max_strain = 200;
  decision = decide_refinement(s, column.analysis, column.existing, 0, kCheapHighI, kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u);
  const double now = decision.columns[0].now;
  EXPECT_NEAR(now, 0.191, 0.002);
  EXPECT_EQ(decision.runs[0].max_strain, std::ceil(10.5 + 2 * (now / 0.1) * (now / 0.1) * 9.5));

  // Measuring I to half those errors (I* then still worse than 10 %), a run in the bracket can
  // meet the precision: the secant step, as before.
  const MeasuredINoiseColumn quieter(0.5);
  decision = decide_refinement(noisy_spec(80), quieter.analysis, quieter.existing, 0, kCheapHighI,
                               kPerStrain);
  ASSERT_EQ(decision.runs.size(), 1u) << decision.columns[0].reason;
  EXPECT_GT(decision.columns[0].now, 0.1);
  EXPECT_TRUE(decision.runs[0].continues_run.empty());
  EXPECT_NE(decision.runs[0].reason.find("secant step in the bracket [4.05e-05, 0.000102]"),
            std::string::npos)
      << decision.runs[0].reason;
}

}  // namespace
}  // namespace granular::analysis
