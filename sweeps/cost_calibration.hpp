#pragma once
// The cost model's calibration on the machine at hand, and where it came from (issue 25):
//   compiled-in  sweeps::measured_calibration(), constants fitted once by bench/cost_model.py
//   probe        the rate probe of this machine and engine (sweeps/rate_probe.hpp): per kernel the
//                shear rate at S 1000 per CPU second, and its exponent in S from S 50
//   store runs   the store's finished runs of this engine on this host, per kernel with enough of
//                them: seconds of a run = particle-steps / (rate (S/1000)^b) + N samples c_sample
//                (one c without, one with the Γ̇ p.d.f.) + overhead, fitted
//                by least squares weighted by 1/seconds. A run's seconds are the CPU seconds its
//                simulation measured (cpu_seconds), what it costs a core whatever else the machine
//                ran meanwhile; a run without them (an older build's) counts its claim's wall time
//                (started → finished), which on a loaded machine also holds the others' share.
// A kernel the store has too few runs of keeps the probe's rate (or the compiled-in one). The
// store's runs also refine the strain model (fit_run_strains: γ_settle and a factor on the v_s
// per kernel). Pure arithmetic: no clock, no store.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/store.hpp"
#include "sweeps/cost.hpp"

namespace granular::sweeps {

enum class RateSource { compiled_in, probe, store_runs };
const char* to_string(RateSource source);  // "compiled-in", "probe", "store runs"

struct CalibrationOrigin {
  RateSource frictionless = RateSource::compiled_in;
  RateSource frictional = RateSource::compiled_in;
  int frictionless_runs = 0, frictional_runs = 0;  // finished runs fitted, per kernel
  int frictionless_cpu_runs = 0, frictional_cpu_runs = 0;  // of them, fitted by their CPU time
  int strain_runs = 0;  // finished runs that refined the strain model (0: the compiled-in one)
  // The probe's, when one was used (or measured); wall/CPU > 1: the core was shared meanwhile.
  std::string host, cpu_model;
  std::int64_t probe_ms = 0;
  double probe_wall_over_cpu = 0;
  // "compiled-in", "probe of 2026-12-24T05:40:00Z on vm", "31 finished runs of the store (CPU
  // time of 25, wall time of 6)", or one per kernel when they differ: "frictionless: ...;
  // frictional: ...", then "; strain model: N finished runs of the store" when they refined it
  std::string text() const;
  std::string rates_text() const;  // the rates' part of text()
};

struct MachineCalibration {
  CostCalibration constants;
  CalibrationOrigin origin;
};

// The compiled-in calibration, said so.
MachineCalibration compiled_in_calibration();

// Per kernel: Σ particle-steps / Σ CPU seconds at the stiffest scene; the exponent in S from the
// rates at the stiffest and the softest (0 with one S). A kernel without measurements keeps base's.
MachineCalibration calibration_from_probe(const store::RateProbeRecord& probe,
                                          const MachineCalibration& base = compiled_in_calibration());

// One finished run as the fit sees it: its particle-steps (preparation counted for the first run
// of each prepared packing only, as plan counts it) and its seconds: its CPU seconds when it
// measured them, else its claim's wall time.
struct RunCostPoint {
  bool frictional = false;
  double stiffness = 0;
  double particle_steps = 0;
  double seconds = 0;
  bool cpu_time = false;     // seconds are the run's CPU seconds (else its claim's wall time)
  double grain_samples = 0;  // N × samples recorded ((strain − transient_strain) / sample_strain)
  bool gamma_pdf = false;    // whether each sample measured the Γ̇ p.d.f. (costly)
  double claim_seconds = 0;  // the claim's wall time (started → finished)
};
std::vector<RunCostPoint> run_cost_points(const std::vector<store::FinishedRunTiming>& runs);

struct RunRateFit {
  std::optional<double> frictionless_rate, frictional_rate;  // at S 1000; none: too few runs
  int frictionless_runs = 0, frictional_runs = 0;
  int frictionless_cpu_runs = 0, frictional_cpu_runs = 0;  // of them, with their CPU seconds
  double stiffness_exponent = 0;  // one for both kernels (the data are thin)
  bool exponent_fitted = false;   // false: the S range was too narrow, `fallback_exponent` kept
  double overhead_seconds = 0;
  // seconds per grain per sample, without and with the Γ̇ p.d.f. (none: no such runs, or < 0)
  std::optional<double> sample_seconds_per_grain, gamma_pdf_sample_seconds_per_grain;
  // Σ claim seconds / Σ seconds fitted over the fitted runs (a run without CPU time: its claim on
  // both sides), none when no fitted run measured its CPU time: the load the wall time carries
  std::optional<double> claim_over_cpu;
};
inline constexpr int kMinRunsPerKernel = 5;
// The weighted least-squares fit (see the file comment); the exponent by a scan of [-0.5, 1] when
// the points span a factor 3 in S, else fallback_exponent.
RunRateFit fit_run_rates(const std::vector<RunCostPoint>& points, double fallback_exponent = 0);

// The strain model from the same runs: where measuring began after transient_strain (the median
// over runs with the truncation on), per kernel the steps per strain (steps_factor), and, per
// kernel, one factor on every v_s: the median of
// (measured strain) / (the model's converging_strain) over the runs, a run stopped at max_strain
// counting as "at least", one stopped at min_strain as "at most" (the median of such bounds, see
// censored_median), and v_s's exponent in N. A kernel without a run that converged past
// min_strain keeps base's v_s.
struct StrainFit {
  std::optional<double> steady_start_after_transient;
  std::optional<double> frictionless_variance_scale, frictional_variance_scale;
  // v_s's exponent in N, when the runs span a factor 2 in N: the one of [0, 1.5] that scatters the
  // ratios least about their medians (both kernels)
  std::optional<double> grains_exponent;
  // Per kernel with kMinRunsPerKernel runs that sheared at least one strain: their shear steps per
  // strain over 1/(I dt), ln f = ln f(0.01) + q ln(I/0.01) by least squares (q only when their I
  // span a decade, else 0)
  std::optional<CostCalibration::StepsFactor> frictionless_steps, frictional_steps;
  int steps_runs = 0;
  int settle_runs = 0, frictionless_runs = 0, frictional_runs = 0;
};
StrainFit fit_run_strains(const std::vector<store::FinishedRunTiming>& runs, const CostCalibration& base);

// A value known exactly (lower == upper), from below (upper infinite) or from above (lower 0).
struct Bounded {
  double lower = 0, upper = 0;
};
// The median of values some of which are only bounded: the bound k at which as few values lie
// surely below k as surely above it (the larger count the smallest); NaN for none.
double censored_median(const std::vector<Bounded>& values);

// base with the fitted kernels' rates, exponent, overhead and claim/CPU ratio (a kernel not fitted
// keeps base's rate and exponent and a zero overhead is kept when neither is fitted).
MachineCalibration refine_with_runs(const MachineCalibration& base, const RunRateFit& fit);
// base with the fitted strain model (what is not fitted stays base's).
MachineCalibration refine_with_strains(const MachineCalibration& base, const StrainFit& fit);

}  // namespace granular::sweeps
