#pragma once
// What an adaptive campaign refines toward (the sweep file's "refine" section, issue 25): a
// budget, targets and the bounds new runs stay within. Plain values, shared by the sweep parser
// (sweeps/, which reads them) and the refinement policy (analysis/refinement.hpp, which acts on
// them); neither layer may use the other, so the vocabulary sits below both.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/statistics/convergence.hpp"

namespace granular::sched {

// The crossings of the phase diagram a target may locate: the names GET /crossovers uses.
inline constexpr const char* kRefineLines[] = {"isostatic", "dEk_eq_dEp", "dEp_eq_dEg",
                                               "gamma_tails", "mu_eq_2muc"};
// The fitted quantities a target may pin: μc and δZ₀ per S, α per μp.
inline constexpr const char* kRefineFits[] = {"mu_c", "alpha", "dZ0"};

// What a run added for a target stops on (its stopping_statistics): the statistics of the
// stopping rule (engine::statistics::kStoppingStatistics) that the target's quantity is made
// of, so that the run does not go on for statistics nobody asked for. A line's I* is read on
// the measured I, so a line holds I too; a fit reads its quantity (μ(I) is fitted on μ alone,
// as paper_mu_of_I.json's runs stop). Where the quantity is not in the rule's set, its nearest:
// δZ (every grain) for the δZ_bulk the fits and the isostatic line use; E_p for δE_p (its
// spread in time); I alone where nothing the rule holds measures it (δE_g from H's spread, the
// Γ̇ p.d.f.'s tail).
struct TargetStatistics {
  std::string_view target;
  std::array<std::string_view, 3> statistics;  // "" pads
};
inline constexpr TargetStatistics kTargetStatistics[] = {
    {"isostatic", {"dZ", "I", ""}},  {"dEk_eq_dEp", {"dEk", "Ep", "I"}},
    {"dEp_eq_dEg", {"Ep", "I", ""}}, {"gamma_tails", {"I", "", ""}},
    {"mu_eq_2muc", {"mu", "I", ""}}, {"mu_c", {"mu", "", ""}},
    {"alpha", {"mu", "", ""}},       {"dZ0", {"dZ", "", ""}},
};

// The stopping_statistics bits (ConvergenceParameters) of a run added for `target`; 0 (every
// statistic) for a name the table does not have.
inline std::uint64_t stopping_statistics_for(std::string_view target) {
  std::uint64_t bits = 0;
  for (const TargetStatistics& row : kTargetStatistics) {
    if (row.target != target) continue;
    for (std::string_view name : row.statistics)
      for (std::size_t k = 0; k < engine::statistics::kStoppingStatistics.size(); ++k)
        if (!name.empty() && engine::statistics::kStoppingStatistics[k].name == name)
          bits |= std::uint64_t{1} << k;
  }
  return bits;
}

struct RefineTarget {
  enum class Kind { line, fit };
  Kind kind = Kind::line;
  std::string name;  // one of kRefineLines (line) or kRefineFits (fit)
  // line: the relative precision I_err/I* wanted at every S; fit: the absolute error wanted.
  double tolerance = 0;
};

// What a run added for a line holds its statistics to, as a fraction of the line's precision
// (its rel_tol; a line not listed: the sweep's). The isostatic line's runs stop on I and δZ
// (kTargetStatistics); δZ's held error is absolute (scale floor 1) and, at 0.03, far above its
// noise (about 0.005 at 20 strain and N 500), so I's error alone decides when such a run stops.
// I* carries its bracketing runs' I errors in quadrature (analysis/crossovers.hpp), a fraction
// x and 1 − x each, so I to a third of the precision takes at most a third of it and leaves 94 %
// (√(1 − 1/9)) to g's noise and the interpolation. The other lines' g are held by the rule too
// (μ, E_p, δE_k), where a looser tolerance would widen the crossing itself: they keep the
// sweep's.
struct TargetRelTol {
  std::string_view target;
  double of_precision;
};
inline constexpr TargetRelTol kTargetRelTol[] = {{"isostatic", 1.0 / 3}};

// The rel_tol of a run added for `target` at its precision (0: the sweep's).
inline double rel_tol_for(std::string_view target, double precision) {
  for (const TargetRelTol& row : kTargetRelTol)
    if (row.target == target) return row.of_precision * precision;
  return 0;
}

// The statistic whose sign alone a line's run at the edge of the I bounds must show
// (ConvergenceParameters::sign_stop; a line not listed: none). An extension to the bound
// (analysis/refinement_steps.cpp) either brackets the crossing or rules it out within the
// bounds; either way its sign decides, and a run 3 errors clear of zero stops there rather than
// at its rel_tol (bench/paper_full_refined.py, "bound_runs": 136.5 of paper_full's 365.9
// core-hours went to five such isostatic runs at I 2e-5). Only δZ_bulk, the isostatic line's g,
// has the rule.
struct TargetSignStop {
  std::string_view target;
  int sign_stop;
};
inline constexpr TargetSignStop kTargetSignStop[] = {{"isostatic", engine::kSignStopDZBulk}};

// The sign_stop of a run added for `target` at the I bound (0: none).
inline int sign_stop_for(std::string_view target) {
  for (const TargetSignStop& row : kTargetSignStop)
    if (row.target == target) return row.sign_stop;
  return engine::kSignStopNone;
}

struct RefineSpec {
  double budget_core_hours = 0;  // the whole campaign, grid included, as the cost model counts it
  std::vector<RefineTarget> targets;
  std::pair<double, double> I_bounds;                 // new runs keep lo <= I <= hi
  std::optional<std::pair<double, double>> S_bounds;  // none: no S is added
  // With S_bounds: a line's interpolation between two neighbouring S is also poor where
  // S_high/S_low exceeds this (none: only where its slope changes; analysis/refinement_new_S.hpp).
  std::optional<double> max_S_ratio;
  // An added run warm-starts from the finished run of its (S, μp) nearest in I (off by default:
  // on the one line measured the saving was nil, docs/results/warm_start.md).
  bool warm_start = false;
  // Where a crossing's error is its runs' noise, the refinement takes the noisiest run on to a
  // larger max_strain, up to this (the sweep file's refine.max_strain; by default 4 × the sweep's
  // max_strain, set by the parser; 0: never).
  double max_strain = 0;
};

// refine.max_strain's default, as a multiple of the sweep's max_strain: 4× the strain, half the
// noise.
inline constexpr double kDefaultMoreStrainFactor = 4;

}  // namespace granular::sched
