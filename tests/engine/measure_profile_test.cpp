// Velocity profile, bulk shear rate, wall slip, fluctuating kinetic energy, packing fraction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "engine/measure/profile.hpp"

namespace granular::engine::measure {
namespace {

struct Grains {
  std::vector<double> x, y, vx, vy, omega, radius, mass;
  void add(double px, double py, double u, double v = 0, double r = 0.5) {
    x.push_back(px), y.push_back(py), vx.push_back(u), vy.push_back(v), omega.push_back(0);
    radius.push_back(r), mass.push_back(1);
  }
  GrainsView view() const { return GrainsView{x, y, vx, vy, omega, radius, mass}; }
};

// Gap of height H = 30 between y = 0 and y = 30, bulk 5 d away from each wall.
CellGeometry cell(double V) {
  CellGeometry c;
  c.width = 20, c.y_bottom = 0, c.y_top = 30, c.bulk_low = 5, c.bulk_high = 25, c.wall_velocity = V;
  return c;
}

TEST(VelocityProfile, BulkSlopeRecoversAnImposedGradientDespiteNoise) {
  const double gamma_dot = 0.01, V = 0.3;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> where(0.0, 1.0);
  std::normal_distribution<double> agitation(0.0, 0.01);
  Grains grains;
  for (int k = 0; k < 20000; ++k) {
    const double y = 30.0 * where(rng);
    grains.add(20.0 * where(rng), y, 0.02 + gamma_dot * y + agitation(rng));
  }
  const VelocityProfile profile = velocity_profile(grains.view(), cell(V), 1.0);
  ASSERT_EQ(profile.count.size(), 30u);
  // Noise 0.01 over ~13000 bulk grains spanning 20 d: slope error ~ 0.01/(√13000 · 5.8) ≈ 1.5e-5
  EXPECT_NEAR(bulk_shear_rate(profile, cell(V)), gamma_dot, 1e-4);
}

TEST(VelocityProfile, ExactLinearFieldOnBinCentresIsRecoveredExactly) {
  Grains grains;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 20; ++col) grains.add(col + 0.5, row + 0.5, 0.1 + 0.02 * (row + 0.5));
  const VelocityProfile profile = velocity_profile(grains.view(), cell(0.6), 1.0);
  EXPECT_NEAR(bulk_shear_rate(profile, cell(0.6)), 0.02, 1e-14);
  EXPECT_NEAR(profile_velocity(profile, 10.0), 0.1 + 0.02 * 10.0, 1e-14);  // interpolated
}

TEST(WallSlip, ImposedJumpsAtBothWallsAreMeasured) {
  // Bulk flow u = s_b V + γ̇ y with the top jump s_t V: γ̇ = V (1 − s_b − s_t) / H. Inside the
  // 5 d margins the grains do something else (a boundary layer), which must not matter.
  const double V = 0.3, H = 30, s_b = 0.1, s_t = 0.2;
  const double gamma_dot = V * (1 - s_b - s_t) / H;
  Grains grains;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 20; ++col) {
      const double y = row + 0.5;
      const bool near_wall = y < 5 || y > 25;
      grains.add(col + 0.5, y, near_wall ? (y < 5 ? 0.0 : V) : s_b * V + gamma_dot * y);
    }
  const VelocityProfile profile = velocity_profile(grains.view(), cell(V), 1.0);
  const WallSlip slip = wall_slip(profile, cell(V));
  EXPECT_NEAR(slip.bottom, s_b, 1e-12);
  EXPECT_NEAR(slip.top, s_t, 1e-12);
  // A profile meeting both walls has no slip.
  Grains affine;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 20; ++col) affine.add(col + 0.5, row + 0.5, V * (row + 0.5) / H);
  const WallSlip none = wall_slip(velocity_profile(affine.view(), cell(V), 1.0), cell(V));
  EXPECT_NEAR(none.bottom, 0.0, 1e-12);
  EXPECT_NEAR(none.top, 0.0, 1e-12);
}

TEST(FluctuatingKineticEnergy, CountsOnlyVelocitiesRelativeToTheMeanProfile) {
  const double c = 0.05, c_y = 0.02, gamma_dot = 0.01;
  Grains grains;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 20; ++col) {
      const double sign = col % 2 == 0 ? 1.0 : -1.0;
      grains.add(col + 0.5, row + 0.5, gamma_dot * (row + 0.5) + sign * c, sign * c_y);
    }
  const VelocityProfile profile = velocity_profile(grains.view(), cell(0.3), 1.0);
  // ½ m (c² + c_y²) per grain, the shear itself contributing nothing
  EXPECT_NEAR(fluctuating_kinetic_energy(grains.view(), profile), 0.5 * (c * c + c_y * c_y), 1e-14);
}

