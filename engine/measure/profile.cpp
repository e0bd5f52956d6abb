#include "engine/measure/profile.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace granular::engine::measure {

VelocityProfile velocity_profile(const GrainsView& grains, const CellGeometry& cell,
                                 double bin_width) {
  assert(bin_width > 0 && cell.y_top > cell.y_bottom);
  VelocityProfile profile;
  profile.y0 = cell.y_bottom;
  profile.bin_width = bin_width;
  const auto bins = static_cast<std::size_t>(std::ceil((cell.y_top - cell.y_bottom) / bin_width));
  profile.mean_vx.assign(bins, 0.0);
  profile.count.assign(bins, 0.0);
  for (std::size_t i = 0; i < grains.y.size(); ++i) {
    const double k = std::floor((grains.y[i] - profile.y0) / bin_width);
    if (k < 0 || k >= static_cast<double>(bins)) continue;
    const auto bin = static_cast<std::size_t>(k);
    profile.mean_vx[bin] += grains.vx[i];
    profile.count[bin] += 1;
  }
  for (std::size_t k = 0; k < bins; ++k)
    if (profile.count[k] > 0) profile.mean_vx[k] /= profile.count[k];
  return profile;
}

void merge_profile(VelocityProfile& total, const VelocityProfile& sample) {
  if (total.count.empty()) {
    total = sample;
    return;
  }
  assert(total.y0 == sample.y0 && total.bin_width == sample.bin_width);
  if (sample.count.size() > total.count.size()) {
    total.count.resize(sample.count.size(), 0.0);
    total.mean_vx.resize(sample.count.size(), 0.0);
  }
  for (std::size_t k = 0; k < sample.count.size(); ++k) {
    const double n = total.count[k] + sample.count[k];
    if (n == 0) continue;
    // ū ← (n ū + n' u') / (n + n')
    total.mean_vx[k] =
        (total.count[k] * total.mean_vx[k] + sample.count[k] * sample.mean_vx[k]) / n;
    total.count[k] = n;
  }
}

double profile_velocity(const VelocityProfile& profile, double y) {
  // Bin centres y_k = y0 + (k + ½) w; interpolate between the occupied neighbours of y.
  const double w = profile.bin_width;
  double below_y = 0, below_u = 0, above_y = 0, above_u = 0;
  bool have_below = false, have_above = false;
  for (std::size_t k = 0; k < profile.count.size(); ++k) {
    if (!(profile.count[k] > 0)) continue;
    const double centre = profile.y0 + (static_cast<double>(k) + 0.5) * w;
    if (centre <= y) {
      below_y = centre, below_u = profile.mean_vx[k], have_below = true;
    } else {
      above_y = centre, above_u = profile.mean_vx[k], have_above = true;
      break;
    }
  }
  if (have_below && have_above) {
    // u(y) = u_a + (u_b − u_a)(y − y_a)/(y_b − y_a)
    return below_u + (above_u - below_u) * (y - below_y) / (above_y - below_y);
  }
  if (have_below) return below_u;
  if (have_above) return above_u;
  return 0.0;
}

LinearFit bulk_linear_fit(const VelocityProfile& profile, const CellGeometry& cell) {
  // Weighted least squares of u_k = a + γ̇ y_k with weights n_k:
  //   γ̇ = Σ n (y − ȳ)(u − ū) / Σ n (y − ȳ)²,  a = ū − γ̇ ȳ
  double weight = 0, sum_y = 0, sum_u = 0;
  auto for_bulk_bins = [&](auto&& visit) {
    for (std::size_t k = 0; k < profile.count.size(); ++k) {
      const double centre = profile.y0 + (static_cast<double>(k) + 0.5) * profile.bin_width;
      if (profile.count[k] > 0 && centre >= cell.bulk_low && centre <= cell.bulk_high)
        visit(profile.count[k], centre, profile.mean_vx[k]);
    }
  };
  for_bulk_bins([&](double n, double y, double u) { weight += n, sum_y += n * y, sum_u += n * u; });
  LinearFit fit;
  if (!(weight > 0)) return fit;
  const double mean_y = sum_y / weight, mean_u = sum_u / weight;
  double syy = 0, syu = 0;
  for_bulk_bins([&](double n, double y, double u) {
    syy += n * (y - mean_y) * (y - mean_y);
    syu += n * (y - mean_y) * (u - mean_u);
  });
  fit.slope = syy > 0 ? syu / syy : 0.0;
  fit.intercept = mean_u - fit.slope * mean_y;
  return fit;
}

double bulk_shear_rate(const VelocityProfile& profile, const CellGeometry& cell) {
  return bulk_linear_fit(profile, cell).slope;
}

double fluctuating_kinetic_energy(const GrainsView& grains, const VelocityProfile& profile) {
  const std::size_t n = grains.vx.size();
  if (n == 0) return 0.0;
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // ½ m |v − u(y) e_x|²
    const double dvx = grains.vx[i] - profile_velocity(profile, grains.y[i]);
    sum += 0.5 * grains.mass[i] * (dvx * dvx + grains.vy[i] * grains.vy[i]);
  }
  return sum / static_cast<double>(n);
}

