#pragma once
// One sample of the run (README, "Statistics"): μ at each wall from the wall forces summed since
// the last sample, and from the snapshot of the sample step (positions, velocities and the
// contacts that carried force in it) the bulk's μ, φ and measured I, the contact counts, δE_k,
// E_p, H and the walls' slips, into a plain struct. The run decides what to keep of it.
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "engine/dynamics/pair_loop.hpp"
#include "engine/measure/contacts.hpp"
#include "engine/measure/local_shear_rate.hpp"
#include "engine/measure/profile.hpp"
#include "engine/measure/snapshot.hpp"
#include "engine/neighbour/cell_grid.hpp"
#include "engine/parameters.hpp"
#include "engine/results.hpp"
#include "engine/system.hpp"

namespace granular::engine::run {

// Bin width (in d) of the velocity profile u(y).
inline constexpr double kProfileBin = 1.0;
// κ of the coarse-grained local shear rate Γ̇ (the paper's κ = d).
inline constexpr double kCoarseGrainingWidth = 1.0;
// The wider widths Γ̇ is also measured with (dGamma_kappa1p5, dGamma_kappa2), from one pair
// search at the widest's cutoff 3κ.
inline constexpr double kCoarseGrainingWidth1p5 = 1.5;
inline constexpr double kCoarseGrainingWidth2 = 2.0;

// Wall forces summed over the steps since the last sample (checkpointed with the run).
struct WallForceSums {
  double top_fx = 0, top_fy = 0, bottom_fx = 0, bottom_fy = 0;
  std::uint64_t steps = 0;

  void add(const System& system) {
    top_fx += system.top.force_x;
    top_fy += system.top.force_y;
    bottom_fx += system.bottom.force_x;
    bottom_fy += system.bottom.force_y;
    ++steps;
  }
};
template <class A>
void serialize_value(A& a, WallForceSums& w) {
  a(w.top_fx); a(w.top_fy); a(w.bottom_fx); a(w.bottom_fy); a(w.steps);
}

// What one sample step measures.
struct SampleMeasures {
  double mu = 0, mu_top = 0, mu_bot = 0;  // at the walls, over the steps since the last sample
  double mu_bulk = 0, phi = 0;
  double I = 0;                  // the bulk's measured shear rate (γ̇ = I in these units)
  double I_lower = 0, I_upper = 0;  // the same in the lower and upper halves of the bulk
  measure::ContactCounts counts;    // Z, Z_nr, ζ and the non-rattler fraction over all free grains
  double dZ = 0;
  double dZ_zeta_fraction = 0;  // δZ with the paper's ζ read as the fraction of sliding contacts
  double phi_cell = 0, phi_overlap_corrected = 0;  // φ of the whole cell; the bulk's, lenses once
  double dEp_grains = 0;                           // the spread of E_p over the free grains
  // Maxwell counts over the bulk grains, all of them and without rattlers.
  measure::SetCounts bulk, backbone;
  double dEk = 0, Ep = 0, H = 0;
  // δE_k's rotational part (MeasureParameters::rotational_energy; NaN when not asked for)
  double dEk_rot = std::numeric_limits<double>::quiet_NaN();
  measure::WallSlip slip;
};

// The sample's entry in the run's time series (RunResults::series), with the wall speed V it
// was sheared at.
Sample shear_sample(const SampleMeasures& sample, double strain, double wall_speed);

// The contacts of the sample step and the measurements' scratch (never part of the state).
class Sampler {
 public:
  // Keeps the force-carrying contacts of a sample step for the measurements (the pair loop's
  // observer, called on every contact of that step).
  auto contact_recorder(const System& system) {
    contacts_.clear();
    return [this, grains = system.grains(), first_top = system.first_top()](const ContactRecord& r) {
      const int j = r.j < grains ? r.j : (r.j < first_top ? measure::kBottomWall : measure::kTopWall);
      contacts_.push_back({r.i, j, r.nx, r.ny, r.dx, r.dy, r.fn, r.ft, r.overlap, r.sliding});
    };
  }

