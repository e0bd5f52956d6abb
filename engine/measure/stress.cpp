#include "engine/measure/stress.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace granular::engine::measure {
namespace {

// Fraction of the segment from y_start to y_start + dy inside [low, high].
double fraction_inside(double y_start, double dy, double low, double high) {
  if (dy == 0) return (y_start >= low && y_start <= high) ? 1.0 : 0.0;
  const double a = std::min(y_start, y_start + dy), b = std::max(y_start, y_start + dy);
  const double overlap = std::min(b, high) - std::max(a, low);
  return overlap > 0 ? overlap / (b - a) : 0.0;
}

double slab_area(const CellGeometry& cell) {
  assert(cell.bulk_high > cell.bulk_low && cell.width > 0);
  return cell.width * (cell.bulk_high - cell.bulk_low);
}

}  // namespace

Stress contact_stress(std::span<const Contact> contacts, const GrainsView& grains,
                      const CellGeometry& cell) {
  Stress s;
  for (const Contact& c : contacts) {
    const double w = fraction_inside(grains.y[c.i], c.branch_y, cell.bulk_low, cell.bulk_high);
    if (w == 0) continue;
    // f = fn n + ft t, t = (−ny, nx)
    const double fx = c.fn * c.nx - c.ft * c.ny;
    const double fy = c.fn * c.ny + c.ft * c.nx;
    // σ_αβ += w f_α b_β
    s.xx += w * fx * c.branch_x;
    s.xy += w * fx * c.branch_y;
    s.yx += w * fy * c.branch_x;
    s.yy += w * fy * c.branch_y;
  }
  const double area = slab_area(cell);
  return Stress{s.xx / area, s.xy / area, s.yx / area, s.yy / area};
}

Stress kinetic_stress(const GrainsView& grains, const CellGeometry& cell,
                      const VelocityProfile& mean_profile) {
  Stress s;
  for (std::size_t i = 0; i < grains.y.size(); ++i) {
    if (grains.y[i] < cell.bulk_low || grains.y[i] > cell.bulk_high) continue;
    // v' = v − u(y) e_x;  σ_αβ += m v'_α v'_β
    const double vx = grains.vx[i] - profile_velocity(mean_profile, grains.y[i]);
    const double vy = grains.vy[i];
    const double m = grains.mass[i];
    s.xx += m * vx * vx;
    s.xy += m * vx * vy;
    s.yx += m * vy * vx;
    s.yy += m * vy * vy;
  }
  const double area = slab_area(cell);
  return Stress{s.xx / area, s.xy / area, s.yx / area, s.yy / area};
}

Stress bulk_stress(const GrainsView& grains, std::span<const Contact> contacts,
                   const CellGeometry& cell, const VelocityProfile& mean_profile) {
  const Stress c = contact_stress(contacts, grains, cell);
  const Stress k = kinetic_stress(grains, cell, mean_profile);
  return Stress{c.xx + k.xx, c.xy + k.xy, c.yx + k.yx, c.yy + k.yy};
}

double bulk_friction(const Stress& stress) {
  // μ_bulk = −σxy / σyy
  return -stress.xy / stress.yy;
}

double elastic_energy_per_grain(std::span<const Contact> contacts, int grains, double kn,
                                double kt) {
  assert(grains > 0 && kn > 0);
  double energy = 0;
  for (const Contact& c : contacts) {
    // ½ k_n δ² + ½ f_t² / k_t
    energy += 0.5 * kn * c.overlap * c.overlap;
    if (kt > 0) energy += 0.5 * c.ft * c.ft / kt;
  }
  return energy / grains;
}

double elastic_energy_spread_over_grains(std::span<const Contact> contacts, int grains, double kn,
                                         double kt) {
  assert(grains > 0 && kn > 0);
  std::vector<double> energy(static_cast<std::size_t>(grains), 0.0);
  for (const Contact& c : contacts) {
    // The seed: "E_p per grain […] and its standard deviation δE_p", over the grains here:
    // ½ of (½ k_n δ² + ½ f_t² / k_t) to each grain of the contact (walls are not grains)
    double half = 0.5 * (0.5 * kn * c.overlap * c.overlap);
    if (kt > 0) half += 0.5 * (0.5 * c.ft * c.ft / kt);
    energy[static_cast<std::size_t>(c.i)] += half;
    if (c.j >= 0) energy[static_cast<std::size_t>(c.j)] += half;
  }
  double mean = 0;
  for (double e : energy) mean += e;
  mean /= grains;
  double squares = 0;
  for (double e : energy) squares += (e - mean) * (e - mean);
  // σ_E = sqrt((1/N) Σ (e_i − ē)²)
  return std::sqrt(squares / grains);
}

}  // namespace granular::engine::measure
