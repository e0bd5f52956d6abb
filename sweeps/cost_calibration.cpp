#include "sweeps/cost_calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "engine/cost.hpp"
#include "engine/identity.hpp"

namespace granular::sweeps {
namespace {

constexpr double kReferenceStiffness = 1000;

// Which seconds the fitted runs counted: "CPU time of 25, wall time of 6".
std::string seconds_text(int runs, int cpu_runs) {
  const std::string cpu = cpu_runs > 0 ? "CPU time of " + std::to_string(cpu_runs) : "";
  const std::string wall = runs > cpu_runs ? "wall time of " + std::to_string(runs - cpu_runs) : "";
  return cpu + (!cpu.empty() && !wall.empty() ? ", " : "") + wall;
}

std::string kernel_text(RateSource source, int runs, int cpu_runs,
                        const CalibrationOrigin& origin) {
  switch (source) {
    case RateSource::compiled_in: return "compiled-in";
    case RateSource::probe:
      return "probe of " + store::iso8601_utc(origin.probe_ms) + " on " + origin.host;
    case RateSource::store_runs:
      return std::to_string(runs) + " finished runs of the store (" + seconds_text(runs, cpu_runs) +
             ")";
  }
  return "";
}

// The normal equations of weighted least squares, solved by Gauss-Jordan elimination with
// partial pivoting; columns whose diagonal vanishes (a kernel without points) come out 0.
template <std::size_t K>
std::array<double, K> solve(std::array<std::array<double, K + 1>, K> a) {
  for (std::size_t c = 0; c < K; ++c) {
    std::size_t pivot = c;
    for (std::size_t r = c + 1; r < K; ++r)
      if (std::abs(a[r][c]) > std::abs(a[pivot][c])) pivot = r;
    std::swap(a[c], a[pivot]);
    if (std::abs(a[c][c]) < 1e-300) continue;
    for (std::size_t r = 0; r < K; ++r) {
      if (r == c) continue;
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k <= K; ++k) a[r][k] -= f * a[c][k];
    }
  }
  std::array<double, K> x{};
  for (std::size_t c = 0; c < K; ++c) x[c] = std::abs(a[c][c]) < 1e-300 ? 0.0 : a[c][K] / a[c][c];
  return x;
}

// The columns of the fit: seconds per particle-step (frictionless, frictional), per grain-sample
// (without, with the Γ̇ p.d.f.), and the overhead per run.
constexpr std::size_t kColumns = 5;
using Columns = std::array<double, kColumns>;

struct LinearFit {
  Columns coefficients{};
  double misfit = std::numeric_limits<double>::infinity();
};

Columns row_of(const RunCostPoint& p, double exponent) {
  const double scaled = p.particle_steps * std::pow(p.stiffness / kReferenceStiffness, -exponent);
  return {p.frictional ? 0.0 : scaled, p.frictional ? scaled : 0.0, p.gamma_pdf ? 0.0 : p.grain_samples,
          p.gamma_pdf ? p.grain_samples : 0.0, 1.0};
}

// seconds ≈ Σ_j x_j c_j over the columns in use, minimising Σ (predicted − seconds)² / seconds.
LinearFit fit_at_exponent(const std::vector<RunCostPoint>& points, double exponent, const std::array<bool, kColumns>& use) {
  std::array<std::array<double, kColumns + 1>, kColumns> normal{};
  for (const auto& p : points) {
    Columns x = row_of(p, exponent);
    for (std::size_t j = 0; j < kColumns; ++j) x[j] = use[j] ? x[j] : 0.0;
    const double w = 1 / p.seconds;
    for (std::size_t i = 0; i < kColumns; ++i) {
      for (std::size_t j = 0; j < kColumns; ++j) normal[i][j] += w * x[i] * x[j];
      normal[i][kColumns] += w * x[i] * p.seconds;
    }
  }
  // Columns of very different sizes (particle-steps ~1e9, the overhead 1): scaled to their
  // diagonal before elimination.
  Columns scale{};
  for (std::size_t j = 0; j < kColumns; ++j) scale[j] = normal[j][j] > 0 ? 1 / std::sqrt(normal[j][j]) : 0.0;
  for (std::size_t i = 0; i < kColumns; ++i) {
    for (std::size_t j = 0; j < kColumns; ++j) normal[i][j] *= scale[i] * scale[j];
    normal[i][kColumns] *= scale[i];
  }
  LinearFit fit;
  fit.coefficients = solve<kColumns>(normal);
  for (std::size_t j = 0; j < kColumns; ++j) fit.coefficients[j] *= scale[j];
  fit.misfit = 0;
  for (const auto& p : points) {
    const Columns x = row_of(p, exponent);
    double predicted = 0;
    for (std::size_t j = 0; j < kColumns; ++j) predicted += x[j] * fit.coefficients[j];
    fit.misfit += (predicted - p.seconds) * (predicted - p.seconds) / p.seconds;
  }
  return fit;
}

// Without the columns that come out negative (a negative cost is noise), the most negative first.
LinearFit best_at_exponent(const std::vector<RunCostPoint>& points, double exponent) {
  std::array<bool, kColumns> use;
  use.fill(true);
  for (;;) {
    const LinearFit fit = fit_at_exponent(points, exponent, use);
    std::size_t worst = kColumns;
    for (std::size_t j = 2; j < kColumns; ++j)  // the rates' columns are kept (their kernel has runs)
      if (use[j] && fit.coefficients[j] < 0 && (worst == kColumns || fit.coefficients[j] < fit.coefficients[worst]))
        worst = j;
    if (worst == kColumns) return fit;
    use[worst] = false;
  }
}

}  // namespace

