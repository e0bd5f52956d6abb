#pragma once
// The mean velocity profile u(y) across the gap and what follows from it: the bulk shear rate
// (the measured inertial number, I = γ̇ sqrt(m/P) = γ̇ in these units), the fluctuating kinetic
// energy, the slip at the walls, and the bulk packing fraction.
#include <span>
#include <vector>

#include "engine/measure/snapshot.hpp"

namespace granular::engine::measure {

// Bins of width bin_width from y0 = y_bottom upward; bin k covers [y0 + k w, y0 + (k+1) w).
// mean_vx[k] is the mean x velocity of the grains whose centre lies in bin k, count[k] their
// number (double so that profiles of many samples can be merged, see merge_profile).
struct VelocityProfile {
  double y0 = 0, bin_width = 1;
  std::vector<double> mean_vx;
  std::vector<double> count;
};

// Instantaneous profile of one snapshot, bins spanning [y_bottom, y_top].
VelocityProfile velocity_profile(const GrainsView& grains, const CellGeometry& cell,
                                 double bin_width);

// Adds a sample profile (same y0 and bin_width) into a running mean profile, count-weighted:
// ū_k ← (n_k ū_k + n'_k u'_k) / (n_k + n'_k). Grows `total` if the sample has more bins.
void merge_profile(VelocityProfile& total, const VelocityProfile& sample);

// u(y): linear interpolation between the centres of the occupied bins, constant beyond the
// first and last occupied bin; 0 for an empty profile.
double profile_velocity(const VelocityProfile& profile, double y);

// Straight line u(y) = a + γ̇ y fitted in the bulk (bins whose centre is in [bulk_low, bulk_high]),
// least squares weighted by the grain count of each bin.
struct LinearFit {
  double intercept = 0, slope = 0;
};
LinearFit bulk_linear_fit(const VelocityProfile& profile, const CellGeometry& cell);

// γ̇_bulk: the slope of bulk_linear_fit.
double bulk_shear_rate(const VelocityProfile& profile, const CellGeometry& cell);

// δE_k = (1/N) Σ_i ½ m_i |v_i − u(y_i) e_x|²  (translational, u from profile_velocity)
double fluctuating_kinetic_energy(const GrainsView& grains, const VelocityProfile& profile);

// The rotational part, about the mean flow's rotation: u = γ̇ y e_x has vorticity ∂u_y/∂x −
// ∂u_x/∂y = −γ̇, so it turns at ω̄ = −γ̇/2 (ω counter-clockwise positive, as the engine's torques):
//   δE_k,rot = (1/N) Σ_i ½ J_i (ω_i − ω̄)²,  J_i = ½ m_i r_i²  (a uniform disk)
// J from mass and radius, not from the bodies' inverse inertia, which is 0 for frictionless grains
// (no torque acts on them, so ω stays 0 and each contributes ½ J (γ̇/2)²).
double fluctuating_rotational_energy(const GrainsView& grains, double shear_rate);

// Velocity jump at each wall over V, from the bulk line extrapolated to the wall centre lines:
//   bottom = (u_fit(y_bottom) − 0) / V,   top = (V − u_fit(y_top)) / V.
// 0 for a linear profile that meets both walls; positive when the flow lags the moving wall or
// is dragged along the fixed one. It includes any boundary layer between the bulk and the wall.
struct WallSlip {
  double bottom = 0, top = 0;
};
WallSlip wall_slip(const VelocityProfile& profile, const CellGeometry& cell);

// φ = (area of the disks inside [bulk_low, bulk_high]) / (W (bulk_high − bulk_low)), each disk
// cut exactly by the two lines (circular segments), so no disk counts all-or-nothing.
double bulk_packing_fraction(const GrainsView& grains, const CellGeometry& cell);

// φ over the whole cell between the wall rows' centre lines: the free disks' area in
// [y_bottom, y_top] / (W H). The wall grains' halves inside the strip are not counted (they are
// the wall, not the packing), so the wall layers' gaps lower it below the bulk's φ.
double cell_packing_fraction(const GrainsView& grains, const CellGeometry& cell);

// Area of the lens two overlapping disks of radii a and b share at centre distance d
// (0 if they do not overlap): the two circular segments cut by the common chord.
double lens_area(double a, double b, double d);

// The bulk φ with the overlap lenses counted once: bulk_packing_fraction minus, for each
// touching grain–grain pair whose common chord's centre lies in [bulk_low, bulk_high], its lens
// area over W (bulk_high − bulk_low). (A lens is ~ (δ/d)^(3/2) d² and narrower than sqrt(r δ),
// so assigning it whole by its chord centre errs only for the few lenses cut by the two lines.)
double bulk_packing_fraction_overlap_corrected(const GrainsView& grains,
                                               std::span<const Contact> contacts,
                                               const CellGeometry& cell);

}  // namespace granular::engine::measure
