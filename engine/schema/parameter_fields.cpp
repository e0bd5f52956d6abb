// The parameter table (engine/schema/parameter_fields.hpp).
#include "engine/schema/parameter_fields.hpp"

#include <array>
#include <cmath>
#include <charconv>

namespace granular::engine::schema {
namespace {

constexpr double kNone = kUnbounded;

// A field's member, as the two captureless lambdas the table holds (to set it and to read it).
#define GRANULAR_MEMBER(path)                          \
  [](RunParameters& p) -> ValueRef { return &p.path; }, \
  [](const RunParameters& p) -> ConstValueRef { return &p.path; }

// name, section, unit, help, minimum, maximum, minimum inclusive, maximum inclusive, why,
// preparation, identity, member and const_member.
constexpr std::array kFields = {
    // S ~ d / overlap under P: below 1 grains overlap by more than a diameter, no contact law
    // holds. The steps per unit strain grow as sqrt(S) / I (dt ~ t_c ~ 1/sqrt(S)): at S = 1e7
    // and I = 1e-6 a unit strain takes ~1e11 steps, the most a campaign could ever afford; a
    // larger S or smaller I (1e300, 1e-300) is a typo, refused before it reaches the planner.
    ParameterField{"S", Section::point, "P", "stiffness S = k_n / P", 1, 1e7, true, true,
                   "(softer grains overlap by a diameter; stiffer ones cost too many steps)", true, true,
                   GRANULAR_MEMBER(point.stiffness)},
    ParameterField{"I", Section::point, "", "target inertial number I = shear rate * sqrt(m/P)", 1e-6, 1, true, true,
                   "(dense flow; slower is quasi-static and costs too many steps)", false, true,
                   GRANULAR_MEMBER(point.inertial_number)},
    ParameterField{"mu_p", Section::point, "", "grain friction coefficient mu_p (0: frictionless kernel)", 0, kNone,
                   true, false, "", true, true, GRANULAR_MEMBER(point.friction)},
    ParameterField{"grains", Section::system, "", "number N of free grains", 2, 50'000'000, true, true, "", true,
                   true, GRANULAR_MEMBER(system.grains)},
    ParameterField{"height", Section::system, "d", "gap H between the wall rows, in mean diameters", 4, kNone, true,
                   false, "(gap in mean diameters)", true, true, GRANULAR_MEMBER(system.height)},
    ParameterField{"polydispersity", Section::system, "", "w: diameters uniform in [1-w, 1+w] d", 0, 0.5, true, true,
                   "", true, true, GRANULAR_MEMBER(system.polydispersity)},
    ParameterField{"restitution", Section::system, "", "restitution coefficient e of every pair", 0, 1, false, true,
                   "", true, true, GRANULAR_MEMBER(system.restitution)},
    ParameterField{"kt_over_kn", Section::system, "", "tangential over normal stiffness k_t / k_n", 0, 1, false, true,
                   "", true, true, GRANULAR_MEMBER(system.kt_over_kn)},
    ParameterField{"seed", Section::system, "", "seed of grain sizes, positions and wall roughness", 0, kNone, true,
                   false, "", true, true, GRANULAR_MEMBER(system.seed)},
    // The tangential mode is up to sqrt(1 + 2 kt/kn) <= sqrt(3) faster than the normal one: at
    // >= 10 steps per normal contact time it still gets >= 5.8 steps per contact, far inside
    // velocity Verlet's stability limit (ω dt < 2). What longer steps cost in accuracy is
    // measured in bench/accuracy_vs_cost.py (README, "How accurate").
    ParameterField{"dt_fraction", Section::system, "", "time step as a fraction of the lightest pair's contact time",
                   0, 0.1, false, true, "(at least 10 steps per contact)", true, true,
                   GRANULAR_MEMBER(system.dt_fraction)},
    ParameterField{"bulk_margin", Section::system, "d", "width next to each wall excluded from the bulk, in d", 0,
                   kNone, true, false, "", false, true, GRANULAR_MEMBER(system.bulk_margin)},
    ParameterField{"wall_mass_ratio", Section::system, "",
                   "top wall mass over the mass of its grains (delta H depends on it)", 0, kNone, false, false, "",
                   true, true, GRANULAR_MEMBER(system.wall_mass_ratio)},
    // Entered in the run identity and the sweep's definition only when not the default (0, our
    // massive wall), so that every run stored before keeps its id.
    ParameterField{"wall_control", Section::system, "",
                   "top wall's pressure control: inertial (a massive wall under P W) or pressure_feedback (no "
                   "inertia, moved each step by the pressure error)",
                   0, 1, true, true, "(0 inertial, 1 pressure_feedback)", false, true,
                   GRANULAR_MEMBER(system.wall_control), true, kWallControlNames},
    ParameterField{"wall_feedback_time", Section::system, "sqrt(m/k_n)",
                   "pressure_feedback wall: time to relax a force error on its contacts (1: the grain columns' "
                   "impedance)",
                   0, kNone, false, false, "", false, true, GRANULAR_MEMBER(system.wall_feedback_time), true},
    // Beyond one radius the centres of two grains can pass each other's: no contact law holds there.
    ParameterField{"overlap_limit", Section::system, "",
                   "validity bound: deepest contact allowed, as a fraction of the smaller radius", 0, 1, false, true,
                   "(a fraction of the smaller radius)", false, true, GRANULAR_MEMBER(system.overlap_limit)},
    ParameterField{"transient_strain", Section::convergence, "", "shear strain discarded under the braked wall before the record starts (measuring starts where the record is steady)", 0, kNone,
                   true, false, "", false, true, GRANULAR_MEMBER(convergence.transient_strain)},
    ParameterField{"max_transient_strain", Section::convergence, "",
                   "latest strain at which the steady part may begin; 0: the truncation off (measure from transient_strain on)",
                   0, kNone, true, false, "", false, true, GRANULAR_MEMBER(convergence.max_transient_strain)},
    ParameterField{"min_strain", Section::convergence, "", "measured strain before the run may stop", 0, kNone, true,
                   false, "", false, true, GRANULAR_MEMBER(convergence.min_strain)},
    // A million strain units is beyond any campaign's budget (the demo's runs stop at 12): more
    // is a typo, refused before the planner prints its cost.
    ParameterField{"max_strain", Section::convergence, "", "total strain at which the run stops unconverged", -kNone,
                   1e6, false, true, "", false, false, GRANULAR_MEMBER(convergence.max_strain)},
    ParameterField{"rel_tol", Section::convergence, "",
                   "target relative standard error of mu; 0 runs to max_strain", 0, 1, true, false,
                   "(0 runs to max_strain)", false, true, GRANULAR_MEMBER(convergence.rel_tol)},
    // Bits of statistics::kStoppingStatistics; the sweep file names them ("stopping_statistics":
    // ["mu"]). Left out of the identity text while 0 (all), so that runs stored before it existed
    // keep their ids (engine/identity.cpp); the sweep file writes its own names for it, and its
    // definitions have always listed them.
    ParameterField{"stopping_statistics", Section::convergence, "",
                   "statistics the stopping rule holds to rel_tol, bits 1 mu, 2 I, 4 phi, 8 Z, 16 dZ, 32 Ep, 64 dEk; 0: all",
                   0, 127, true, true, "(bits 1 mu, 2 I, 4 phi, 8 Z, 16 dZ, 32 Ep, 64 dEk)", false, true,
                   GRANULAR_MEMBER(convergence.stopping_statistics), true},
    // Added after runs were stored: only_when_set keeps their ids.
    ParameterField{"sign_stop", Section::convergence, "",
                   "also stop once this statistic's steady mean is 3 block errors clear of zero: none, or dZ_bulk "
                   "(a run that must show only the isostatic crossing's sign)",
                   0, 1, true, true, "(0 none, 1 dZ_bulk)", false, true, GRANULAR_MEMBER(convergence.sign_stop), true,
                   kSignStopNames},
    // Each sample is a row of the run's stored series: 1e-6 is a million rows per unit strain
    // (finer only fills the store). validate() also asks for at least 8 samples per run.
    ParameterField{"sample_strain", Section::measure, "", "strain between two samples", 1e-6, kNone, true, false,
                   "(finer samples only fill the store)", false, true, GRANULAR_MEMBER(measure.sample_strain)},
    ParameterField{"gamma_pdf", Section::measure, "", "measure the local shear rate Gamma (its p.d.f. and dGamma)", 0,
                   1, true, true, "", false, true, GRANULAR_MEMBER(measure.gamma_pdf)},
    ParameterField{"gamma_wide_kernels", Section::measure, "",
                   "with gamma_pdf, Gamma's spread also at kappa 1.5 d and 2 d (dGamma_kappa1p5, dGamma_kappa2)", 0, 1,
                   true, true, "(a sample's Gamma 4-5x dearer)", false, true,
                   GRANULAR_MEMBER(measure.gamma_wide_kernels), true},
    ParameterField{"gamma_mean_rate", Section::measure, "",
                   "with gamma_pdf, Gamma's spread over the record's mean bulk rate, every sample in (dGamma_mean_rate)", 0,
                   1, true, true, "", false, true, GRANULAR_MEMBER(measure.gamma_mean_rate), true},
    ParameterField{"rotational_energy", Section::measure, "",
                   "each grain's fluctuating rotational kinetic energy about the mean flow's rotation (dEk_rot)", 0,
                   1, true, true, "", false, true, GRANULAR_MEMBER(measure.rotational_energy), true},
    ParameterField{"gamma_displacement", Section::measure, "",
                   "with gamma_pdf, Gamma's spread also from each grain's displacement since the previous sample "
                   "(dGamma_displacement)",
                   0, 1, true, true, "", false, true, GRANULAR_MEMBER(measure.gamma_displacement), true},
};

#undef GRANULAR_MEMBER

// The shortest text that reads back as the same double.
std::string number_text(double value) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  return std::string(buffer, end);
}

}  // namespace

