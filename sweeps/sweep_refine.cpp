#include "sweeps/sweep_refine.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <string>
#include <utility>

#include "engine/schema/parameter_fields.hpp"
#include "sweeps/spelling.hpp"
#include "sweeps/sweep_values.hpp"

namespace granular::sweeps::detail {

using nlohmann::json;

namespace {

const std::string kPath = "/refine";

template <std::size_t N>
std::vector<std::string> names(const char* const (&table)[N]) {
  return {std::begin(table), std::end(table)};
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string text;
  for (const auto& name : names) text += (text.empty() ? "\"" : ", \"") + name + "\"";
  return text;
}

sched::RefineTarget read_target(const std::string& path, const json& given) {
  require_object(path, given, {"line", "precision", "fit", "error"});
  const bool is_line = given.contains("line"), is_fit = given.contains("fit");
  if (is_line == is_fit)
    throw SweepError(
        path, shown(given),
        "must name either a \"line\" (with \"precision\") or a \"fit\" (with \"error\")");
  sched::RefineTarget target;
  target.kind = is_line ? sched::RefineTarget::Kind::line : sched::RefineTarget::Kind::fit;
  const std::string name_key = is_line ? "line" : "fit",
                    tolerance_key = is_line ? "precision" : "error";
  const std::vector<std::string> known =
      is_line ? names(sched::kRefineLines) : names(sched::kRefineFits);
  const std::string name_path = child(path, name_key);
  const json& name = given[name_key];
  if (!name.is_string()) wrong_type(name_path, name, "a string");
  target.name = name.get<std::string>();
  if (std::find(known.begin(), known.end(), target.name) == known.end()) {
    std::string rule = "is not a known " + name_key + " (" + quoted_list(known) + ")";
    if (const std::string close = closest_name(target.name, known); !close.empty())
      rule += "; did you mean \"" + close + "\"?";
    throw SweepError(name_path, shown(name), rule);
  }
  const std::string other_key = is_line ? "error" : "precision";
  if (given.contains(other_key))
    throw SweepError(child(path, other_key), shown(given[other_key]),
                     "belongs to a " + std::string(is_line ? "fit" : "line") + " target; a " +
                         name_key + " takes \"" + tolerance_key + "\"");
  if (!given.contains(tolerance_key))
    throw SweepError(path, shown(given), "needs \"" + tolerance_key + "\"");
  const std::string tolerance_path = child(path, tolerance_key);
  target.tolerance = number(tolerance_path, given[tolerance_key]);
  if (!(target.tolerance > 0))
    throw SweepError(tolerance_path, shown(given[tolerance_key]), "must be > 0");
  return target;
}

// [lo, hi] of one axis, both within the parameter table's range of that axis.
std::pair<double, double> read_bounds(const std::string& path, const json& given,
                                      const std::string& axis) {
  if (!given.is_array() || given.size() != 2) wrong_type(path, given, "a pair [lo, hi]");
  const double lo = number(child(path, 0), given[0]), hi = number(child(path, 1), given[1]);
  const auto* field = engine::schema::find_parameter(axis);
  for (std::size_t k = 0; k < 2; ++k) {
    const double value = k == 0 ? lo : hi;
    if (field && !engine::schema::within_range(*field, value))
      throw SweepError(child(path, k), shown(given[k]),
                       engine::schema::range_rule(*field) + " (the range of " + axis + ")");
  }
  if (!(lo < hi)) throw SweepError(path, shown(given), "needs lo < hi");
  return {lo, hi};
}

}  // namespace

sched::RefineSpec read_refine(const json& given) {
  require_object(
      kPath, given,
      {"budget_core_hours", "targets", "bounds", "max_S_ratio", "warm_start", "max_strain"});
  sched::RefineSpec spec;
  const std::string budget_path = child(kPath, "budget_core_hours");
  if (!given.contains("budget_core_hours"))
    throw SweepError(kPath, shown(given),
                     "needs \"budget_core_hours\": the whole campaign's cap, grid included");
  spec.budget_core_hours = number(budget_path, given["budget_core_hours"]);
  if (!(spec.budget_core_hours > 0))
    throw SweepError(budget_path, shown(given["budget_core_hours"]), "must be > 0");

  const std::string targets_path = child(kPath, "targets");
  if (!given.contains("targets"))
    throw SweepError(kPath, shown(given), "needs \"targets\": what to refine toward");
  const json& targets = given["targets"];
  if (!targets.is_array()) wrong_type(targets_path, targets, "a list of targets");
  if (targets.empty()) throw SweepError(targets_path, "[]", "must not be empty");
  std::set<std::string> seen;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    spec.targets.push_back(read_target(child(targets_path, k), targets[k]));
    if (!seen.insert(spec.targets.back().name).second)
      throw SweepError(child(targets_path, k), shown(targets[k]), "names a target given before");
  }

  const std::string bounds_path = child(kPath, "bounds");
  if (!given.contains("bounds"))
    throw SweepError(kPath, shown(given),
                     "needs \"bounds\": {\"I\": [lo, hi]} (and \"S\" if S values may be added)");
  const json& bounds = given["bounds"];
  require_object(bounds_path, bounds, {"I", "S"});
  if (!bounds.contains("I")) throw SweepError(bounds_path, shown(bounds), "needs \"I\": [lo, hi]");
  spec.I_bounds = read_bounds(child(bounds_path, "I"), bounds["I"], "I");
  if (bounds.contains("S")) spec.S_bounds = read_bounds(child(bounds_path, "S"), bounds["S"], "S");
  if (given.contains("max_S_ratio")) {
    const std::string ratio_path = child(kPath, "max_S_ratio");
    const double ratio = number(ratio_path, given["max_S_ratio"]);
    if (!(ratio > 1)) throw SweepError(ratio_path, shown(given["max_S_ratio"]), "must be > 1");
    if (!spec.S_bounds)
      throw SweepError(ratio_path, shown(given["max_S_ratio"]),
                       "adds S values: needs \"bounds\": {\"S\": [lo, hi]}");
    spec.max_S_ratio = ratio;
  }
  if (given.contains("warm_start"))
    spec.warm_start = boolean(child(kPath, "warm_start"), given["warm_start"]);
  if (given.contains("max_strain")) {
    const std::string strain_path = child(kPath, "max_strain");
    spec.max_strain = number(strain_path, given["max_strain"]);
    if (!(spec.max_strain >= 0) || !std::isfinite(spec.max_strain))
      throw SweepError(strain_path, shown(given["max_strain"]),
                       "must be >= 0 (0: never more strain on a run than the sweep's max_strain)");
  } else {
    spec.max_strain = -1;  // the sweep's max_strain times kDefaultMoreStrainFactor (parse_sweep)
  }
  return spec;
}

}  // namespace granular::sweeps::detail
