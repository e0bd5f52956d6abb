#include "engine/dynamics/cell_builder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <span>

#include "engine/contact/restitution.hpp"
#include "engine/dynamics/integrator.hpp"

namespace granular::engine {
namespace {

struct WallRow {
  std::vector<double> x, diameter;
};

// Polydisperse wall grains on one centre line, separated by random gaps between a quarter and a
// half of the smallest free grain, so free grains nest between them but cannot pass: squeezing a
// grain of diameter d through a gap g takes an overlap (d − g)/2 ≥ d/4 = half its radius with
// each wall grain, the default validity bound (overlap_bound ends the run first). The row takes
// grains until it reaches the width, and the gaps are then shrunk (never widened) to close it
// exactly. Engine ≤ 7 drew gaps in [0, d_min/2] and widened them to close the row, up to 0.56 d,
// and at S = 20 a grain passed through; the same draw shrunk instead made the walls smoother
// and, in a 20-d cell, slip 0.07-0.10 at I 0.03-0.1 (against 0.03-0.05 with these gaps:
// docs/results/steady_state.md, section 8).
WallRow rough_wall(double width, double polydispersity, Random& random) {
  const double smallest = 1.0 - polydispersity;
  const double widest_gap = 0.5 * smallest, narrowest_gap = 0.25 * smallest;
  std::vector<double> diameter, gap;
  double length = 0;
  while (length < width || diameter.size() < 2) {
    const double d = random.uniform(1.0 - polydispersity, 1.0 + polydispersity);
    const double g = random.uniform(narrowest_gap, widest_gap);
    diameter.push_back(d);
    gap.push_back(g);
    length += d + g;
  }
  double total_diameter = std::accumulate(diameter.begin(), diameter.end(), 0.0);
  // A row too narrow to hold its last grain even without gaps drops it (cells a few d wide).
  if (total_diameter > width && diameter.size() > 2) {
    diameter.pop_back();
    gap.pop_back();
    total_diameter = std::accumulate(diameter.begin(), diameter.end(), 0.0);
  }
  const double total_gap = std::accumulate(gap.begin(), gap.end(), 0.0);
  const double leftover = std::max(0.0, width - total_diameter);
  WallRow row;
  double x = 0;
  for (std::size_t k = 0; k < diameter.size(); ++k) {
    row.x.push_back(x);
    row.diameter.push_back(diameter[k]);
    const double next = diameter[(k + 1) % diameter.size()];
    const double scaled_gap = total_gap > 0 ? gap[k] * leftover / total_gap : leftover / diameter.size();
    x += 0.5 * (diameter[k] + next) + scaled_gap;
  }
  return row;
}

}  // namespace

double cell_width(const SystemParameters& system) {
  const double w = system.polydispersity;
  // ⟨d²⟩ of the uniform distribution on [1 − w, 1 + w]
  const double mean_d2 = 1.0 + w * w / 3.0;
  return system.grains * std::numbers::pi * mean_d2 / 4.0 / (kAssumedPackingFraction * (system.height - 1.0));
}

double time_step(double kn, double restitution, double lightest_reduced_mass, double dt_fraction) {
  const double zeta = contact::damping_ratio(restitution);
  const double gamma = contact::normal_damping(lightest_reduced_mass, kn, zeta);
  return dt_fraction * contact::contact_time(lightest_reduced_mass, kn, gamma);
}

namespace {

double lightest_pair_reduced_mass(std::span<const double> grain_masses) {
  std::vector<double> masses(grain_masses.begin(), grain_masses.end());
  std::partial_sort(masses.begin(), masses.begin() + std::min<std::size_t>(2, masses.size()), masses.end());
  return masses.size() >= 2 ? masses[0] * masses[1] / (masses[0] + masses[1]) : masses[0];
}

std::vector<double> grain_diameters(const SystemParameters& system, Random& random) {
  const double w = system.polydispersity;
  std::vector<double> diameter(system.grains);
  for (double& d : diameter) d = random.uniform(1.0 - w, 1.0 + w);
  return diameter;
}

std::vector<double> grain_masses(const std::vector<double>& diameters) {
  // Density such that the mean free-grain mass is 1: m_i = d_i² / ⟨d²⟩.
  double mean_d2 = 0;
  for (double d : diameters) mean_d2 += d * d;
  mean_d2 /= static_cast<double>(diameters.size());
  std::vector<double> masses;
  masses.reserve(diameters.size());
  for (double d : diameters) masses.push_back(d * d / mean_d2);
  return masses;
}

}  // namespace

double time_step(const RunParameters& p) {
  // The cell is built from Random(seed) and draws the free grains' diameters first (build_cell).
  Random random(p.system.seed);
  const std::vector<double> masses = grain_masses(grain_diameters(p.system, random));
  return time_step(p.point.stiffness, p.system.restitution, lightest_pair_reduced_mass(masses), p.system.dt_fraction);
}

void configure_dynamics(System& s, const RunParameters& p) {
  Constants& c = s.constants;
  const Bodies& b = s.bodies;
  c.kn = p.point.stiffness;
  c.kt = p.system.kt_over_kn * p.point.stiffness;
  c.friction = p.point.friction;
  c.zeta = contact::damping_ratio(p.system.restitution);
  c.overlap_limit = p.system.overlap_limit;

  double top_mass = 0;
  for (int body = s.first_top(); body < s.body_count(); ++body) top_mass += b.mass[body];
  s.top.mass = p.system.wall_mass_ratio * top_mass;

  // The lightest pair is the two lightest free grains (a wall pair has m_r = m_i, heavier).
  const double lightest = lightest_pair_reduced_mass({b.mass.data(), static_cast<std::size_t>(s.grains())});
  c.dt = time_step(c.kn, p.system.restitution, lightest, p.system.dt_fraction);

  for (std::size_t k = 0; k < s.pairs.i.size(); ++k) {
    const double m_r = contact::reduced_mass(b.inverse_mass[s.pairs.i[k]], b.inverse_mass[s.pairs.j[k]]);
    s.pairs.damping[k] = contact::normal_damping(m_r, c.kn, c.zeta);
  }
}

System build_cell(const RunParameters& p, Random& random) {
  const SystemParameters& sp = p.system;
  const double w = sp.polydispersity;
  const bool frictional = p.point.friction > 0;
  System s;
  Constants& c = s.constants;
  c.grains = sp.grains;
  c.width = cell_width(sp);
  c.pressure = 1.0;
  c.skin = kSkin;
  c.max_radius = 0.5 * (1.0 + w);
  c.overlap_limit = sp.overlap_limit;

  const std::vector<double> diameter = grain_diameters(sp, random);
  const WallRow bottom = rough_wall(c.width, w, random);
  const WallRow top = rough_wall(c.width, w, random);
  c.bottom_grains = static_cast<int>(bottom.x.size());
  c.top_grains = static_cast<int>(top.x.size());

  // Density such that the mean free-grain mass is 1: m_i = d_i² / ⟨d²⟩.
  double mean_d2 = 0;
  for (double d : diameter) mean_d2 += d * d;
  mean_d2 /= sp.grains;

  Bodies& b = s.bodies;
  b.resize(static_cast<std::size_t>(s.body_count()));
  auto set_body = [&](int body, double d, bool free) {
    b.radius[body] = 0.5 * d;
    b.mass[body] = d * d / mean_d2;
    b.inverse_mass[body] = free ? 1.0 / b.mass[body] : 0.0;
    // I = m r²/2; no rotation at all when μp = 0.
    b.inverse_inertia[body] = free && frictional ? 2.0 / (b.mass[body] * b.radius[body] * b.radius[body]) : 0.0;
  };

  // Free grains on a loose triangular lattice (rows staggered by half a column): no overlap,
  // with a small random sideways jitter.
  const double largest = 1.0 + w;
  const double pitch = largest * 1.05;
  const double row_pitch = pitch * std::sqrt(3.0) / 2.0;
  const int columns = std::max(1, static_cast<int>(std::floor(c.width / pitch)));
  const double column_pitch = c.width / columns;
  // Row mates stay apart if jitter <= (column_pitch − d_max)/2; diagonal neighbours if jitter
  // <= 0.05 d_max (see the geometry of the staggered rows with row_pitch = 0.909 d_max).
  const double jitter = std::min(0.5 * (column_pitch - largest), 0.05 * largest);
  const double first_row = largest + 0.05;
  double highest = first_row;
  for (int i = 0; i < sp.grains; ++i) {
    set_body(i, diameter[i], true);
    const int row = i / columns, column = i % columns;
    const double stagger = (row % 2) * 0.5 * column_pitch;
    b.x[i] = wrap((column + 0.5) * column_pitch + stagger + random.uniform(-jitter, jitter), c.width);
    b.y[i] = first_row + row * row_pitch;
    b.vx[i] = random.uniform(-0.1, 0.1);
    b.vy[i] = random.uniform(-0.1, 0.1);
    highest = std::max(highest, b.y[i]);
  }
  double mean_vx = 0, mean_vy = 0;
  for (int i = 0; i < sp.grains; ++i) mean_vx += b.vx[i], mean_vy += b.vy[i];
  for (int i = 0; i < sp.grains; ++i) b.vx[i] -= mean_vx / sp.grains, b.vy[i] -= mean_vy / sp.grains;

  s.bottom.y = 0.0;
  for (int k = 0; k < c.bottom_grains; ++k) {
    const int body = sp.grains + k;
    set_body(body, bottom.diameter[k], false);
    b.x[body] = bottom.x[k];
    b.y[body] = s.bottom.y;
  }
  s.top.y = highest + (1.0 + w) + 0.05;
  s.top_wall_x0 = top.x;
  for (int k = 0; k < c.top_grains; ++k) set_body(s.first_top() + k, top.diameter[k], false);
  place_wall_grains(s);
  configure_dynamics(s, p);
  return s;
}

}  // namespace granular::engine
