#pragma once
// A sweep file (docs/design.md §3) parsed, validated as a whole and expanded into runs.
//
//   {"name": "demo",
//    "grid": {"S": [100, 1000], "I": {"logspace": [0.001, 0.1], "count": 3}, "mu_p": [0, 0.4]},
//    "points": [{"S": 1e4, "I": 1e-3, "mu_p": 0.4}],          (optional, added to the grid)
//    "system": {...}, "convergence": {...}, "measure": {...},  (optional, defaults below)
//    "priority": 0, "comment": "free text, e.g. the cost in core-hours",
//    "warm_start": "from_high_I",                                (optional: none, from_high_I, from_low_I)
//    "refine": {"budget_core_hours": 2, "targets": [...], "bounds": {"I": [lo, hi], "S": [lo, hi]}}}
//                                                                 (optional: sweeps/sweep_refine.hpp)
//
// Nothing runs before the whole file has passed: every value is checked for its type and its
// rule, every expanded run passes engine::validate(), and the first broken rule is reported as
// "<JSON pointer>: <value> <rule>", e.g. "/grid/S/1: -5 must be > 0".
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/parameters.hpp"
#include "sched/refine_spec.hpp"
#include "sweeps/warm_start_lines.hpp"

namespace granular::sweeps {

class SweepError : public std::invalid_argument {
 public:
  SweepError(std::string path, std::string value, std::string rule);
  const std::string& path() const { return path_; }    // JSON pointer, "" for the whole file
  const std::string& value() const { return value_; }  // the offending value as JSON text
  const std::string& rule() const { return rule_; }

 private:
  std::string path_, value_, rule_;
};

// Defaults of a sweep file: the values of the docs/design.md §3 example where it gives them (a small
// cell, moderate strains), the engine's defaults otherwise.
engine::RunParameters default_sweep_run();

struct SweepSpec {
  std::string name;
  std::string comment;
  int priority = 0;                         // higher runs first when the scheduler orders by it
  std::vector<engine::RunParameters> runs;  // grid (S outer, I, mu_p inner), then points
  std::string definition;                   // canonical JSON (defaults filled in) for the store
  // "warm_start" (default none): one entry per run, the index in `runs` of the run it starts
  // from (sweeps/warm_start_lines.hpp); all none for cold starts.
  WarmStart warm_start = WarmStart::none;
  std::vector<std::optional<std::size_t>> warm_start_sources;
  // "refine" (issue 25): the targets the planner adds runs toward, within the budget; none for a
  // fixed grid.
  std::optional<sched::RefineSpec> refine;
  // The run this sweep makes at a point (S, I, μp) that is not on its grid: the sections and the
  // overrides that select it, as a grid run there would have; what a refined run is. Throws
  // SweepError if that run breaks a rule.
  std::function<engine::RunParameters(double S, double I, double mu_p)> run_at;
};

// `default_name` is used when the file has no "name" (e.g. the file's stem); "": the sweep must
// have one (over HTTP there is no file to name it after). The text is read by parse_json()
// (sweeps/json_input.hpp): its size, depth and duplicate-key refusals are SweepErrors too.
SweepSpec parse_sweep(std::string_view json_text, const std::string& default_name = "sweep");

// Reads (read_json_file: at most kMaxJsonBytes, regular files and pipes only) and parses a
// file; unreadable files are a SweepError with an empty path.
SweepSpec load_sweep_file(const std::string& file_path);

// A sweep file describing exactly this one run ("points" with one point, every section in
// full): what a remote worker receives; parse_sweep() of it gives the run back bit-exactly.
std::string single_run_sweep(const engine::RunParameters& run);

// Two definitions (canonical, as SweepSpec::definition) of a refined campaign that differ only in
// refine.budget_core_hours: the stored one's budget and the given one's. None where the budgets
// are the same, for any other difference, or where either is not a refined sweep. What
// submit_campaign lets a resume change.
struct BudgetChange {
  double from = 0, to = 0;
};
std::optional<BudgetChange> budget_change(const std::string& stored_definition,
                                          const std::string& definition);
// "refine budget changed from 20 to 30 core-hours", as `run` and `serve --sweep` say it.
std::string describe(const BudgetChange& change);

// Limits that keep a typo (count 1e9) from filling the disk.
inline constexpr int kMaxAxisCount = 1000;
inline constexpr std::size_t kMaxRuns = 100000;
// A campaign's name is a table cell and a command-line argument: printable, one line, short.
inline constexpr std::size_t kMaxNameLength = 100;
// Throws SweepError at `path` unless `name` is such a name (not empty, at most kMaxNameLength
// bytes, no control character, no space at either end); also for a worker's name.
void check_name(const std::string& path, const std::string& name);

}  // namespace granular::sweeps