double fluctuating_rotational_energy(const GrainsView& grains, double shear_rate) {
  const std::size_t n = grains.omega.size();
  if (n == 0) return 0.0;
  // ω̄ = −γ̇/2: the mean flow u = γ̇ y e_x's rotation rate (half its vorticity −γ̇)
  const double mean_rotation = -0.5 * shear_rate;
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // ½ J (ω − ω̄)², J = ½ m r² as engine/dynamics/cell_builder.cpp gives a frictional grain
    const double inertia = 0.5 * grains.mass[i] * grains.radius[i] * grains.radius[i];
    const double spin = grains.omega[i] - mean_rotation;
    sum += 0.5 * inertia * spin * spin;
  }
  return sum / static_cast<double>(n);
}

WallSlip wall_slip(const VelocityProfile& profile, const CellGeometry& cell) {
  assert(cell.wall_velocity != 0);
  const LinearFit fit = bulk_linear_fit(profile, cell);
  const double V = cell.wall_velocity;
  // bottom = u_fit(y_bottom)/V,  top = (V − u_fit(y_top))/V
  return WallSlip{(fit.intercept + fit.slope * cell.y_bottom) / V,
                  (V - (fit.intercept + fit.slope * cell.y_top)) / V};
}

namespace {
// Area of the part of a disk of radius r below the line y' = t (y' measured from its centre):
//   A(t) = r² (π − acos(t/r)) + t sqrt(r² − t²),  t clamped to [−r, r]
// r² − t² is taken as (r − t)(r + t): exactly 0 at |t| = r, where r·r − t·t contracted to an FMA
// (Release builds) is the rounding error of t·t, possibly negative, and its square root NaN.
double disk_area_below(double r, double t) {
  t = std::clamp(t, -r, r);
  return r * r * (std::numbers::pi - std::acos(t / r)) + t * std::sqrt((r - t) * (r + t));
}
}  // namespace

double bulk_packing_fraction(const GrainsView& grains, const CellGeometry& cell) {
  const double height = cell.bulk_high - cell.bulk_low;
  assert(height > 0 && cell.width > 0);
  double area = 0;
  for (std::size_t i = 0; i < grains.y.size(); ++i) {
    const double r = grains.radius[i];
    area += disk_area_below(r, cell.bulk_high - grains.y[i]) -
            disk_area_below(r, cell.bulk_low - grains.y[i]);
  }
  // φ = A_disks / (W (y_high − y_low))
  return area / (cell.width * height);
}

double cell_packing_fraction(const GrainsView& grains, const CellGeometry& cell) {
  CellGeometry whole = cell;
  whole.bulk_low = cell.y_bottom;
  whole.bulk_high = cell.y_top;
  // The seed's "packing fraction φ" read over the whole cell ("two rough solid walls distant on
  // the average by H"): φ_cell = A_disks in [y_bottom, y_top] / (W H)
  return bulk_packing_fraction(grains, whole);
}

namespace {
// The part of a disk of radius r beyond a chord at distance h from its centre:
//   r² acos(h/r) − h sqrt(r² − h²),  h clamped to [−r, r]
double segment_area(double r, double h) {
  h = std::clamp(h, -r, r);
  return r * r * std::acos(h / r) - h * std::sqrt((r - h) * (r + h));
}
}  // namespace

double lens_area(double a, double b, double d) {
  if (!(d < a + b)) return 0.0;
  if (d <= std::abs(a - b)) {
    const double r = std::min(a, b);
    return std::numbers::pi * r * r;  // one disk inside the other
  }
  // The chord lies at x_a = (d² + a² − b²)/(2d) from a's centre and d − x_a from b's.
  const double from_a = (d * d + a * a - b * b) / (2 * d);
  return segment_area(a, from_a) + segment_area(b, d - from_a);
}

double bulk_packing_fraction_overlap_corrected(const GrainsView& grains,
                                               std::span<const Contact> contacts,
                                               const CellGeometry& cell) {
  const double height = cell.bulk_high - cell.bulk_low;
  double lenses = 0;
  for (const Contact& c : contacts) {
    if (c.j < 0 || !(c.overlap > 0)) continue;
    const double a = grains.radius[c.i], b = grains.radius[c.j];
    const double d = std::sqrt(c.branch_x * c.branch_x + c.branch_y * c.branch_y);
    if (!(d > 0)) continue;  // coincident centres: no chord (never within overlap_limit)
    // the chord's centre, x_a along the branch from i's centre
    const double chord_y = grains.y[c.i] + c.branch_y / d * (d * d + a * a - b * b) / (2 * d);
    if (chord_y >= cell.bulk_low && chord_y <= cell.bulk_high) lenses += lens_area(a, b, d);
  }
  // The seed's "packing fraction φ" read with the area two grains share counted once:
  // φ = (A_disks − A_lenses) / (W (y_high − y_low))
  return bulk_packing_fraction(grains, cell) - lenses / (cell.width * height);
}

}  // namespace granular::engine::measure
