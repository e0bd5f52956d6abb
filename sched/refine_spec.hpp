#pragma once
// What an adaptive campaign refines toward (the sweep file's "refine" section, issue 25): a
// budget, targets and the bounds new runs stay within. Plain values, shared by the sweep parser
// (sweeps/, which reads them) and the refinement policy (analysis/refinement.hpp, which acts on
// them); neither layer may use the other, so the vocabulary sits below both.
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace granular::sched {

// The crossings of the phase diagram a target may locate: the names GET /crossovers uses.
inline constexpr const char* kRefineLines[] = {"isostatic", "dEk_eq_dEp", "dEp_eq_dEg",
                                               "gamma_tails", "mu_eq_2muc"};
// The fitted quantities a target may pin: μc and δZ₀ per S, α per μp.
inline constexpr const char* kRefineFits[] = {"mu_c", "alpha", "dZ0"};

struct RefineTarget {
  enum class Kind { line, fit };
  Kind kind = Kind::line;
  std::string name;  // one of kRefineLines (line) or kRefineFits (fit)
  // line: the relative precision I_err/I* wanted at every S; fit: the absolute error wanted.
  double tolerance = 0;
};

struct RefineSpec {
  double budget_core_hours = 0;  // the whole campaign, grid included, as the cost model counts it
  std::vector<RefineTarget> targets;
  std::pair<double, double> I_bounds;                 // new runs keep lo <= I <= hi
  std::optional<std::pair<double, double>> S_bounds;  // none: no S is added
};

}  // namespace granular::sched