const char* to_string(RateSource source) {
  switch (source) {
    case RateSource::compiled_in: return "compiled-in";
    case RateSource::probe: return "probe";
    case RateSource::store_runs: return "store runs";
  }
  return "";
}

std::string CalibrationOrigin::text() const {
  const std::string strain =
      strain_runs > 0 ? "; strain model: " + std::to_string(strain_runs) + " finished runs of the store" : "";
  return rates_text() + strain;
}

std::string CalibrationOrigin::rates_text() const {
  const std::string a = kernel_text(frictionless, frictionless_runs, frictionless_cpu_runs, *this);
  if (frictionless == RateSource::store_runs && frictional == RateSource::store_runs)
    return std::to_string(frictionless_runs + frictional_runs) + " finished runs of the store (" +
           std::to_string(frictionless_runs) + " frictionless, " + std::to_string(frictional_runs) +
           " frictional; " +
           seconds_text(frictionless_runs + frictional_runs,
                        frictionless_cpu_runs + frictional_cpu_runs) +
           ")";
  if (frictionless == frictional) return a;
  return "frictionless: " + a +
         "; frictional: " + kernel_text(frictional, frictional_runs, frictional_cpu_runs, *this);
}

MachineCalibration compiled_in_calibration() { return MachineCalibration{measured_calibration(), {}}; }

