#pragma once
// The physical parameters of one run (their defaults; names, units, ranges and what each one
// affects are in the table engine/schema/parameter_fields.cpp), in the units of docs/design.md §2:
// mean grain diameter d = 1, mean grain mass m = 1, confining pressure P = 1.
// Then the stiffness S = k_n / P is k_n itself and the inertial number I = γ̇ sqrt(m/P) is γ̇.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace granular::engine {

// The three axes of the paper's phase space.
struct StatePoint {
  double stiffness = 1000.0;      // S = k_n / P
  double inertial_number = 0.01;  // target I = γ̇ sqrt(m/P); the measured I is reported
  double friction = 0.4;          // μp, Coulomb coefficient of grain-grain and grain-wall contacts
};

// The values of SystemParameters::wall_control, and their names in sweep files and flags.
inline constexpr int kInertialWall = 0;
inline constexpr int kPressureFeedbackWall = 1;

struct SystemParameters {
  int grains = 2000;               // N free grains
  double height = 50.0;            // H / d, gap between the centre lines of the wall rows
  double polydispersity = 0.2;     // w: diameters uniform in [1-w, 1+w] d
  double restitution = 0.5;        // e, the same for every pair
  double kt_over_kn = 0.5;         // k_t / k_n
  std::uint64_t seed = 1;          // grain sizes, positions and wall roughness
  double dt_fraction = 0.02;       // dt = dt_fraction * t_c(lightest pair)
  double bulk_margin = 5.0;        // width (in d) next to each wall excluded from the bulk
  double wall_mass_ratio = 1.0;    // M_w / (sum of the masses of the top wall's grains)
  // How the top wall keeps the pressure P once shear starts (kWallControlNames): 0, ours, a
  // massive body under the load P W; 1, the seed's "adjusted at each time-step to keep the
  // confining pressure P constant", a wall without inertia moved each step by a first-order
  // feedback on the pressure error (engine/dynamics/wall_feedback.hpp). The packing is prepared
  // under the massive wall in both.
  int wall_control = 0;
  // The pressure-feedback wall's gain as the time, in sqrt(m/k_n), in which it relaxes a force
  // error on its own contacts: ζ_w = wall_feedback_time × (W/d) sqrt(k_n m̄). 1, the default, is
  // the impedance of the columns of grains under it (wall_feedback.hpp); other values measure
  // what the gain does to δH.
  double wall_feedback_time = 1.0;
  // Validity bound of the linear contact law: a contact deeper than overlap_limit × the smaller
  // radius ends the run (the grains are too soft for this flow). In (0, 1].
  double overlap_limit = 0.5;
};

struct ConvergenceParameters {
  // The first transient_strain of shear is discarded: the top wall is braked there while the layer
  // settles (the run's V = c I ⟨H⟩). Every sample after it is recorded, and where the steady part
  // begins is decided from the whole record (engine/statistics/steady_state.hpp). 0 records from
  // the start of shear.
  double transient_strain = 2.0;
  // The steady part begins at this strain at the latest (the truncation is capped there). 0 turns
  // the truncation off: the record from transient_strain on is the measurement.
  double max_transient_strain = 25.0;
  double min_strain = 5.0;        // strain of the steady part before the run may stop
  double max_strain = 50.0;       // total shear strain at which the run stops `unconverged`
  double rel_tol = 0.01;          // target relative standard error of μ; 0 runs to max_strain
  // The statistics the stopping rule holds to rel_tol, as a set of bits: bit k for the k-th of
  // statistics::kStoppingStatistics (1 μ, 2 I, 4 φ, 8 Z, 16 δZ, 32 E_p, 64 δE_k); 0 means all.
  // A campaign that needs only μ(I) asks for 1 and stops as soon as μ has converged.
  std::uint64_t stopping_statistics = 0;
  // A run placed only to show a statistic's sign (a refinement's run at the edge of its I bounds,
  // where the isostatic crossing is bracketed or ruled out by δZ_bulk's sign alone) also stops
  // once that sign is settled (statistics::check_sign): 0 never, kSignStopDZBulk on δZ_bulk.
  // Asked for, so that runs without it keep their ids.
  int sign_stop = 0;
};

inline constexpr int kSignStopNone = 0;
inline constexpr int kSignStopDZBulk = 1;

struct MeasureParameters {
  double sample_strain = 0.01;  // strain between two samples
  bool gamma_pdf = true;        // measure the local shear rate Γ̇ (costly)
  // With gamma_pdf, Γ̇'s spread also at κ = 1.5 d and 2 d (dGamma_kappa1p5, dGamma_kappa2): the
  // seed's κ = d read more widely, for docs/results/definitions.md. It makes a sample's Γ̇ 4–5×
  // dearer (a whole run +21 % at I 0.1, +2 % at I 0.01), so it is asked for, not on by default.
  bool gamma_wide_kernels = false;
  // With gamma_pdf, Γ̇'s spread over the flow's mean rate, every sample in (dGamma_mean_rate): the
  // seed's normalisation beside ours (docs/results/definitions.md). Costs nothing but the Γ̇ of
  // the samples sheared backwards; asked for, so that the sweeps without it keep their run ids.
  bool gamma_mean_rate = false;
  // Each grain's fluctuating rotational kinetic energy beside the translational δE_k (dEk_rot):
  // the experiment issue 24 names for the frictional δE_k ∝ I row. Asked for, so that the sweeps
  // without it keep their run ids; without it the column is NaN.
  bool rotational_energy = false;
  // With gamma_pdf, Γ̇ also from each grain's displacement since the previous sample
  // (dGamma_displacement): the seed's "u_i the horizontal velocity of grain i at time t" read as
  // the velocity between two saved snapshots, beside ours (instantaneous). Asked for, so that the
  // sweeps without it keep their run ids; it adds one pass over the grains per step (a run +3–6 %).
  bool gamma_displacement = false;
};

struct RunParameters {
  StatePoint point;
  SystemParameters system;
  ConvergenceParameters convergence;
  MeasureParameters measure;
};

// A parameter that breaks a rule. `field` is the canonical snake_case name of the parameter
// table (engine/schema/parameter_fields.hpp), used in sweep files; the edges translate it to a
// flag or a JSON path.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string field, std::string value, std::string rule)
      : std::invalid_argument(field + " " + value + ": " + rule),
        field_(std::move(field)), value_(std::move(value)), rule_(std::move(rule)) {}
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string field_, value_, rule_;
};

// Checks every rule once, at the boundary; throws ParameterError for the first broken one.
void validate(const RunParameters& parameters);

}  // namespace granular::engine
