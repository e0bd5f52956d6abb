#include "sweeps/sweep_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <type_traits>
#include <variant>

#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "engine/statistics/convergence.hpp"
#include "sweeps/json_input.hpp"
#include "sweeps/spelling.hpp"
#include "sweeps/sweep_grid.hpp"
#include "sweeps/sweep_refine.hpp"
#include "sweeps/sweep_values.hpp"

namespace granular::sweeps {

using nlohmann::json;
// The parser's parts: one value read by its type and rule, and the grid.
using namespace detail;

namespace {

std::string format_message(const std::string& path, const std::string& value,
                           const std::string& rule) {
  return (path.empty() ? std::string("/") : path) + ": " + (value.empty() ? "" : value + " ") + rule;
}


// A name is shown in tables, terminals and file names: printable, one line, at most kMaxNameLength
// bytes. Control characters (newline, NUL, ESC of an ANSI sequence, DEL) are refused; UTF-8
// letters are not.
void check_name_in_file(const std::string& path, const std::string& name) {
  const json value = name;
  if (name.empty()) throw SweepError(path, "\"\"", "must not be empty");
  if (name.size() > kMaxNameLength)
    throw SweepError(path, shown(value), "must be at most " + std::to_string(kMaxNameLength) + " bytes long");
  for (std::size_t k = 0; k < name.size(); ++k) {
    const auto c = static_cast<unsigned char>(name[k]);
    if (c < 0x20 || c == 0x7f)
      throw SweepError(path, shown(value),
                       "must be printable: character " + std::to_string(k) + " is a control character (code " +
                           std::to_string(c) + ")");
  }
  if (name.front() == ' ' || name.back() == ' ')
    throw SweepError(path, shown(value), "must not begin or end with a space");
}

// One field of a section: its key (also the engine's ParameterError field name), how to read it
// from JSON into the run, and how to write the run's value back for the canonical definition.
struct Field {
  std::string key;
  std::function<void(const std::string&, const json&, engine::RunParameters&)> read;
  std::function<json(const engine::RunParameters&)> write;
  // The table field when it enters the canonical definition only when set (ParameterField::
  // only_when_set): a campaign stored before it existed keeps its definition.
  const engine::schema::ParameterField* only_when_set = nullptr;
  bool written(const engine::RunParameters& run) const {
    return only_when_set == nullptr || !engine::schema::left_out_at_default(*only_when_set, run);
  }
};

// The JSON reading of one table field, by its type: numbers, counts, the seed, flags. The
// ranges are the engine's (validate), checked once the whole run is read.
Field table_field(const engine::schema::ParameterField& field) {
  // Counts above kMaxCount are refused here: their conversion to int must be defined.
  constexpr std::int64_t kMaxCount = 2'000'000'000;
  auto member = field.member;
  auto const_member = field.const_member;
  return {std::string(field.name),
          [member](const std::string& path, const json& value, engine::RunParameters& run) {
            std::visit(
                [&](auto* target) {
                  using Value = std::remove_cvref_t<decltype(*target)>;
                  if constexpr (std::is_same_v<Value, double>)
                    *target = number(path, value);
                  else if constexpr (std::is_same_v<Value, int>)
                    *target = static_cast<int>(integer(path, value, 1, kMaxCount));
                  else if constexpr (std::is_same_v<Value, bool>)
                    *target = boolean(path, value);
                  else
                    *target = value.is_number_unsigned()
                                  ? value.get<std::uint64_t>()
                                  : static_cast<std::uint64_t>(
                                        integer(path, value, 0, std::numeric_limits<std::int64_t>::max()));
                },
                member(run));
          },
          [const_member](const engine::RunParameters& run) {
            return std::visit([](auto* source) { return json(*source); }, const_member(run));
          },
          field.only_when_set ? &field : nullptr};
}

// "stopping_statistics": the statistics the stopping rule must converge, by name
// (["mu"] or ["mu", "phi"]; the run holds the set as bits of kStoppingStatistics). Each name must
// be a statistic of the statistic table, and one the stopping rule checks. Written back as the
// list of names (every one when the run holds the default 0, "all").
Field stopping_statistics_field(const engine::schema::ParameterField& field) {
  using engine::statistics::kStoppingStatistics;
  std::vector<std::string> rule_names;
  for (const auto& statistic : kStoppingStatistics) rule_names.emplace_back(statistic.name);
  std::string rule_list;
  for (const auto& name : rule_names) rule_list += (rule_list.empty() ? "" : ", ") + name;
  return {std::string(field.name),
          [rule_names, rule_list](const std::string& path, const json& value, engine::RunParameters& run) {
            if (!value.is_array()) wrong_type(path, value, "a list of statistics, e.g. [\"mu\"]");
            if (value.empty()) throw SweepError(path, "[]", "must name at least one of " + rule_list);
            std::vector<std::string> statistic_keys;
            for (const auto& statistic : engine::schema::statistic_fields()) statistic_keys.emplace_back(statistic.key);
            std::uint64_t bits = 0;
            for (std::size_t k = 0; k < value.size(); ++k) {
              const std::string item_path = child(path, k);
              if (!value[k].is_string()) wrong_type(item_path, value[k], "a statistic's name");
              const std::string name = value[k].get<std::string>();
              const auto in_rule = std::find(rule_names.begin(), rule_names.end(), name);
              if (in_rule != rule_names.end()) {
                bits |= std::uint64_t{1} << (in_rule - rule_names.begin());
                continue;
              }
              if (std::find(statistic_keys.begin(), statistic_keys.end(), name) != statistic_keys.end())
                throw SweepError(item_path, shown(value[k]),
                                 "is a statistic the stopping rule does not check (it checks " + rule_list + ")");
              const std::string hint = closest_name(name, rule_names);
              throw SweepError(item_path, shown(value[k]),
                               "is not a statistic" + (hint.empty() ? " (the stopping rule checks " + rule_list + ")"
                                                                    : " (did you mean \"" + hint + "\"?)"));
            }
            // every statistic named is the default, 0
            run.convergence.stopping_statistics = bits == (std::uint64_t{1} << rule_names.size()) - 1 ? 0 : bits;
          },
          [rule_names](const engine::RunParameters& run) {
            json names = json::array();
            for (std::size_t k = 0; k < rule_names.size(); ++k)
              if (engine::statistics::stops_on(run.convergence.stopping_statistics, k)) names.push_back(rule_names[k]);
            return names;
          }};
}

// A field whose values are named (ParameterField::value_names: "wall_control":
// "pressure_feedback"): read by name, written back by name.
Field named_field(const engine::schema::ParameterField& field) {
  std::vector<std::string> names(field.value_names.begin(), field.value_names.end());
  const std::string rule = "must be one of " + engine::schema::value_names_text(field);
  auto member = field.member;
  auto const_member = field.const_member;
  return {std::string(field.name),
          [names, rule, member, &field](const std::string& path, const json& value,
                                        engine::RunParameters& run) {
            if (!value.is_string())
              wrong_type(path, value,
                         "one of the names " + engine::schema::value_names_text(field));
            const std::string name = value.get<std::string>();
            const auto code = engine::schema::named_value(field, name);
            if (!code) {
              const std::string hint = closest_name(name, names);
              throw SweepError(path, shown(value),
                               rule + (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)"));
            }
            std::visit(
                [&](auto* target) {
                  using Value = std::remove_cvref_t<decltype(*target)>;
                  *target = static_cast<Value>(*code);
                },
                member(run));
          },
          [names, const_member](const engine::RunParameters& run) {
            const double code = std::visit(
                [](auto* source) { return static_cast<double>(*source); }, const_member(run));
            const auto k = static_cast<std::size_t>(code);
            return k < names.size() ? json(names[k]) : json(code);
          },
          field.only_when_set ? &field : nullptr};
}

struct SweepSection {
  std::string key;
  std::vector<Field> fields;
};

// The sweep file's sections (system, convergence, measure), from the parameter table.
const std::vector<SweepSection>& sections() {
  static const std::vector<SweepSection> table = [] {
    using engine::schema::Section;
    std::vector<SweepSection> built;
    for (Section section : {Section::system, Section::convergence, Section::measure}) {
      SweepSection entry{std::string(engine::schema::section_name(section)), {}};
      for (const auto& field : engine::schema::parameter_fields())
        if (field.section == section)
          entry.fields.push_back(field.name == "stopping_statistics"
                                     ? stopping_statistics_field(field)
                                 : !field.value_names.empty() ? named_field(field)
                                                              : table_field(field));
      built.push_back(std::move(entry));
    }
    return built;
  }();
  return table;
}


const std::vector<std::string> kRootKeys = {"name",   "comment",     "priority", "grid",       "points",
                                            "system", "convergence", "measure",  "warm_start", "overrides",
                                            "refine"};


// The keys a section accepts: its fields'.
std::vector<std::string> field_keys(const SweepSection& section) {
  std::vector<std::string> keys;
  for (const auto& field : section.fields) keys.push_back(field.key);
  return keys;
}

// Reads the values `given` at `section_path` (keys already checked) into `run`, each value's
// source becoming its path: the sweep's own sections and each override's.
void read_section(const std::string& section_path, const json& given, const SweepSection& section,
                  engine::RunParameters& run, Sources& sources) {
  for (const auto& field : section.fields) {
    if (!given.contains(field.key)) continue;
    field.read(child(section_path, field.key), given[field.key], run);
    sources[field.key] = {child(section_path, field.key), shown(given[field.key])};
  }
}

// Section paths a ParameterError field maps to when the run's own map does not have it.
std::string section_path_of(const std::string& field) {
  for (const auto& section : sections())
    for (const auto& f : section.fields)
      if (f.key == field) return "/" + section.key + "/" + field;
  return "";
}

void validate_run(const SourcedRun& run) {
  try {
    engine::validate(run.parameters);
  } catch (const engine::ParameterError& error) {
    Source source{section_path_of(error.field()), error.value()};
    if (auto it = run.sources.find(error.field()); it != run.sources.end()) source = it->second;
    if (source.path.empty()) source.path = "/" + error.field();
    if (source.text.empty()) source.text = error.value();
    throw SweepError(source.path, source.text, error.rule());
  }
}

// One entry of "overrides": the runs it applies to, {"S": {"min": 200}} (bounds inclusive) or
// {"S": 1000} (that value), and the section values it sets on them.
struct AxisCondition {
  const engine::schema::ParameterField* axis;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

struct Override {
  std::string path;  // "/overrides/0"
  std::vector<AxisCondition> where;
  json sections;  // {"system": {...}, ...} as given, already checked key by key
};

// A grid value generated by logspace is not bit-equal to the number a user types for it, so an
// equality condition accepts a relative difference of 1e-9.
bool matches(const AxisCondition& condition, double value) {
  constexpr double kRelative = 1e-9;
  const double slack_min = std::abs(condition.min) * kRelative, slack_max = std::abs(condition.max) * kRelative;
  return value >= condition.min - slack_min && value <= condition.max + slack_max;
}

bool applies_to(const Override& entry, const engine::RunParameters& run) {
  for (const auto& condition : entry.where)
    if (!matches(condition, engine::schema::value_of(*condition.axis, run))) return false;
  return true;
}

Override read_override(const std::string& path, const json& given) {
  std::vector<std::string> keys = {"where"};
  for (const auto& section : sections()) keys.push_back(section.key);
  require_object(path, given, keys);
  Override entry{path, {}, json::object()};
  if (!given.contains("where"))
    throw SweepError(path, shown(given), "needs \"where\": the runs it applies to, e.g. {\"S\": {\"min\": 200}}");
  const std::string where_path = child(path, "where");
  const json& where = given["where"];
  require_object(where_path, where, axis_keys());
  for (const auto& [axis, condition] : where.items()) {
    const std::string axis_path = child(where_path, axis);
    AxisCondition parsed{engine::schema::find_parameter(axis)};
    if (condition.is_number()) {
      parsed.min = parsed.max = number(axis_path, condition);
    } else {
      require_object(axis_path, condition, {"min", "max"});
      if (condition.empty()) throw SweepError(axis_path, "{}", "must give \"min\", \"max\" or both");
      if (condition.contains("min")) parsed.min = number(child(axis_path, "min"), condition["min"]);
      if (condition.contains("max")) parsed.max = number(child(axis_path, "max"), condition["max"]);
      if (parsed.min > parsed.max) throw SweepError(axis_path, shown(condition), "needs min <= max");
    }
    entry.where.push_back(parsed);
  }
  bool sets_something = false;
  for (const auto& section : sections()) {
    if (!given.contains(section.key)) continue;
    require_object(child(path, section.key), given[section.key], field_keys(section));
    entry.sections[section.key] = given[section.key];
    sets_something = sets_something || !given[section.key].empty();
  }
  if (!sets_something)
    throw SweepError(path, shown(given), "sets nothing: give \"system\", \"convergence\" or \"measure\" values");
  return entry;
}

// Sets an override's values on one run, each value's source becoming the override's path.
void apply_override(const Override& entry, SourcedRun& run) {
  for (const auto& section : sections()) {
    if (entry.sections.contains(section.key))
      read_section(child(entry.path, section.key), entry.sections[section.key], section, run.parameters, run.sources);
  }
}


}  // namespace

void check_name(const std::string& path, const std::string& name) { check_name_in_file(path, name); }

SweepError::SweepError(std::string path, std::string value, std::string rule)
    : std::invalid_argument(format_message(path, value, rule)),
      path_(std::move(path)), value_(std::move(value)), rule_(std::move(rule)) {}

engine::RunParameters default_sweep_run() {
  engine::RunParameters run;  // engine defaults, then the docs/design.md §3 example's values
  run.system.grains = 500;
  run.system.height = 25;
  run.system.polydispersity = 0.2;
  run.system.restitution = 0.5;
  run.system.kt_over_kn = 0.5;
  run.system.seed = 1;
  run.convergence = {.transient_strain = 1, .min_strain = 2, .max_strain = 20, .rel_tol = 0.02};
  run.measure = {.sample_strain = 0.01, .gamma_pdf = true};
  return run;
}

std::optional<BudgetChange> budget_change(const std::string& stored_definition,
                                          const std::string& definition) {
  nlohmann::json stored = nlohmann::json::parse(stored_definition, nullptr, false);
  const nlohmann::json given = nlohmann::json::parse(definition, nullptr, false);
  const auto budget_of = [](const nlohmann::json& d) -> const nlohmann::json* {
    if (!d.is_object() || !d.contains("refine") || !d["refine"].is_object()) return nullptr;
    const auto found = d["refine"].find("budget_core_hours");
    return found != d["refine"].end() && found->is_number() ? &*found : nullptr;
  };
  const nlohmann::json *from = budget_of(stored), *to = budget_of(given);
  if (!from || !to) return std::nullopt;
  const BudgetChange change{from->get<double>(), to->get<double>()};
  if (change.from == change.to) return std::nullopt;
  stored["refine"]["budget_core_hours"] = *to;
  if (stored != given) return std::nullopt;
  return change;
}

std::string describe(const BudgetChange& change) {
  char text[96];
  std::snprintf(text, sizeof text, "refine budget changed from %.6g to %.6g core-hours", change.from,
                change.to);
  return text;
}

SweepSpec parse_sweep(std::string_view json_text, const std::string& default_name) {
  json root;
  try {
    root = parse_json(json_text);
  } catch (const JsonInputError& error) {  // too large, too deep, a duplicate key, a syntax error
    throw SweepError(error.path(), "", error.rule());
  }
  require_object("", root, kRootKeys);

  SweepSpec spec;
  json canonical = json::object();

  spec.name = default_name;
  if (root.contains("name")) {
    const json& name = root["name"];
    if (!name.is_string()) wrong_type("/name", name, "a string");
    spec.name = name.get<std::string>();
    check_name_in_file("/name", spec.name);
  } else if (!spec.name.empty()) {
    check_name_in_file("/name", spec.name);  // the file's stem
  }
  canonical["name"] = spec.name;

  if (root.contains("comment")) {
    if (!root["comment"].is_string()) wrong_type("/comment", root["comment"], "a string");
    spec.comment = root["comment"].get<std::string>();
    canonical["comment"] = spec.comment;
  }
  if (root.contains("priority"))
    spec.priority = static_cast<int>(integer("/priority", root["priority"], -1000000, 1000000));
  canonical["priority"] = spec.priority;
  if (root.contains("warm_start")) {
    const json& given = root["warm_start"];
    const char* rule = "must be \"none\", \"from_high_I\" or \"from_low_I\"";
    if (!given.is_string()) throw SweepError("/warm_start", shown(given), rule);
    const auto mode = warm_start_from_string(given.get<std::string>());
    if (!mode) throw SweepError("/warm_start", shown(given), rule);
    spec.warm_start = *mode;
    // Only when on: the definitions of cold sweeps (and so their stored campaigns) are unchanged.
    if (spec.warm_start != WarmStart::none) canonical["warm_start"] = given;
  }

  // Sections: every key known, every value of the right type; the rules are the engine's.
  engine::RunParameters base = default_sweep_run();
  Sources base_sources;
  for (const auto& section : sections()) {
    const std::string section_path = "/" + section.key;
    if (root.contains(section.key)) {
      require_object(section_path, root[section.key], field_keys(section));
      read_section(section_path, root[section.key], section, base, base_sources);
    }
    json filled = json::object();
    for (const auto& field : section.fields)
      if (field.written(base)) filled[field.key] = field.write(base);
    canonical[section.key] = filled;
  }

  if (!root.contains("grid") && !root.contains("points"))
    throw SweepError("/grid", "", "is missing: give \"grid\" (axes " + axis_list() + ") or \"points\"");

  std::vector<SourcedRun> runs;
  const SourcedRun base_run{base, base_sources};
  if (root.contains("grid")) {
    runs = expand_grid(root["grid"], base_run);
    canonical["grid"] = root["grid"];
  }
  if (root.contains("points")) canonical["points"] = read_points(root["points"], base_run, runs);

  std::vector<Override> override_entries;
  // "overrides": applied in the order given (a later entry wins), each to the runs it selects;
  // one that selects no run is a typo in its bounds and refused.
  if (root.contains("overrides")) {
    const json& overrides = root["overrides"];
    if (!overrides.is_array()) wrong_type("/overrides", overrides, "a list of {\"where\", \"system\"|...}");
    if (overrides.empty()) throw SweepError("/overrides", "[]", "must not be empty");
    for (std::size_t k = 0; k < overrides.size(); ++k) {
      const Override& entry = override_entries.emplace_back(read_override(child("/overrides", k), overrides[k]));
      std::size_t selected = 0;
      for (auto& run : runs)
        if (applies_to(entry, run.parameters)) {
          apply_override(entry, run);
          ++selected;
        }
      if (selected == 0)
        throw SweepError(child(entry.path, "where"), shown(overrides[k]["where"]), "selects no run of the sweep");
    }
    canonical["overrides"] = overrides;
  }

  // "refine": part of the definition (the same sweep is the same campaign), not of any run's
  // identity; only when given, so the definitions of fixed grids are unchanged.
  if (root.contains("refine")) {
    spec.refine = read_refine(root["refine"]);
    if (spec.refine->max_strain < 0)
      spec.refine->max_strain = sched::kDefaultMoreStrainFactor * base.convergence.max_strain;
    canonical["refine"] = root["refine"];
  }

  for (const auto& run : runs) validate_run(run);
  // Checked last, so that a nameless sweep with another mistake hears of that one first.
  if (spec.name.empty())
    throw SweepError("/name", "", "is missing: give the campaign a \"name\" (its name finds it again)");
  spec.runs.reserve(runs.size());
  for (auto& run : runs) spec.runs.push_back(run.parameters);
  spec.warm_start_sources = warm_start_sources(spec.runs, spec.warm_start);
  spec.definition = canonical.dump(2);
  spec.run_at = [base_run, override_entries](double S, double I, double mu_p) {
    SourcedRun run = base_run;
    for (const auto& [key, value] : {std::pair{"S", S}, std::pair{"I", I}, std::pair{"mu_p", mu_p}})
      axis_member(*engine::schema::find_parameter(key), run.parameters) = value;
    for (const auto& entry : override_entries)
      if (applies_to(entry, run.parameters)) apply_override(entry, run);
    validate_run(run);
    return run.parameters;
  };
  return spec;
}

SweepSpec load_sweep_file(const std::string& file_path) {
  std::string text;
  try {
    text = read_json_file(file_path);
  } catch (const JsonInputError& error) {
    throw SweepError("", "", "cannot read sweep file " + error.rule());
  }
  std::string stem = file_path;
  if (auto slash = stem.find_last_of('/'); slash != std::string::npos) stem = stem.substr(slash + 1);
  if (auto dot = stem.rfind('.'); dot != std::string::npos && dot > 0) stem = stem.substr(0, dot);
  return parse_sweep(text, stem.empty() ? "sweep" : stem);
}

std::string single_run_sweep(const engine::RunParameters& run) {
  // The same field table that reads sweep files writes the run back, so every parameter
  // round-trips through parse_sweep.
  json sweep = json::object();
  sweep["name"] = "run";
  for (const auto& section : sections()) {
    json values = json::object();
    for (const auto& field : section.fields) values[field.key] = field.write(run);
    sweep[section.key] = values;
  }
  json point = json::object();
  for (const auto* axis : axis_fields()) point[axis->name] = engine::schema::value_of(*axis, run);
  sweep["points"] = json::array({point});
  return sweep.dump();
}

}  // namespace granular::sweeps