MachineCalibration calibration_from_probe(const store::RateProbeRecord& probe, const MachineCalibration& base) {
  MachineCalibration out = base;
  double cpu = 0, wall = 0;
  for (bool frictional : {false, true}) {
    // Σ particle-steps / Σ CPU seconds per stiffness of this kernel
    double stiff = 0, soft = std::numeric_limits<double>::infinity();
    double stiff_steps = 0, stiff_cpu = 0, soft_steps = 0, soft_cpu = 0;
    for (const auto& m : probe.measurements) {
      if ((m.mu_p > 0) != frictional || m.cpu_seconds <= 0) continue;
      stiff = std::max(stiff, m.S), soft = std::min(soft, m.S);
      cpu += m.cpu_seconds, wall += m.wall_seconds;
    }
    if (stiff == 0) continue;
    for (const auto& m : probe.measurements) {
      if ((m.mu_p > 0) != frictional || m.cpu_seconds <= 0) continue;
      if (m.S == stiff) stiff_steps += m.particle_steps, stiff_cpu += m.cpu_seconds;
      if (m.S == soft) soft_steps += m.particle_steps, soft_cpu += m.cpu_seconds;
    }
    const double stiff_rate = stiff_steps / stiff_cpu, soft_rate = soft_steps / soft_cpu;
    // rate(S) = rate(S_stiff) (S/S_stiff)^b ⇒ b = ln(r_stiff/r_soft) / ln(S_stiff/S_soft)
    const double exponent = stiff > soft ? std::log(stiff_rate / soft_rate) / std::log(stiff / soft) : 0.0;
    const double at_reference = stiff_rate * std::pow(kReferenceStiffness / stiff, exponent);
    (frictional ? out.constants.frictional_rate : out.constants.frictionless_rate) = at_reference;
    (frictional ? out.constants.frictional_stiffness_exponent : out.constants.frictionless_stiffness_exponent) =
        exponent;
    (frictional ? out.origin.frictional : out.origin.frictionless) = RateSource::probe;
  }
  out.constants.rate_reference_stiffness = kReferenceStiffness;
  out.origin.host = probe.machine.host;
  out.origin.cpu_model = probe.machine.cpu_model;
  out.origin.probe_ms = probe.measured_ms;
  out.origin.probe_wall_over_cpu = cpu > 0 ? wall / cpu : 0;
  return out;
}

std::vector<RunCostPoint> run_cost_points(const std::vector<store::FinishedRunTiming>& runs) {
  std::vector<const store::FinishedRunTiming*> by_start;
  for (const auto& run : runs) by_start.push_back(&run);
  std::stable_sort(by_start.begin(), by_start.end(),
                   [](const auto* a, const auto* b) { return a->started_ms < b->started_ms; });
  std::set<std::string> prepared;  // the first run of a packing prepared it; the others loaded it
  std::vector<RunCostPoint> points;
  for (const auto* run : by_start) {
    // The CPU seconds are the run's cost to a core; the claim's wall time also holds whatever
    // else the machine ran meanwhile (a campaign at nice 19, other claimers, builds).
    const bool cpu_time = run->cpu_seconds && *run->cpu_seconds > 0;
    const double claim = static_cast<double>(run->finished_ms - run->started_ms) / 1000.0;
    const double seconds = cpu_time ? *run->cpu_seconds : claim;
    const bool prepares = !run->warm_started && prepared.insert(engine::preparation_text(run->parameters)).second;
    if (seconds <= 0) continue;
    const double steps = static_cast<double>(run->steps) + (prepares ? static_cast<double>(run->preparation_steps) : 0.0);
    const auto& p = run->parameters;
    const double samples = std::max(0.0, run->strain - p.convergence.transient_strain) / p.measure.sample_strain;
    points.push_back(RunCostPoint{p.point.friction > 0, p.point.stiffness, p.system.grains * steps,
                                  seconds, cpu_time, p.system.grains * samples, p.measure.gamma_pdf,
                                  claim});
  }
  return points;
}

