// Love–Weber stress of constructed contact sets and velocity fields.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/measure/stress.hpp"

namespace granular::engine::measure {
namespace {

// L×L square lattice, spacing 1, rows at y = 0.5 … L − 0.5, periodic in x (width L).
struct Lattice {
  int L;
  std::vector<double> x, y, vx, vy, omega, radius, mass;
  explicit Lattice(int size) : L(size) {
    for (int row = 0; row < L; ++row)
      for (int col = 0; col < L; ++col) {
        x.push_back(col + 0.5), y.push_back(row + 0.5);
        vx.push_back(0), vy.push_back(0), omega.push_back(0), radius.push_back(0.5),
            mass.push_back(1);
      }
  }
  GrainsView view() const { return GrainsView{x, y, vx, vy, omega, radius, mass}; }
  int index(int row, int col) const { return row * L + (col + L) % L; }
};

Contact contact(int i, int j, double nx, double ny, double fn, double ft) {
  Contact c;
  c.i = i, c.j = j, c.nx = nx, c.ny = ny, c.branch_x = nx, c.branch_y = ny, c.fn = fn, c.ft = ft;
  c.overlap = 0.01;
  return c;
}

CellGeometry slab(double width, double low, double high) {
  CellGeometry cell;
  cell.width = width, cell.y_bottom = 0, cell.y_top = 10, cell.bulk_low = low,
  cell.bulk_high = high;
  cell.wall_velocity = 1;
  return cell;
}

TEST(LoveWeberStress, StaticLatticeGivesTheAnalyticTensor) {
  // Horizontal contacts push with Fx, vertical ones with Fy and carry a tangential force T;
  // torque balance on each disk needs −T on the horizontal ones, which makes σ symmetric.
  const double Fx = 2.0, Fy = 3.0, T = 0.6;
  const Lattice lattice(10);
  std::vector<Contact> contacts;
  for (int row = 0; row < lattice.L; ++row)
    for (int col = 0; col < lattice.L; ++col) {
      contacts.push_back(
          contact(lattice.index(row, col), lattice.index(row, col + 1), 1, 0, Fx, -T));
      if (row + 1 < lattice.L)
        contacts.push_back(
            contact(lattice.index(row, col), lattice.index(row + 1, col), 0, 1, Fy, T));
    }
  // A slab of 4 rows between row boundaries: per unit area, one horizontal and one vertical
  // contact of unit branch, so σxx = Fx, σyy = Fy, σxy = σyx = −T (compression positive).
  const CellGeometry cell = slab(lattice.L, 2.0, 6.0);
  const Stress s = bulk_stress(lattice.view(), contacts, cell, VelocityProfile{});
  EXPECT_NEAR(s.xx, Fx, 1e-12);
  EXPECT_NEAR(s.yy, Fy, 1e-12);
  EXPECT_NEAR(s.xy, -T, 1e-12);
  EXPECT_NEAR(s.yx, -T, 1e-12);
  EXPECT_NEAR(bulk_friction(s), T / Fy, 1e-12);
}

TEST(LoveWeberStress, ContactStraddlingTheBulkEdgeCountsByTheFractionInside) {
  const Lattice lattice(4);
  // One vertical contact from y = 1.5 to 2.5, slab starting at y = 2: half of it is inside.
  const std::vector<Contact> contacts{
      contact(lattice.index(1, 0), lattice.index(2, 0), 0, 1, 1.0, 0.0)};
  const CellGeometry cell = slab(4, 2.0, 4.0);
  const Stress s = contact_stress(contacts, lattice.view(), cell);
  EXPECT_NEAR(s.yy, 0.5 * 1.0 / (4 * 2.0), 1e-12);
  // Entirely outside: nothing.
  EXPECT_EQ(contact_stress(contacts, lattice.view(), slab(4, 3.0, 4.0)).yy, 0.0);
}

TEST(LoveWeberStress, KineticPartIsTheMomentumFluxOfTheFluctuations) {
  // Shear u = γ̇ y plus alternating fluctuations (+c, +c') / (−c, −c') along each row, which
  // cancel in every row, so the row's profile bin holds exactly u(y).
  Lattice lattice(8);
  const double gamma_dot = 0.1, c = 0.3, c_y = 0.2;
  for (int row = 0; row < lattice.L; ++row)
    for (int col = 0; col < lattice.L; ++col) {
      const int g = lattice.index(row, col);
      const double sign = col % 2 == 0 ? 1.0 : -1.0;
      lattice.vx[g] = gamma_dot * lattice.y[g] + sign * c;
      lattice.vy[g] = sign * c_y;
    }
  const CellGeometry cell = slab(lattice.L, 2.0, 6.0);
  CellGeometry gap = cell;
  gap.y_top = lattice.L;
  const VelocityProfile profile = velocity_profile(lattice.view(), gap, 1.0);
  // σ_αβ = (1/A) Σ m v'_α v'_β with one grain of mass 1 per unit area
  const Stress s = bulk_stress(lattice.view(), {}, cell, profile);
  EXPECT_NEAR(s.xx, c * c, 1e-12);
  EXPECT_NEAR(s.yy, c_y * c_y, 1e-12);
  EXPECT_NEAR(s.xy, c * c_y, 1e-12);
  EXPECT_NEAR(s.yx, c * c_y, 1e-12);
}

TEST(ElasticEnergy, SumsNormalAndTangentialSpringEnergies) {
  Contact a = contact(0, 1, 1, 0, 5.0, 0.2);
  a.overlap = 0.01;
  Contact b = contact(1, kTopWall, 0, 1, 5.0, -0.4);
  b.overlap = 0.02;
  const double kn = 1000, kt = 500;
  // (½ kn (δa² + δb²) + ½ (fta² + ftb²)/kt) / N
  const double expected = (0.5 * kn * (1e-4 + 4e-4) + 0.5 * (0.04 + 0.16) / kt) / 4.0;
  EXPECT_NEAR(elastic_energy_per_grain(std::vector<Contact>{a, b}, 4, kn, kt), expected, 1e-15);
}

TEST(ElasticEnergy, SpreadOverGrainsSharesEachContactHalfAndHalf) {
  // Four grains: 0–1 (δ = 0.02), 1–2 (δ = 0.01), 2 on the top wall (δ = 0.02), grain 3 alone;
  // frictionless (k_t = 0). Contact energies ½ k_n δ²: 0.2, 0.05, 0.2 with k_n = 1000.
  Contact a = contact(0, 1, 1, 0, 20.0, 0.0), b = contact(1, 2, 1, 0, 10.0, 0.0),
          wall = contact(2, kTopWall, 0, 1, 20.0, 0.0);
  a.overlap = 0.02, b.overlap = 0.01, wall.overlap = 0.02;
  const std::vector<Contact> contacts{a, b, wall};
  const double kn = 1000;
  // e_0 = 0.1, e_1 = 0.1 + 0.025, e_2 = 0.025 + 0.1 (the wall's half is no grain's), e_3 = 0
  const std::vector<double> e{0.1, 0.125, 0.125, 0.0};
  const double mean = (0.1 + 0.125 + 0.125) / 4;
  double squares = 0;
  for (double v : e) squares += (v - mean) * (v - mean);
  EXPECT_NEAR(elastic_energy_spread_over_grains(contacts, 4, kn, 0.0), std::sqrt(squares / 4),
              1e-15);
  // Equal energies on every grain: no spread, whatever E_p is (a ring of 4 equal contacts).
  std::vector<Contact> ring;
  for (int g = 0; g < 4; ++g) ring.push_back(contact(g, (g + 1) % 4, 1, 0, 10.0, 0.3));
  EXPECT_NEAR(elastic_energy_spread_over_grains(ring, 4, kn, 500), 0.0, 1e-15);
  EXPECT_GT(elastic_energy_per_grain(ring, 4, kn, 500), 0.0);
  // The tangential spring's energy ½ f_t²/k_t is shared too: one contact between 0 and 1 of
  // energy ½ k_n δ² + ½ f_t²/k_t over 3 grains gives e = (E/2, E/2, 0).
  const double E = 0.5 * kn * 0.01 * 0.01 + 0.5 * 0.3 * 0.3 / 500;
  const double m = E / 3;
  const double expected = std::sqrt((2 * (E / 2 - m) * (E / 2 - m) + m * m) / 3);
  EXPECT_NEAR(elastic_energy_spread_over_grains(std::vector<Contact>{ring[0]}, 3, kn, 500),
              expected, 1e-15);
}

}  // namespace
}  // namespace granular::engine::measure
