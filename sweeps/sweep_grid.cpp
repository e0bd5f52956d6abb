#include "sweeps/sweep_grid.hpp"

#include <cmath>
#include <variant>

#include "sweeps/sweep_file.hpp"
#include "sweeps/sweep_values.hpp"

namespace granular::sweeps::detail {

using nlohmann::json;

// The grid's axes are the parameter table's point fields, in its order: the keys of "grid", of a
// point and of an override's "where", and the order a grid expands in (the first outermost).
const std::vector<const engine::schema::ParameterField*>& axis_fields() {
  static const std::vector<const engine::schema::ParameterField*> fields = [] {
    std::vector<const engine::schema::ParameterField*> out;
    for (const auto& field : engine::schema::parameter_fields())
      if (field.section == engine::schema::Section::point) out.push_back(&field);
    return out;
  }();
  return fields;
}

const std::vector<std::string>& axis_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> out;
    for (const auto* field : axis_fields()) out.emplace_back(field->name);
    return out;
  }();
  return keys;
}

// The axes' keys for a message, in the table's order: joined by ", ", with `last` before the
// last one (" and ": "S, I and ..."), each in quotes when `quoted`.
std::string axis_list(const std::string& last, bool quoted) {
  std::string out;
  const auto& keys = axis_keys();
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (k > 0) out += k + 1 == keys.size() ? last : ", ";
    out += quoted ? "\"" + keys[k] + "\"" : keys[k];
  }
  return out;
}

// A run's value on one axis, to set it (every axis is a real number).
double& axis_member(const engine::schema::ParameterField& axis, engine::RunParameters& run) {
  return *std::get<double*>(axis.member(run));
}

namespace {

// The values of one grid axis, each with the JSON path it came from (a generated value points
// at its axis).
struct AxisValues {
  std::vector<double> values;
  std::vector<std::string> paths;
  std::vector<std::string> texts;  // as written, "" for generated values
};

AxisValues read_axis(const std::string& path, const json& axis) {
  AxisValues out;
  if (axis.is_array()) {
    if (axis.empty()) throw SweepError(path, "[]", "must not be empty");
    if (axis.size() > static_cast<std::size_t>(kMaxAxisCount))
      throw SweepError(path, "", "has " + std::to_string(axis.size()) + " values, more than " +
                                     std::to_string(kMaxAxisCount));
    for (std::size_t k = 0; k < axis.size(); ++k) {
      out.values.push_back(number(child(path, k), axis[k]));
      out.paths.push_back(child(path, k));
      out.texts.push_back(shown(axis[k]));
    }
  } else if (axis.is_object()) {
    require_object(path, axis, {"logspace", "linspace", "count"});
    bool log = axis.contains("logspace");
    if (log == axis.contains("linspace"))
      throw SweepError(path, shown(axis),
                       log ? "must have one of \"logspace\" or \"linspace\", not both"
                           : "must have \"logspace\": [a, b] or \"linspace\": [a, b]");
    if (!axis.contains("count")) throw SweepError(path, shown(axis), "needs \"count\": n");
    const std::string range_key = log ? "logspace" : "linspace";
    const std::string range_path = child(path, range_key);
    const json& range = axis.at(range_key);
    if (!range.is_array()) wrong_type(range_path, range, "a list [a, b]");
    if (range.size() != 2) throw SweepError(range_path, shown(range), "must have exactly 2 values [a, b]");
    double a = number(child(range_path, 0), range[0]);
    double b = number(child(range_path, 1), range[1]);
    if (log) {
      if (a <= 0) throw SweepError(child(range_path, 0), shown(range[0]), "must be > 0 for logspace");
      if (b <= 0) throw SweepError(child(range_path, 1), shown(range[1]), "must be > 0 for logspace");
    }
    auto count = integer(child(path, "count"), axis.at("count"), 1, kMaxAxisCount);
    if (count > 1 && a == b)
      throw SweepError(range_path, shown(range), "needs a != b when count > 1");
    for (std::int64_t k = 0; k < count; ++k) {
      double t = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
      // Endpoints are exact; inner points: a (b/a)^t for logspace, a + (b − a) t for linspace.
      double x = k == 0 ? a : k == count - 1 ? b
                 : log  ? a * std::pow(b / a, t)
                        : a + (b - a) * t;
      out.values.push_back(x);
      out.paths.push_back(path);
      out.texts.push_back("");
    }
  } else {
    wrong_type(path, axis, "a list of numbers or {\"logspace\"|\"linspace\": [a, b], \"count\": n}");
  }
  for (std::size_t i = 0; i < out.values.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out.values[i] == out.values[j])
        throw SweepError(out.paths[i], out.texts[i].empty() ? json(out.values[i]).dump() : out.texts[i],
                         "appears twice in the axis (runs must differ)");
  return out;
}

}  // namespace

