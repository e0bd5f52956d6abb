#pragma once
// The refinement policy (issue 25): from a campaign's analysis, which runs to add next so that
// its targets (sched/refine_spec.hpp: crossings to a relative precision in I*, fits to an error)
// are met within its budget. Pure: the analysis, the runs that exist and a cost function in, the
// decision out; no SQL, threads or clock. The same inputs give the same decision, so a campaign
// resumed from the same store state decides the same runs (the store dedups them by id). The
// steps at one column are analysis/refinement_steps.cpp; refinement.cpp assembles the decision.
//
// Per target and per column (μp, S) of the campaign's runs (`existing`: a column whose runs the
// analysis could not use is not met, and a fit there has an infinite error):
// - a crossing g = 0 (g the compared quantity /crossovers locates, CrossoverLine::samples):
//   * no sign change yet: extend I past the end whose |g| is smaller, 25 % beyond the zero
//     predicted there (one step between a factor 2 and 10): on the line's shape, known a priori
//     (isostatic: g ∝ (I/I*)^0.47 − 1, solved from the end run and its neighbour), else on the
//     slope in ln I of those two runs, else on the chord through the column's two ends
//     (analysis/refinement_extension.hpp); from a single run, the cheaper of ×√10 and ÷√10
//     (cheapest informative point first). Stalled at the bounds, and where g is at zero within
//     2σ at that end and so flat toward its neighbour that a crossing beyond could be located to
//     no better than the precision: σ_g / (√2 × the steepest slope in ln I the two runs allow,
//     their slope + 2σ) exceeds it; a run beyond, as noisy, would not help (less noise would).
//   * a sign change: met when I_err/I* ≤ precision (locate_crossing's I_err, as /crossovers);
//     else a safeguarded secant step in ln I (the interpolated I*, kept within the middle half
//     of the bracket; the bracket's midpoint when the step is poorly resolved). Stalled once the
//     bracket is narrower than the precision itself, or once g changes sign more than once
//     among the runs: the error is then the runs' noise, which more strain would reduce, not
//     another point.
//   * stalled on the runs' noise (either way above), with a ContinuationCost and
//     spec.max_strain > 0: the noisiest run goes on to a larger max_strain instead
//     (refinement_steps.hpp more_strain_on_run), priced from where it goes on.
// - a fit (μc and δZ₀ per S, α per μp): met when its error ≤ the target; else a run at the
//   lowest I of the column ÷√10 (α: at the S where that run is cheapest). At the lower I bound
//   (μc, δZ₀) the error is the lowest runs' noise: the same I again with half the rel_tol of the
//   tightest run there, warm-started from it where the section asks (about 4× its strain, so
//   about half its error), down to rel_tol 0.0025; stalled once the run there ended without
//   converging (at its max_strain or its overlap bound) or has that finest tolerance (α:
//   stalled at the bound).
// A proposed I is rounded to 3 significant digits (stable, readable run ids); one that would
// repeat a run of the column (within 0.5 %) stalls the column instead.
// Budget: the proposals, cheapest first (then target, μp, S), are admitted while the campaign's
// committed core-hours (spent + left of the runs it has) plus theirs stay within the budget.
// Then, with bounds on S, the new S values a line asks for (analysis/refinement_new_S.hpp), by
// target, μp and S, each S's runs admitted together within what is left.
// A column (μp, S) with a run still to finish (pending or running) is not decided: its targets
// are `waiting`, with no proposal, and so are the targets that read several columns (α, new S
// values) while any column waits. A column is decided only from its settled runs, so its
// decisions are the same whether they are taken the moment its own runs end (a free core while
// another column's run goes on) or once the whole campaign's have: per column the same runs
// follow from the same results, in whatever order the columns finish. (Where the budget binds,
// which column's run is admitted last can follow that order.)
// Each run stops on what its target needs (sched::stopping_statistics_for; the union where
// several targets ask for the same run) and is priced so. With the section's warm_start, it
// starts from the end state of the run of its (μp, S) nearest in I that finished and was used
// (the higher I on a tie); a run at a new S starts cold. Both are said in its reason.
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "analysis/campaign_analysis.hpp"
#include "analysis/crossovers.hpp"
#include "sched/refine_spec.hpp"