RunRateFit fit_run_rates(const std::vector<RunCostPoint>& all, double fallback_exponent) {
  RunRateFit fit;
  for (const auto& p : all) {
    ++(p.frictional ? fit.frictional_runs : fit.frictionless_runs);
    if (p.cpu_time) ++(p.frictional ? fit.frictional_cpu_runs : fit.frictionless_cpu_runs);
  }
  std::vector<RunCostPoint> points;  // the kernels with enough runs
  for (const auto& p : all)
    if ((p.frictional ? fit.frictional_runs : fit.frictionless_runs) >= kMinRunsPerKernel) points.push_back(p);
  if (fit.frictionless_runs < kMinRunsPerKernel)
    fit.frictionless_runs = fit.frictionless_cpu_runs = 0;
  if (fit.frictional_runs < kMinRunsPerKernel) fit.frictional_runs = fit.frictional_cpu_runs = 0;
  fit.stiffness_exponent = fallback_exponent;
  if (points.empty()) return fit;
  double lowest = std::numeric_limits<double>::infinity(), highest = 0;
  for (const auto& p : points) lowest = std::min(lowest, p.stiffness), highest = std::max(highest, p.stiffness);
  fit.exponent_fitted = highest >= 3 * lowest;
  LinearFit best = best_at_exponent(points, fallback_exponent);
  if (fit.exponent_fitted)
    for (int k = 0; k <= 150; ++k) {
      const double exponent = -0.5 + 0.01 * k;
      const LinearFit trial = best_at_exponent(points, exponent);
      if (trial.misfit < best.misfit) best = trial, fit.stiffness_exponent = exponent;
    }
  if (fit.frictionless_runs > 0 && best.coefficients[0] > 0) fit.frictionless_rate = 1 / best.coefficients[0];
  if (fit.frictional_runs > 0 && best.coefficients[1] > 0) fit.frictional_rate = 1 / best.coefficients[1];
  fit.overhead_seconds = std::max(0.0, best.coefficients[4]);
  if (best.coefficients[2] > 0) fit.sample_seconds_per_grain = best.coefficients[2];
  if (best.coefficients[3] > 0) fit.gamma_pdf_sample_seconds_per_grain = best.coefficients[3];
  // Over every fitted run: one without CPU time counts its claim on both sides (its seconds
  // already hold the load), so the ratio turns the fit's seconds into claim time in a mixed store.
  double claim = 0, fitted = 0;
  for (const auto& p : points) claim += p.claim_seconds, fitted += p.seconds;
  if (fit.frictionless_cpu_runs + fit.frictional_cpu_runs > 0 && fitted > 0 && claim > 0)
    fit.claim_over_cpu = claim / fitted;
  return fit;
}

MachineCalibration refine_with_runs(const MachineCalibration& base, const RunRateFit& fit) {
  MachineCalibration out = base;
  if (!fit.frictionless_rate && !fit.frictional_rate) return out;
  out.constants.rate_reference_stiffness = kReferenceStiffness;
  out.constants.run_overhead_seconds = fit.overhead_seconds;
  out.constants.sample_seconds_per_grain = fit.sample_seconds_per_grain.value_or(0.0);
  out.constants.gamma_pdf_sample_seconds_per_grain = fit.gamma_pdf_sample_seconds_per_grain.value_or(0.0);
  out.constants.claim_over_cpu = fit.claim_over_cpu.value_or(1.0);
  if (fit.frictionless_rate) {
    out.constants.frictionless_rate = *fit.frictionless_rate;
    out.constants.frictionless_stiffness_exponent = fit.stiffness_exponent;
    out.origin.frictionless = RateSource::store_runs;
    out.origin.frictionless_runs = fit.frictionless_runs;
    out.origin.frictionless_cpu_runs = fit.frictionless_cpu_runs;
  }
  if (fit.frictional_rate) {
    out.constants.frictional_rate = *fit.frictional_rate;
    out.constants.frictional_stiffness_exponent = fit.stiffness_exponent;
    out.origin.frictional = RateSource::store_runs;
    out.origin.frictional_runs = fit.frictional_runs;
    out.origin.frictional_cpu_runs = fit.frictional_cpu_runs;
  }
  return out;
}

double censored_median(const std::vector<Bounded>& values) {
  double best = std::nan(""), best_count = std::numeric_limits<double>::infinity();
  for (const auto& candidate : values)
    for (double k : {candidate.lower, candidate.upper}) {
      if (!std::isfinite(k) || k <= 0) continue;
      int below = 0, above = 0;
      for (const auto& v : values) below += v.upper < k, above += v.lower > k;
      const double count = std::max(below, above);
      if (count < best_count || (count == best_count && k < best)) best = k, best_count = count;
    }
  return best;
}