// The runs of "grid": every combination of its axes' values, the last axis fastest (S outer,
// the last axis inner); an axis left out stays at the engine's default state point.
std::vector<SourcedRun> expand_grid(const json& grid, const SourcedRun& base) {
  require_object("/grid", grid, axis_keys());
  if (grid.empty()) throw SweepError("/grid", "{}", "must not be empty: give at least one of " + axis_list());
  const engine::RunParameters defaults;
  std::vector<AxisValues> axes;
  std::size_t total = 1;
  for (const auto* field : axis_fields()) {
    const std::string axis(field->name);
    axes.push_back(grid.contains(axis) ? read_axis("/grid/" + axis, grid[axis])
                                       : AxisValues{{engine::schema::value_of(*field, defaults)}, {"/grid"}, {""}});
    total *= axes.back().values.size();
  }
  if (total > kMaxRuns)
    throw SweepError("/grid", "", "expands to " + std::to_string(total) + " runs, more than " +
                                      std::to_string(kMaxRuns));
  std::vector<SourcedRun> runs;
  runs.reserve(total);
  for (std::size_t index = 0; index < total; ++index) {
    SourcedRun run = base;
    std::size_t rest = index;
    for (std::size_t a = axes.size(); a-- > 0;) {
      const std::size_t k = rest % axes[a].values.size();
      rest /= axes[a].values.size();
      const auto& field = *axis_fields()[a];
      axis_member(field, run.parameters) = axes[a].values[k];
      run.sources[std::string(field.name)] = {axes[a].paths[k], axes[a].texts[k]};
    }
    runs.push_back(std::move(run));
  }
  return runs;
}

// The runs of "points", appended to `runs`: each point gives every axis. Returns the canonical
// points (the values as numbers).
json read_points(const json& points, const SourcedRun& base, std::vector<SourcedRun>& runs) {
  if (!points.is_array()) wrong_type("/points", points, "a list of {" + axis_list(", ", true) + "}");
  if (points.empty()) throw SweepError("/points", "[]", "must not be empty");
  if (runs.size() + points.size() > kMaxRuns)
    throw SweepError("/points", "", "the sweep has more than " + std::to_string(kMaxRuns) + " runs");
  json canonical_points = json::array();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string path = child("/points", k);
    require_object(path, points[k], axis_keys());
    SourcedRun run = base;
    json canonical_point = json::object();
    for (const auto* field : axis_fields()) {
      const std::string axis(field->name);
      if (!points[k].contains(axis))
        throw SweepError(path, shown(points[k]), "needs \"" + axis + "\" (a point gives " + axis_list(" and ") + ")");
      double& value = axis_member(*field, run.parameters);
      value = number(child(path, axis), points[k][axis]);
      run.sources[axis] = {child(path, axis), shown(points[k][axis])};
      canonical_point[axis] = value;
    }
    canonical_points.push_back(canonical_point);
    runs.push_back(std::move(run));
  }
  return canonical_points;
}

}  // namespace granular::sweeps::detail