// A flow with known mean profile u(y) = γ̇ y and two kinds of fluctuation: every layer (bin)
// moving together by ±a, alternating in sign from snapshot to snapshot and from layer to layer,
// and grain-by-grain ±b within each layer. Against the time-averaged profile the fluctuating
// energy is ½(a² + b²) per grain; against each snapshot's own profile the layer motion is
// absorbed and only ½ b² is left, which is why the run measures against the mean profile.
TEST(FluctuatingKineticEnergy, MeasuredAgainstTheMeanProfileOfManySnapshots) {
  const double gamma_dot = 0.01, a = 0.03, b = 0.02;
  const int snapshots = 4;
  std::vector<Grains> taken(snapshots);
  VelocityProfile mean;
  for (int s = 0; s < snapshots; ++s) {
    for (int layer = 0; layer < 30; ++layer) {
      const double y = layer + 0.5;
      const double layer_shift = ((s + layer) % 2 == 0 ? a : -a);
      for (int g = 0; g < 10; ++g) {
        const double grain_shift = (g % 2 == 0 ? b : -b);
        taken[s].add(2.0 * g, y, gamma_dot * y + layer_shift + grain_shift);
      }
    }
    merge_profile(mean, velocity_profile(taken[s].view(), cell(0.3), 1.0));
  }
  for (std::size_t k = 0; k < mean.mean_vx.size(); ++k)
    EXPECT_NEAR(mean.mean_vx[k], gamma_dot * (k + 0.5), 1e-12);
  for (const Grains& snapshot : taken) {
    const VelocityProfile own = velocity_profile(snapshot.view(), cell(0.3), 1.0);
    EXPECT_NEAR(fluctuating_kinetic_energy(snapshot.view(), mean), 0.5 * (a * a + b * b), 1e-12);
    EXPECT_NEAR(fluctuating_kinetic_energy(snapshot.view(), own), 0.5 * b * b, 1e-12);
  }
}

TEST(FluctuatingRotationalEnergy, IsHalfJTimesTheSpinAboutMinusHalfTheShearRateSquared) {
  // Two disks, r 0.5 (m 1) and 0.25 (m 0.25): J = ½ m r² = 0.125 and 0.0078125; γ̇ = 0.2, so
  // ω̄ = −0.1: ω 0.3 spins 0.4 about it, ω −0.1 none.
  const double x[] = {1, 2}, y[] = {1, 2}, v[] = {0, 0}, omega[] = {0.3, -0.1},
               radius[] = {0.5, 0.25}, mass[] = {1, 0.25};
  const GrainsView grains{x, y, v, v, omega, radius, mass};
  EXPECT_NEAR(fluctuating_rotational_energy(grains, 0.2), (0.5 * 0.125 * 0.4 * 0.4 + 0.0) / 2,
              1e-15);
  // Backwards shear turns the mean flow the other way: ω̄ = +0.1.
  EXPECT_NEAR(fluctuating_rotational_energy(grains, -0.2),
              (0.5 * 0.125 * 0.2 * 0.2 + 0.5 * 0.0078125 * 0.2 * 0.2) / 2, 1e-15);
  EXPECT_EQ(fluctuating_rotational_energy(GrainsView{}, 0.2), 0.0);
}

TEST(VelocityProfile, MergingIsCountWeighted) {
  VelocityProfile total{0, 1, {1.0, 2.0}, {1, 3}};
  merge_profile(total, VelocityProfile{0, 1, {3.0, 0.0, 5.0}, {3, 0, 2}});
  ASSERT_EQ(total.count.size(), 3u);
  EXPECT_DOUBLE_EQ(total.mean_vx[0], (1.0 * 1 + 3.0 * 3) / 4);
  EXPECT_DOUBLE_EQ(total.mean_vx[1], 2.0);
  EXPECT_DOUBLE_EQ(total.mean_vx[2], 5.0);
  EXPECT_DOUBLE_EQ(total.count[0], 4.0);
}

TEST(PackingFraction, SquareLatticeOfTouchingDisksIsPiOverFourForAnySlabOfWholePeriods) {
  Grains grains;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 20; ++col) grains.add(col + 0.5, row + 0.5, 0.0);
  CellGeometry c = cell(0.3);
  // Slab edges through rows of disk centres, between rows, and at an arbitrary offset: the
  // disks cut by the edges must count by their area inside.
  for (double low : {5.0, 5.5, 5.3}) {
    c.bulk_low = low, c.bulk_high = low + 20;
    EXPECT_NEAR(bulk_packing_fraction(grains.view(), c), std::numbers::pi / 4, 1e-12) << low;
  }
}