namespace {

// One run's measured strain over the model's, as a bound (see fit_run_strains), and its grains.
struct StrainRatio {
  bool frictional = false;
  bool exact = false;  // converged past min_strain
  Bounded ratio;
  double grains = 0;
};

std::vector<StrainRatio> strain_ratios(const std::vector<store::FinishedRunTiming>& runs, const CostCalibration& base) {
  std::vector<StrainRatio> ratios;
  for (const auto& run : runs) {
    const auto& c = run.parameters.convergence;
    if (!std::isfinite(run.measuring_start_strain)) continue;
    const double model = converging_strain(run.parameters, base);
    const double measured = run.strain - run.measuring_start_strain;
    if (model <= 0 || measured <= 0) continue;
    const double ratio = measured / model;
    StrainRatio r{run.parameters.point.friction > 0, false, {ratio, ratio}, double(run.parameters.system.grains)};
    if (run.state == store::RunState::unconverged) r.ratio.upper = std::numeric_limits<double>::infinity();
    else if (run.state != store::RunState::converged) continue;  // overlap_bound: stopped by the physics
    else if (measured <= 1.05 * c.min_strain) r.ratio.lower = 0;  // converged by min_strain: at most
    else r.exact = true;
    ratios.push_back(r);
  }
  return ratios;
}

// The ratios of one kernel with v_s's exponent in N changed by `extra`: ratio (N/N_ref)^extra.
std::vector<Bounded> kernel_bounds(const std::vector<StrainRatio>& ratios, bool frictional, double extra,
                                   double reference_grains) {
  std::vector<Bounded> bounds;
  for (const auto& r : ratios) {
    if (r.frictional != frictional) continue;
    const double f = std::pow(r.grains / reference_grains, extra);
    bounds.push_back({r.ratio.lower * f, r.ratio.upper * f});
  }
  return bounds;
}

// Σ |ln(value / median)| over the exact values and the bounds the median breaks.
double scatter(const std::vector<Bounded>& bounds) {
  const double median = censored_median(bounds);
  if (!std::isfinite(median)) return 0;
  double sum = 0;
  for (const auto& b : bounds) {
    if (b.lower > median) sum += std::log(b.lower / median);
    if (b.upper < median) sum += std::log(median / b.upper);
  }
  return sum;
}

// One kernel's shear steps per strain over 1/(I dt) (see StrainFit::frictionless_steps).
std::optional<CostCalibration::StepsFactor> fit_steps_factor(
    const std::vector<store::FinishedRunTiming>& runs, bool frictional, int& fitted) {
  std::vector<std::pair<double, double>> points;  // (ln(I/0.01), ln f)
  for (const auto& run : runs) {
    const auto& p = run.parameters;
    if ((p.point.friction > 0) != frictional || run.strain < 1 || run.steps == 0) continue;
    if (run.state != store::RunState::converged && run.state != store::RunState::unconverged)
      continue;
    // f = steps / (strain / (I dt))
    const double f = static_cast<double>(run.steps) / (run.strain * engine::steps_per_strain(p));
    points.emplace_back(std::log(p.point.inertial_number / 0.01), std::log(f));
  }
  if (static_cast<int>(points.size()) < kMinRunsPerKernel) return std::nullopt;
  fitted += static_cast<int>(points.size());
  double lowest = points.front().first, highest = lowest;
  for (const auto& [x, y] : points) lowest = std::min(lowest, x), highest = std::max(highest, x);
  std::array<std::array<double, 3>, 2> normal{};
  for (const auto& [x, y] : points) {
    normal[0][0] += 1, normal[0][1] += x, normal[0][2] += y;
    normal[1][0] += x, normal[1][1] += x * x, normal[1][2] += x * y;
  }
  CostCalibration::StepsFactor factor;
  if (highest - lowest >= std::log(10.0)) {
    const auto [intercept, slope] = solve<2>(normal);
    factor.at_reference = std::exp(intercept), factor.exponent = slope;
  } else {
    factor.at_reference = std::exp(normal[0][2] / normal[0][0]);  // the mean of ln f
  }
  return factor;
}

}  // namespace

