#pragma once
// The one table of run parameters: name, section, unit, range, and what each field affects.
// validate(), the run identity, the checkpoint's field list, the prepared-packing key and its
// check, the store's columns, the sweep file's sections, the CLI flags and the JSON/CSV output
// all walk this table, so adding a parameter is one line here plus its member in
// engine/parameters.hpp (which holds the default) and its physics.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "engine/parameters.hpp"

namespace granular::engine::schema {

// Where a field lives in RunParameters and in the sweep file: `point` fields are the grid's
// axes (S, I, mu_p); the others are the sweep file's sections of the same name.
enum class Section { point, system, convergence, measure };
std::string_view section_name(Section section);

// A reference to the field's member, typed: real numbers, counts, the seed, on/off flags; and
// the same for reading a const RunParameters.
using ValueRef = std::variant<double*, int*, std::uint64_t*, bool*>;
using ConstValueRef = std::variant<const double*, const int*, const std::uint64_t*, const bool*>;

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

struct ParameterField {
  std::string_view name;  // snake_case: sweep key, store column, ParameterError field, flag (with -)
  Section section;
  std::string_view unit;  // in d, m, P units; "" when dimensionless
  std::string_view help;  // one line, for --help and the README
  // The allowed range (real numbers must also be finite); kUnbounded where there is none.
  double minimum, maximum;
  bool minimum_inclusive, maximum_inclusive;
  std::string_view why;  // appended to the range rule, e.g. "(dense flow)"
  bool preparation;      // the prepared packing depends on it (packing key and check)
  bool identity;         // part of the run identity (all but max_strain: see engine/identity.hpp)
  ValueRef (*member)(RunParameters&);                   // the member, to set it
  ConstValueRef (*const_member)(const RunParameters&);  // the same member, to read it
  // Added after runs and campaigns were stored: the field enters the run identity (engine/
  // identity.cpp) and the sweep's canonical definition (sweeps/sweep_file.cpp) only when set
  // (not its default, RunParameters{}'s: 0 for all but wall_feedback_time), so that what was
  // stored before keeps its id and its definition.
  bool only_when_set = false;
  // A field whose values are named (wall_control: 0 "inertial", 1 "pressure_feedback"): value k
  // is value_names[k]. The sweep file and the flags take and write the names; the run identity,
  // the store and the checkpoint hold the number. Empty for a plain number.
  std::span<const std::string_view> value_names = {};
};

// The names of SystemParameters::wall_control's values (kInertialWall, kPressureFeedbackWall).
inline constexpr std::array<std::string_view, 2> kWallControlNames = {"inertial",
                                                                      "pressure_feedback"};

// The names of ConvergenceParameters::sign_stop's values (kSignStopNone, kSignStopDZBulk).
inline constexpr std::array<std::string_view, 2> kSignStopNames = {"none", "dZ_bulk"};

// Every parameter, in the order of the identity text and the checkpoint.
std::span<const ParameterField> parameter_fields();
const ParameterField* find_parameter(std::string_view name);

// Whether the field holds a real number (the others are counts, the seed and flags).
bool is_real(const ParameterField& field);
// The field's value in `parameters` (the seed converted to double; exact below 2^53).
double value_of(const ParameterField& field, const RunParameters& parameters);
// The range rule in words: "must be > 0", "must be in (0, 0.1] (at least 10 steps per contact)".
std::string range_rule(const ParameterField& field);
// Whether the field is left out of the run identity and the sweep's definition: an only_when_set
// field at its default.
bool left_out_at_default(const ParameterField& field, const RunParameters& parameters);
// Whether `value` keeps the field's range rule (and is finite for real fields).
bool within_range(const ParameterField& field, double value);
// A named field's value by its name (nullopt for a name it lacks), and the list of its names in
// words ("inertial, pressure_feedback") for the rule of an error.
std::optional<int> named_value(const ParameterField& field, std::string_view name);
std::string value_names_text(const ParameterField& field);

}  // namespace granular::engine::schema