// ---- φ two more ways (docs/results/definitions.md, "φ") ----

TEST(PackingFraction, TheWholeCellCountsTheFreeDisksBetweenTheWallCentreLines) {
  // Three disks of radius 0.5 in a cell W = 20, H = 30: one in the bulk, one in a wall layer,
  // one centred on the bottom wall's centre line (half of it inside the cell).
  Grains grains;
  grains.add(3.0, 12.0, 0.0);
  grains.add(7.0, 2.0, 0.0);
  grains.add(11.0, 0.0, 0.0);
  const double disk = std::numbers::pi / 4;
  EXPECT_NEAR(cell_packing_fraction(grains.view(), cell(0.3)), 2.5 * disk / (20 * 30), 1e-15);
  // ours, the bulk slab [5, 25]: the bulk disk alone over W × 20
  EXPECT_NEAR(bulk_packing_fraction(grains.view(), cell(0.3)), disk / (20 * 20), 1e-15);
  // A square lattice filling the gap: π/4 either way.
  Grains lattice;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 20; ++col) lattice.add(col + 0.5, row + 0.5, 0.0);
  EXPECT_NEAR(cell_packing_fraction(lattice.view(), cell(0.3)), std::numbers::pi / 4, 1e-12);
}

TEST(PackingFraction, LensAreaOfTwoOverlappingDisks) {
  // Equal radii r at distance d: 2 r² acos(d/2r) − (d/2) sqrt(4r² − d²).
  for (double d : {1.9, 1.5, 1.0, 0.2}) {
    EXPECT_NEAR(lens_area(1.0, 1.0, d), 2 * std::acos(d / 2) - d / 2 * std::sqrt(4 - d * d), 1e-13)
        << d;
  }
  EXPECT_EQ(lens_area(1.0, 1.0, 2.0), 0.0);
  EXPECT_EQ(lens_area(0.5, 0.4, 1.0), 0.0);
  EXPECT_NEAR(lens_area(1.0, 0.3, 0.5), std::numbers::pi * 0.09, 1e-15);  // the small one inside
  // Unequal radii against the area integrated along the branch: ∫ 2 min(h_a(x), h_b(x)) dx.
  const double a = 0.6, b = 0.45, d = 0.9;
  const int steps = 200000;
  double integral = 0;
  for (int k = 0; k < steps; ++k) {
    const double x = (d - b) + (a - (d - b)) * (k + 0.5) / steps;
    const double ha = std::sqrt(std::max(0.0, a * a - x * x)),
                 hb = std::sqrt(std::max(0.0, b * b - (x - d) * (x - d)));
    integral += 2 * std::min(ha, hb) * (a - (d - b)) / steps;
  }
  EXPECT_NEAR(lens_area(a, b, d), integral, 1e-7);
}

TEST(PackingFraction, OverlapCorrectedCountsTheLensOnceInTheBulk) {
  // Two disks r = 0.5 at distance 0.9 in the bulk (one lens of known area), two more at the
  // same distance in the bottom wall layer (their lens lies outside the bulk), and one disk
  // touching the top wall (a wall contact: not a lens between two of the packing's disks).
  Grains grains;
  grains.add(3.0, 12.0, 0.0);
  grains.add(3.9, 12.0, 0.0);
  grains.add(8.0, 2.0, 0.0);
  grains.add(8.0, 2.9, 0.0);
  grains.add(15.0, 29.2, 0.0);
  auto contact = [](int i, int j, double bx, double by) {
    Contact c;
    c.i = i, c.j = j, c.branch_x = bx, c.branch_y = by, c.fn = 1;
    c.overlap = 1.0 - std::hypot(bx, by);
    return c;
  };
  const std::vector<Contact> contacts{contact(0, 1, 0.9, 0.0), contact(2, 3, 0.0, 0.9),
                                      contact(4, kTopWall, 0.0, 0.8)};
  const double lens = lens_area(0.5, 0.5, 0.9);
  const double ours = bulk_packing_fraction(grains.view(), cell(0.3));
  EXPECT_NEAR(ours, 2 * std::numbers::pi / 4 / (20 * 20), 1e-15);  // the lens counted twice
  EXPECT_NEAR(bulk_packing_fraction_overlap_corrected(grains.view(), contacts, cell(0.3)),
              (2 * std::numbers::pi / 4 - lens) / (20 * 20), 1e-15);
  // Without overlaps the two readings are one.
  EXPECT_EQ(
      bulk_packing_fraction_overlap_corrected(grains.view(), std::vector<Contact>{}, cell(0.3)),
      ours);
}

}  // namespace
}  // namespace granular::engine::measure