StrainFit fit_run_strains(const std::vector<store::FinishedRunTiming>& runs, const CostCalibration& base) {
  StrainFit fit;
  fit.frictionless_steps = fit_steps_factor(runs, false, fit.steps_runs);
  fit.frictional_steps = fit_steps_factor(runs, true, fit.steps_runs);
  std::vector<double> settles;
  for (const auto& run : runs)
    if (std::isfinite(run.measuring_start_strain) && run.parameters.convergence.max_transient_strain > 0)
      settles.push_back(std::max(0.0, run.measuring_start_strain - run.parameters.convergence.transient_strain));
  if (static_cast<int>(settles.size()) >= kMinRunsPerKernel) {
    std::sort(settles.begin(), settles.end());
    const std::size_t n = settles.size();
    fit.steady_start_after_transient = n % 2 ? settles[n / 2] : 0.5 * (settles[n / 2 - 1] + settles[n / 2]);
    fit.settle_runs = static_cast<int>(n);
  }
  const std::vector<StrainRatio> ratios = strain_ratios(runs, base);
  const double reference = base.variance_reference_grains;
  double fewest = std::numeric_limits<double>::infinity(), most = 0;
  for (const auto& r : ratios) fewest = std::min(fewest, r.grains), most = std::max(most, r.grains);
  double extra = 0;  // the change of v_s's exponent in N
  if (most >= 2 * fewest) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 30; ++k) {
      const double trial = 0.05 * k - base.variance_grains_exponent;
      const double s = scatter(kernel_bounds(ratios, false, trial, reference)) +
                       scatter(kernel_bounds(ratios, true, trial, reference));
      if (s < best - 1e-12) best = s, extra = trial;
    }
    fit.grains_exponent = base.variance_grains_exponent + extra;
  }
  for (bool frictional : {false, true}) {
    const bool known = std::any_of(ratios.begin(), ratios.end(),
                                   [&](const StrainRatio& r) { return r.frictional == frictional && r.exact; });
    const std::vector<Bounded> bounds = kernel_bounds(ratios, frictional, extra, reference);
    if (!known || static_cast<int>(bounds.size()) < kMinRunsPerKernel) continue;
    (frictional ? fit.frictional_variance_scale : fit.frictionless_variance_scale) = censored_median(bounds);
    (frictional ? fit.frictional_runs : fit.frictionless_runs) = static_cast<int>(bounds.size());
  }
  return fit;
}

MachineCalibration refine_with_strains(const MachineCalibration& base, const StrainFit& fit) {
  MachineCalibration out = base;
  if (fit.steady_start_after_transient) out.constants.steady_start_after_transient = *fit.steady_start_after_transient;
  if (fit.frictionless_steps) out.constants.frictionless_steps = *fit.frictionless_steps;
  if (fit.frictional_steps) out.constants.frictional_steps = *fit.frictional_steps;
  if (fit.grains_exponent && (fit.frictionless_variance_scale || fit.frictional_variance_scale))
    out.constants.variance_grains_exponent = *fit.grains_exponent;
  for (auto& v : out.constants.variance) {
    if (fit.frictionless_variance_scale) v.frictionless *= *fit.frictionless_variance_scale;
    if (fit.frictional_variance_scale) v.frictional *= *fit.frictional_variance_scale;
  }
  out.origin.strain_runs =
      std::max({fit.settle_runs, fit.frictionless_runs + fit.frictional_runs, fit.steps_runs});
  return out;
}

}  // namespace granular::sweeps