std::string_view section_name(Section section) {
  switch (section) {
    case Section::point: return "point";
    case Section::system: return "system";
    case Section::convergence: return "convergence";
    case Section::measure: return "measure";
  }
  return "point";
}

std::span<const ParameterField> parameter_fields() { return kFields; }

const ParameterField* find_parameter(std::string_view name) {
  for (const ParameterField& field : kFields)
    if (field.name == name) return &field;
  return nullptr;
}

bool is_real(const ParameterField& field) {
  RunParameters probe;
  return std::holds_alternative<double*>(field.member(probe));
}

double value_of(const ParameterField& field, const RunParameters& parameters) {
  return std::visit([](auto* member) { return static_cast<double>(*member); }, field.const_member(parameters));
}

std::string range_rule(const ParameterField& field) {
  const bool has_minimum = std::isfinite(field.minimum), has_maximum = std::isfinite(field.maximum);
  std::string rule;
  if (has_minimum && has_maximum) {
    rule = "must be in " + std::string(field.minimum_inclusive ? "[" : "(") + number_text(field.minimum) + ", " +
           number_text(field.maximum) + (field.maximum_inclusive ? "]" : ")");
  } else if (has_minimum) {
    rule = std::string("must be ") + (field.minimum_inclusive ? ">= " : "> ") + number_text(field.minimum);
  } else if (has_maximum) {
    rule = std::string("must be ") + (field.maximum_inclusive ? "<= " : "< ") + number_text(field.maximum);
  } else {
    rule = "must be a finite number";
  }
  if (!field.why.empty()) rule.append(" ").append(field.why);
  return rule;
}

bool within_range(const ParameterField& field, double value) {
  if (std::isnan(value)) return false;
  const bool above = field.minimum_inclusive ? value >= field.minimum : value > field.minimum;
  const bool below = field.maximum_inclusive ? value <= field.maximum : value < field.maximum;
  return above && below;
}

bool left_out_at_default(const ParameterField& field, const RunParameters& parameters) {
  return field.only_when_set && value_of(field, parameters) == value_of(field, RunParameters{});
}

std::optional<int> named_value(const ParameterField& field, std::string_view name) {
  for (std::size_t k = 0; k < field.value_names.size(); ++k)
    if (field.value_names[k] == name) return static_cast<int>(k);
  return std::nullopt;
}

std::string value_names_text(const ParameterField& field) {
  std::string text;
  for (std::string_view name : field.value_names) text.append(text.empty() ? "" : ", ").append(name);
  return text;
}

}  // namespace granular::engine::schema
