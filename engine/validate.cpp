// The parameter rules, checked once at the boundary (engine/parameters.hpp).
#include <cmath>
#include <sstream>

#include "engine/contact/restitution.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/parameters.hpp"

namespace granular::engine {
namespace {

std::string text(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

void require(bool rule_holds, const char* field, double value, const char* rule) {
  if (!rule_holds) throw ParameterError(field, text(value), rule);
}

void finite_positive(const char* field, double value) {
  require(std::isfinite(value), field, value, "must be a finite number");
  require(value > 0, field, value, "must be > 0");
}

}  // namespace

void validate(const RunParameters& p) {
  finite_positive("S", p.point.stiffness);
  finite_positive("I", p.point.inertial_number);
  require(p.point.inertial_number <= 1.0, "I", p.point.inertial_number, "must be <= 1 (dense flow)");
  require(std::isfinite(p.point.friction), "mu_p", p.point.friction, "must be a finite number");
  require(p.point.friction >= 0, "mu_p", p.point.friction, "must be >= 0");

  const SystemParameters& s = p.system;
  require(s.grains >= 2, "grains", s.grains, "must be >= 2");
  require(s.grains <= 50'000'000, "grains", s.grains, "must be <= 50000000");
  require(std::isfinite(s.height), "height", s.height, "must be a finite number");
  require(s.height >= 4.0, "height", s.height, "must be >= 4 (gap in mean diameters)");
  require(std::isfinite(s.polydispersity), "polydispersity", s.polydispersity, "must be a finite number");
  require(s.polydispersity >= 0 && s.polydispersity <= 0.5, "polydispersity", s.polydispersity,
          "must be in [0, 0.5]");
  // e > 1 creates energy; a clipped linear contact needs overcritical damping for e <= e^-2.
  require(std::isfinite(s.restitution), "restitution", s.restitution, "must be a finite number");
  require(s.restitution > 0 && s.restitution <= 1, "restitution", s.restitution, "must be in (0, 1]");
  require(s.restitution > contact::kMinimumRestitution, "restitution", s.restitution,
          "must be > e^-2 = 0.1353 (smaller needs an overdamped contact, refused)");
  require(std::isfinite(s.kt_over_kn), "kt_over_kn", s.kt_over_kn, "must be a finite number");
  require(s.kt_over_kn > 0 && s.kt_over_kn <= 1, "kt_over_kn", s.kt_over_kn, "must be in (0, 1]");
  // The tangential mode is up to sqrt(1 + 2 kt/kn) <= sqrt(3) faster than the normal one: at
  // >= 10 steps per normal contact time it still gets >= 5.8 steps per contact, far inside
  // velocity Verlet's stability limit (ω dt < 2). What longer steps cost in accuracy is measured
  // in bench/accuracy_vs_cost.py (README, "How accurate"); the default is t_c/50.
  require(std::isfinite(s.dt_fraction), "dt_fraction", s.dt_fraction, "must be a finite number");
  require(s.dt_fraction > 0 && s.dt_fraction <= 0.1, "dt_fraction", s.dt_fraction,
          "must be in (0, 0.1] (at least 10 steps per contact)");
  require(std::isfinite(s.bulk_margin), "bulk_margin", s.bulk_margin, "must be a finite number");
  require(s.bulk_margin >= 0, "bulk_margin", s.bulk_margin, "must be >= 0");
  require(2 * s.bulk_margin + 2 <= s.height, "bulk_margin", s.bulk_margin,
          "must leave a bulk of at least 2 d: 2 bulk_margin + 2 <= height");
  finite_positive("wall_mass_ratio", s.wall_mass_ratio);
  // Beyond one radius the centres of two grains can pass each other's: no contact law holds there.
  require(std::isfinite(s.overlap_limit) && s.overlap_limit > 0 && s.overlap_limit <= 1, "overlap_limit",
          s.overlap_limit, "must be in (0, 1] (a fraction of the smaller radius)");
  // Periodic images must not interact twice, and the cell must hold a rough wall row.
  const double width = cell_width(s);
  require(width >= 4.0 * (1.0 + s.polydispersity + kSkin), "grains", s.grains,
          "too few for this height: the cell must be at least 4 d_max wide (raise grains or lower height)");

  const ConvergenceParameters& c = p.convergence;
  require(std::isfinite(c.transient_strain) && c.transient_strain >= 0, "transient_strain", c.transient_strain,
          "must be a finite number >= 0");
  require(std::isfinite(c.max_transient_strain) && c.max_transient_strain >= 0, "max_transient_strain",
          c.max_transient_strain, "must be a finite number >= 0");
  require(c.max_transient_strain == 0 || c.max_transient_strain >= c.transient_strain, "max_transient_strain",
          c.max_transient_strain, "must be 0 (fixed transient) or >= transient_strain");
  require(std::isfinite(c.min_strain) && c.min_strain >= 0, "min_strain", c.min_strain,
          "must be a finite number >= 0");
  require(std::isfinite(c.max_strain), "max_strain", c.max_strain, "must be a finite number");
  require(c.max_strain > c.transient_strain, "max_strain", c.max_strain, "must be > transient_strain");
  require(std::isfinite(c.rel_tol) && c.rel_tol >= 0 && c.rel_tol < 1, "rel_tol", c.rel_tol,
          "must be in [0, 1) (0 runs to max_strain)");

  const double sample = p.measure.sample_strain;
  require(std::isfinite(sample) && sample > 0, "sample_strain", sample, "must be a finite number > 0");
  require(sample <= c.max_strain - c.transient_strain, "sample_strain", sample,
          "must be <= max_strain - transient_strain");
}

}  // namespace granular::engine
