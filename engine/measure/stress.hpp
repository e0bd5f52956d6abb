#pragma once
// Love–Weber stress tensor of the bulk region, contact and kinetic parts, and μ_bulk.
//
// Sign convention: compression positive (granular convention), so the pressure is
// (σxx + σyy)/2 > 0 and σyy ≈ P in steady shear. The force of contact c on grain j is
// f^c = fn n + ft t (n from i to j, t = (−ny, nx)) and b^c = r_j − r_i is its branch vector:
//   σ_αβ = (1/A) [ Σ_c w_c f^c_α b^c_β + Σ_{i in bulk} m_i v'_iα v'_iβ ],
// with A = W (bulk_high − bulk_low), v'_i = v_i − u(y_i) e_x the velocity relative to the mean
// profile, and w_c the fraction of the branch segment from r_i to r_j that lies inside the bulk
// slab (so contacts crossing the slab's edges count in proportion; a wall contact's segment
// ends at the wall grain's centre). σxy (force x, branch y) is the shear stress carried across
// horizontal planes, the bulk counterpart of the wall shear stress τ.
#include <span>

#include "engine/measure/profile.hpp"
#include "engine/measure/snapshot.hpp"

namespace granular::engine::measure {

struct Stress {
  double xx = 0, xy = 0, yx = 0, yy = 0;
};

Stress contact_stress(std::span<const Contact> contacts, const GrainsView& grains,
                      const CellGeometry& cell);
Stress kinetic_stress(const GrainsView& grains, const CellGeometry& cell,
                      const VelocityProfile& mean_profile);

// contact_stress + kinetic_stress
Stress bulk_stress(const GrainsView& grains, std::span<const Contact> contacts,
                   const CellGeometry& cell, const VelocityProfile& mean_profile);

// μ_bulk = −σxy / σyy: with compression positive, the top wall moving at V > 0 (always, since
// V = I H > 0) drags the material along +x and σxy < 0, so μ_bulk > 0 in steady shear, equal to
// |σxy|/σyy. The sign is kept rather than taking |σxy| so that averaging samples is unbiased.
double bulk_friction(const Stress& stress);

// Elastic energy per free grain stored in the contacts:
//   E_p = (1/N) Σ_c [ ½ k_n δ_c² + ½ ft_c² / k_t ]   (the tangential term is absent when k_t = 0)
// The normal part uses the overlap, not fn, because fn includes the dashpot.
double elastic_energy_per_grain(std::span<const Contact> contacts, int grains, double kn,
                                double kt);

// The spread of E_p over the grains (δE_p read as a spread over grains, not in time;
// docs/results/definitions.md, "δE_p"): each contact's energy ½ k_n δ² + ½ ft²/k_t is shared
// half to each of its two grains (a grain–wall contact gives its free grain half, the wall
// grain's half belongs to no free grain), e_i the sum over the contacts of grain i, and
//   σ_E = sqrt( (1/N) Σ_i (e_i − ē)² ),  ē = (1/N) Σ_i e_i,  over the N free grains.
double elastic_energy_spread_over_grains(std::span<const Contact> contacts, int grains, double kn,
                                         double kt);

}  // namespace granular::engine::measure