namespace granular::analysis {

struct IRange {
  double lo = 0, hi = 0;
};

// One column's next step toward its target.
struct ColumnStep {
  enum class Kind { met, add, stalled };
  Kind kind = Kind::stalled;
  double I_next = 0;                      // add: the target I of the run to add
  double bracket_lo = 0, bracket_hi = 0;  // the bracket narrowed, or [end, end] extended from
  double now = std::numeric_limits<double>::infinity();  // I_err/I* (crossing) or the error (fit)
  double I_star = std::numeric_limits<double>::quiet_NaN();
  std::string reason;
  double repeated_I = 0;  // stalled because a run at this target I exists already (0: not so)
  bool at_lower_bound = false;  // a fit's step stalled with a run at the lower I bound already
  double rel_tol = 0;  // add: the run's rel_tol (0: the sweep's; a smaller one asks more strain)
  // add: an extension to the I bound, where only g's sign decides (the crossing bracketed, or
  // none within the bounds); the run stops on it where the line has a sign rule (sign_stop_for)
  bool sign_only = false;
  // sign_only: the end run extended from (its target I, else its measured I) and how many times
  // its measured strain a run at I_next needs for g's sign to be 3 errors clear, g there
  // predicted by the extension's rule and its noise the end run's (σ ∝ 1/√strain); 0: no
  // prediction (priced as a full run)
  double sign_end_I = 0;
  double sign_strain_factor = 0;
  // stalled on the runs' noise: the run whose noise sets the error, by its target I (its measured
  // I where the target is not known), and how many times its measured strain would bring the
  // error within the precision (σ ∝ 1/√strain)
  double noisy_I = 0;
  double strain_factor = 0;
  // add: not a new run but more strain on the column's run `continue_run` (at I_next), its
  // max_strain raised to continue_to_max_strain
  std::string continue_run = "";
  double continue_to_max_strain = 0;
};
const char* to_string(ColumnStep::Kind kind);

// Toward g = 0 at one S (samples: that column's; common_error as locate_crossing's). `cost_of_I`
// ranks the two directions from a single run. `existing_I`: the target I of the column's runs.
// `shape_exponent`: γ of the line's shape g = A((I/I*)^γ − 1), which an extension reads first
// (shape_exponent_of, analysis/refinement_extension.hpp); none: the end's slope in ln I.
ColumnStep crossing_step(double S, const std::vector<CrossingSample>& samples, double common_error,
                         double precision, IRange bounds,
                         const std::function<double(double I)>& cost_of_I,
                         const std::vector<double>& existing_I,
                         std::optional<double> shape_exponent = std::nullopt);

// Toward a fitted quantity's error ≤ tolerance by a lower-I run. `existing_I` as above.
ColumnStep error_step(double error_now, double tolerance, IRange bounds,
                      const std::vector<double>& existing_I);

// A run the policy adds, and why.
struct Proposal {
  std::string target;  // the target's name, e.g. "isostatic" or "mu_c"
  double mu_p = 0, S = 0, I = 0;
  double bracket_lo = 0, bracket_hi = 0;
  double predicted_core_hours = 0;
  std::string reason;
  std::uint64_t stopping_statistics = 0;  // what the run stops on (0: every statistic)
  std::string warm_start_from = "";       // the run whose end state it starts from ("": cold)
  double warm_start_I = 0;                // that run's target I
  double rel_tol = 0;  // the run's rel_tol (0: the sweep's): a run again at an I, for more strain
  int sign_stop = 0;   // ConvergenceParameters::sign_stop: it stops also once its g's sign is clear
  // More strain on a run the campaign has, not a new run: that run ("": a new run) goes on to
  // this max_strain (it keeps its own stopping rule and start).
  std::string continues_run = "";
  double max_strain = 0;
};

// Where one target stands at one column (S NaN for α, which is per μp).
struct TargetColumn {
  std::string target;
  double mu_p = 0, S = 0;
  bool met = false;
  double now = std::numeric_limits<double>::infinity();  // precision_now or error_now
  double I_star = std::numeric_limits<double>::quiet_NaN();
  // A crossing's bracket now, [I_low, I_high] (the runs either side of the sign change), and
  // I*'s error; NaN before the crossing is bracketed and for a fit.
  double I_low = std::numeric_limits<double>::quiet_NaN();
  double I_high = std::numeric_limits<double>::quiet_NaN();
  double I_err = std::numeric_limits<double>::quiet_NaN();
  std::string state;  // met, add, stalled, budget, waiting (a run of its column still to end)
  std::string reason;
};

struct RefinementDecision {
  std::vector<Proposal> runs;         // admitted, in the order decided
  std::vector<TargetColumn> columns;  // every target at every column
  bool budget_exhausted = false;      // a proposal did not fit in what is left
  std::size_t waiting = 0;            // target columns not decided: a run of theirs still to end
  bool all_met() const;
};

// A point of the campaign that already has a run (any state): proposals never repeat one.
struct ExistingPoint {
  double mu_p = 0, S = 0, I_target = 0;
  // Why the analysis does not use it (e.g. "localized"); "" if it does or it has not run.
  std::string left_out = "";
  std::string run_id = "";
  bool has_end_state = false;  // it ended converged or unconverged and kept its end state
  bool settled = true;  // it has ended (finished, failed or cancelled): not pending or running
  double rel_tol = 0;   // its stopping rule's rel_tol (0: not known)
  // It ended without converging, at its max_strain or its overlap bound: more strain is not to
  // be had there (the same run again stops where it stopped).
  bool strain_capped = false;
  // For more strain on the run itself: its strain reached, the strain it began measuring at and
  // its max_strain; `continuable`: it ended unconverged at its max_strain (the store reopens it
  // with a higher one: it goes on from its checkpoint or, without one, runs again from its
  // start), not converged, failed or at its overlap bound.
  double strain = 0, measuring_start_strain = 0, max_strain = 0;
  bool continuable = false;
  bool checkpointed = false;  // it keeps its last state: more strain goes on from there
};

// Core-hours of a run the sweep would make at (μp, S, I), stopping on `stopping_statistics`
// (ConvergenceParameters' bits) with `rel_tol` (0: the sweep's), by the cost model.
using RunCost = std::function<double(double mu_p, double S, double I,
                                     std::uint64_t stopping_statistics, double rel_tol)>;

// Core-hours of taking the campaign's run `run` on to `max_strain` (from its checkpoint, or from
// the start without one).
using ContinuationCost = std::function<double(const ExistingPoint& run, double max_strain)>;

// Core-hours of a run the sweep would make at (μp, S, I), as RunCost, that stops on its sign
// once it has measured `measured_strain` (at most the full run's).
using SignStopCost =
    std::function<double(double mu_p, double S, double I, std::uint64_t stopping_statistics,
                         double rel_tol, double measured_strain)>;

// `continuation`: how dear more strain on a run is; none: a crossing whose error is its runs'
// noise stalls (no run is continued). `sign_cost`: a sign-stop run's price at the strain its
// sign is predicted to need; none: priced as a full run.
RefinementDecision decide_refinement(const sched::RefineSpec& spec,
                                     const CampaignAnalysis& analysis,
                                     const std::vector<ExistingPoint>& existing,
                                     double committed_core_hours, const RunCost& cost,
                                     const ContinuationCost& continuation = nullptr,
                                     const SignStopCost& sign_cost = nullptr);

// "x" with 3 significant digits, as a proposed I is rounded.
double round_significant(double x, int digits = 3);

// How the reason of more strain on a run begins: "more strain (max_strain 59): ".
std::string more_strain_prefix(double max_strain);
// The max_strain a reason beginning so names; none for a reason of another form.
std::optional<double> more_strain_of(const std::string& reason);

}  // namespace granular::analysis
