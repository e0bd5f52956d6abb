// The parameter rules, checked once at the boundary: each field's range from the table
// (engine/schema/parameter_fields.hpp), then the rules that tie fields together.
#include <cmath>
#include <charconv>

#include "engine/contact/restitution.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/parameters.hpp"
#include "engine/schema/parameter_fields.hpp"

namespace granular::engine {
namespace {

// The shortest text that reads back as the same double.
std::string text(double value) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  return std::string(buffer, end);
}

// The fewest samples a run may take over its longest measurement (max_strain - transient_strain).
constexpr double kMinSamplesPerRun = 8;

void require(bool rule_holds, std::string_view field, double value, const char* rule) {
  if (!rule_holds) throw ParameterError(std::string(field), text(value), rule);
}

}  // namespace

void validate(const RunParameters& p) {
  // Each field's own rule, from the table (engine/schema/parameter_fields.cpp).
  for (const schema::ParameterField& field : schema::parameter_fields()) {
    const double value = schema::value_of(field, p);
    if (schema::is_real(field)) require(std::isfinite(value), field.name, value, "must be a finite number");
    if (!schema::within_range(field, value))
      throw ParameterError(std::string(field.name), text(value), schema::range_rule(field));
  }

  // The rules that tie fields together.
  const SystemParameters& s = p.system;
  // e > 1 creates energy; a clipped linear contact needs overcritical damping for e <= e^-2.
  require(s.restitution > contact::kMinimumRestitution, "restitution", s.restitution,
          "must be > e^-2 = 0.1353 (smaller needs an overdamped contact, refused)");
  require(2 * s.bulk_margin + 2 <= s.height, "bulk_margin", s.bulk_margin,
          "must leave a bulk of at least 2 d: 2 bulk_margin + 2 <= height");
  // Periodic images must not interact twice, and the cell must hold a rough wall row.
  const double width = cell_width(s);
  require(width >= 4.0 * (1.0 + s.polydispersity + kSkin), "grains", s.grains,
          "too few for this height: the cell must be at least 4 d_max wide (raise grains or lower height)");

  // The feedback wall's gain acts on that wall only: set with ours it would change the run's id
  // and nothing else.
  require(s.wall_control == kPressureFeedbackWall ||
              s.wall_feedback_time == SystemParameters{}.wall_feedback_time,
          "wall_feedback_time", s.wall_feedback_time,
          "applies to wall_control pressure_feedback only (leave it at 1)");
  // The wall's update multiplies a force error on its contacts by 1 − dt k_wall/ζ_w per step,
  // k_wall <= 3 k_n W/d (three contacts per wall grain): at τ >= 3 dt sqrt(k_n/m) the factor
  // stays >= 0, the error relaxes without overshoot (wall_feedback.hpp; m = 1).
  if (s.wall_control == kPressureFeedbackWall) {
    const double shortest = 3 * time_step(p) * std::sqrt(p.point.stiffness);
    if (!(s.wall_feedback_time >= shortest))
      throw ParameterError("wall_feedback_time", text(s.wall_feedback_time),
                           "must be >= 3 dt sqrt(k_n/m) = " + text(shortest) +
                               " at this S and dt_fraction (a shorter one overshoots each step)");
  }

  const ConvergenceParameters& c = p.convergence;
  require(c.max_transient_strain == 0 || c.max_transient_strain >= c.transient_strain, "max_transient_strain",
          c.max_transient_strain, "must be 0 (fixed transient) or >= transient_strain");
  require(c.max_strain > c.transient_strain, "max_strain", c.max_strain, "must be > transient_strain");
  // A run that can take fewer than 8 samples measures nothing its stopping rule could judge
  // (it needs 20 independent ones, statistics/convergence.hpp): a typo in sample_strain.
  const double sample = p.measure.sample_strain;
  // (1e-9: a window written 0.06 - 0.02 is 8 samples of 0.005, not 7.99999.)
  require(kMinSamplesPerRun * sample <= (c.max_strain - c.transient_strain) * (1 + 1e-9), "sample_strain", sample,
          "must be <= (max_strain - transient_strain) / 8: a run takes at least 8 samples");
}

}  // namespace granular::engine
