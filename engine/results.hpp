#pragma once
// Plain results of a run: every statistic with its block-averaging standard error. Each one
// has its line in the table engine/schema/statistic_fields.cpp (key, unit, meaning).
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace granular::engine {

// unstable: the integration broke down (NaN/inf, a grain through a wall, the wall running away).
// overlap_bound: a contact went past the linear law's validity bound (SystemParameters::
// overlap_limit): the physics left the model's range, the statistics measured before are kept.
// (Appended last: a checkpoint stores the status as its number.) Names, meanings and the store's
// states of the same names: engine/schema/run_statuses.hpp.
enum class RunStatus { running, converged, unconverged, unstable, overlap_bound };
const char* to_string(RunStatus status);

enum class Phase { preparing, transient, measuring, finished };
const char* to_string(Phase phase);

// A time average and its standard error (Flyvbjerg–Petersen block averaging).
struct Estimate {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
};

// Histogram of |Γ̇ − γ̇|/γ̇ on logarithmic bins: density[k] is the p.d.f. on [edges[k], edges[k+1]).
struct GammaHistogram {
  std::vector<double> edges;
  std::vector<double> density;
};

// One sample of the run's time series (taken every sample_strain).
struct Sample {
  double strain = 0, mu = 0, mu_bulk = 0, phi = 0, Z = 0, H = 0, Ek = 0, Ep = 0;
  double I = 0;  // the snapshot's measured bulk I
  double V = 0;  // the top wall's speed, in d sqrt(P/m)
};

struct RunResults {
  RunStatus status = RunStatus::running;
  std::string message;                // why it stopped (convergence, max_strain, instability)
  double strain = 0;                  // shear strain done, transient included
  double measuring_start_strain = NaN();  // strain where the transient ended (NaN: never)
  std::uint64_t steps = 0;            // shear steps
  std::uint64_t preparation_steps = 0;
  double dt = 0;                      // time step in sqrt(m/P)
  double wall_mass = 0;               // M_w, which δH depends on
  Estimate mu, mu_top, mu_bot, mu_bulk;
  // Z_nr is averaged over the samples whose packing keeps a non-rattler backbone (see
  // measure/contacts.hpp); non_rattler_fraction, the mean share of grains that are not rattlers
  // (0 for a sample with no backbone), says how much of the packing it describes.
  Estimate phi, I, Z, Z_nr, zeta, dZ, dEk, Ep, H;
  Estimate non_rattler_fraction;
  // The paper's ζ, the fraction of sliding contacts (zeta is sliding contacts per grain), over
  // the samples that have a contact.
  Estimate zeta_fraction;
  // The seed's readings beside ours (docs/results/definitions.md): δZ with ζ the fraction of
  // sliding contacts, over all free grains and over the bulk set; δE_p as the spread of E_p
  // over the grains (per sample, averaged); φ over the whole cell and with the overlap lenses
  // counted once.
  Estimate dZ_zeta_fraction, dZ_bulk_zeta_fraction, dEp_grains, phi_cell, phi_overlap_corrected;
  // δE_k's rotational part, ½ J (ω − ω̄)² per grain with ω̄ = −γ̇/2 (with rotational_energy; NaN
  // without): beside dEk, which is translational only.
  Estimate dEk_rot;
  // Maxwell counts on the bulk (measure::count_set): Z_bulk/dZ_bulk over every bulk grain,
  // Z_backbone/dZ_backbone over the bulk grains left by rattler removal (averaged over the
  // samples that keep one), backbone_fraction the mean share of all grains they are.
  Estimate Z_bulk, dZ_bulk, Z_backbone, dZ_backbone, backbone_fraction;
  // Measured I in the lower and upper halves of the bulk: equal (within errors) in simple shear,
  // different when the flow localizes.
  Estimate I_lower, I_upper;
  // δE_p and δH: standard deviations in time; their errors by blocking of the squared deviations.
  double dEp = NaN(), dEp_err = NaN(), dH = NaN(), dH_err = NaN(), dEg = NaN(), dGamma = NaN();
  // δE_p as the spread of the 1-strain block means of E_p (NaN with fewer than 3 blocks), and
  // δΓ̇/γ̇ with the coarse-graining width κ = 1.5 d and 2 d (dGamma: κ = d), and δΓ̇ over the
  // record's mean bulk rate rather than each sample's (dGamma_mean_rate, the seed's γ̇).
  double dEp_blocks = NaN(), dGamma_kappa1p5 = NaN(), dGamma_kappa2 = NaN(), dGamma_mean_rate = NaN();
  // δΓ̇/γ̇ with u_i each grain's x displacement since the previous sample over the time between
  // them, γ̇ the bulk rate of those velocities (dGamma_displacement; NaN without
  // gamma_displacement): the seed's velocities read as those of its saved snapshots; and the same
  // Γ̇ over the record's mean rate of those velocities, every sample in (as dGamma_mean_rate).
  double dGamma_displacement = NaN(), dGamma_displacement_mean_rate = NaN();
  // μ_top − μ_bot over the window and its block-averaged error: 0 in steady flow (the grains'
  // momentum is bounded), so |wall_imbalance| / wall_imbalance_err > ~3 means still accelerating.
  double wall_imbalance = NaN(), wall_imbalance_err = NaN();
  // Contact overlaps over the window, in radii of the smaller grain: the deepest one of any sample
  // and the mean over every sampled contact (compare with SystemParameters::overlap_limit).
  double overlap_max = NaN(), overlap_mean = NaN();
  double slip_bottom = NaN(), slip_top = NaN();  // velocity jump at each wall / V
  // The final V over the nominal V0 = I_target H / sqrt(m/P): the product of the transient's
  // rate corrections and the measuring window's rate hold (1: none), so that the slip the
  // walls took up can be traced.
  double wall_speed_factor = 1;
  // slip = slip_bottom + slip_top: γ̇_bulk H = V (1 − slip) for a linear bulk profile.
  double slip = NaN();
  double wall_pressure_ratio = NaN();            // <P_wall>/P
  double energy_balance_residual = NaN();        // (W_walls + W_hold − D − ΔE)/W_walls over the window
  GammaHistogram gamma_pdf;
  std::vector<Sample> series;  // every sample after the start of shear

 private:
  static double NaN() { return std::numeric_limits<double>::quiet_NaN(); }
};

}  // namespace granular::engine