  // The measurements of the sample step just integrated. While recording, fluctuations are taken
  // against the record's mean profile (mean_profile, which this sample joins first); in the
  // transient (mean_profile null) against the snapshot's own profile, as u(y) is still changing
  // there.
  SampleMeasures measure(const System& system, const WallForceSums& walls, const RunParameters& parameters,
                         measure::VelocityProfile* mean_profile) const;

  // Γ̇ of the bulk grains. Against the measured bulk shear rate γ̇ of the same snapshot (when it
  // is > 0) into the histograms: with κ = d into kappa1, and with `wide_kernels`
  // (MeasureParameters::gamma_wide_kernels) with κ = 1.5 d and 2 d into the next two. With
  // `mean_rate` (MeasureParameters::gamma_mean_rate), whatever γ̇'s sign, the κ = d values in
  // absolute units and γ̇ itself into mean_rate.
  struct GammaAccumulators {
    measure::GammaAccumulator &kappa1, &kappa1p5, &kappa2;
    measure::AbsoluteGammaSums& mean_rate;
  };
  struct GammaReadings {
    bool wide_kernels = false, mean_rate = false;
  };
  void measure_local_shear_rates(const System& system, double bulk_margin, double gamma_dot,
                                 GammaAccumulators gamma, GammaReadings readings);

  // The seed's Γ̇ (its Eq. for Γ̇(r_i, t), docs/results/definitions.md), "with u_i the horizontal
  // velocity of grain i at time t", read as the velocity between two saved snapshots:
  //
  //            Σ_j (u_i − u_j)(y_i − y_j) exp(−|Δr|²/2κ²)
  //   Γ̇_i = ───────────────────────────────────────────────,   u_i = Δx_i / Δt,
  //              Σ_j (y_i − y_j)² exp(−|Δr|²/2κ²)
  //
  // Δx_i the grain's unwrapped x displacement since the previous sample (Bodies::x_travel), Δt =
  // `elapsed` the time since then, the positions this sample's, κ = d. Against the bulk rate of
  // the same velocities (the slope of their profile, as dGamma takes the snapshot's own), when it
  // is > 0, into `per_sample`; whatever its sign, in absolute units with that rate into
  // `mean_rate` (as dGamma_mean_rate). Averaging u over Δt removes the fast part of the velocity
  // fluctuations, which at low I dominate δΓ̇ (∝ √I against γ̇ ∝ I).
  struct DisplacementGamma {
    measure::GammaAccumulator& per_sample;
    measure::AbsoluteGammaSums& mean_rate;
  };
  void measure_displacement_shear_rates(const System& system, double bulk_margin, double elapsed,
                                        DisplacementGamma gamma);

  // The normal springs' energy of the sample step's contacts (E_p with k_t = 0, times N): with
  // the kinetic energy, what the record's energy balance is kept in (RecordLedger).
  double normal_spring_energy(const System& system) const;

 private:
  std::vector<measure::Contact> contacts_;
  CellGrid coarse_grid_, wide_grid_;
  std::vector<measure::NeighbourPair> neighbours_, wide_neighbours_;
  std::vector<double> rates_, bulk_rates_, displacement_velocities_;

  // The bulk grains' entries of rates_ into bulk_rates_.
  void keep_bulk_rates(const measure::GrainsView& grains, const measure::CellGeometry& cell);
};

// Energy in the normal springs of the current positions, over the listed pairs (at the record's
// start, which need not be a sample step).
double normal_spring_energy_of_pairs(const System& system);

// P_x = Σ m_i v_x,i over the free grains
double momentum_x(const System& system);

// Overlaps of sampled contacts, in radii of the smaller grain: deepest, sum, count.
struct OverlapTally {
  double deepest = 0, sum = 0;
  std::uint64_t contacts = 0;
};
template <class A>
void serialize_value(A& a, OverlapTally& t) {
  a(t.deepest); a(t.sum); a(t.contacts);
}
// δ / min(r_i, r_j) of every touching listed pair (wall grains included), into the tally.
void tally_overlaps(const System& system, OverlapTally& tally);

}  // namespace granular::engine::run
