#include "analysis/refinement_steps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "analysis/refinement_extension.hpp"

namespace granular::analysis {
namespace refinement_steps {

bool same_S(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

std::string text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}

ColumnStep stalled(std::string reason, double now) {
  ColumnStep step;
  step.kind = ColumnStep::Kind::stalled;
  step.now = now;
  step.reason = std::move(reason);
  return step;
}

ColumnStep more_strain_at_bound(ColumnStep step, const std::vector<ExistingPoint>& existing,
                                double mu_p, double S) {
  constexpr double kFinestRelTol = 0.0025;
  const ExistingPoint* lowest = nullptr;
  for (const auto& p : existing)
    if (same_S(p.mu_p, mu_p) && same_S(p.S, S) && p.I_target > 0 &&
        (!lowest || p.I_target < lowest->I_target * (1 - kSameRun)))
      lowest = &p;
  if (!lowest) return step;
  const ExistingPoint* tightest = nullptr;
  for (const auto& p : existing)
    if (same_S(p.mu_p, mu_p) && same_S(p.S, S) && p.rel_tol > 0 &&
        std::abs(p.I_target - lowest->I_target) <= kSameRun * lowest->I_target &&
        (!tightest || p.rel_tol < tightest->rel_tol))
      tightest = &p;
  if (!tightest) return step;
  if (tightest->strain_capped) {
    // A new run at that I would stop where it stopped; one that reached its max_strain can go
    // on instead (more_strain_for_fit).
    step.reason += ": its run there at rel_tol " + text(tightest->rel_tol) +
                   (tightest->continuable
                        ? std::string(" reached its max_strain without converging")
                        : std::string(" ended without converging (at its max_strain or overlap "
                                      "bound): more strain is not to be had there"));
    return step;
  }
  const double rel_tol = tightest->rel_tol / 2;
  if (rel_tol < kFinestRelTol * (1 - 1e-9)) {
    step.reason += ": its run there has rel_tol " + text(tightest->rel_tol) + " already";
    return step;
  }
  step.kind = ColumnStep::Kind::add;
  step.I_next = tightest->I_target;
  step.rel_tol = rel_tol;
  step.bracket_lo = step.bracket_hi = tightest->I_target;
  step.reason += ": the same I again with rel_tol " + text(rel_tol) + " (half its run's " +
                 text(tightest->rel_tol) + "): more strain, not more points";
  return step;
}

namespace {

// How many times its measured strain a run whose noise sets an error `now` goes on for, against
// the target `wanted`: twice the square of their ratio (σ ∝ 1/√strain; twice, as the error is
// more than that one run's), 2 to 16 times.
double noise_strain_factor(double now, double wanted) {
  return std::clamp(2 * (now / wanted) * (now / wanted), 2.0, 16.0);
}

// `run` goes on to a larger max_strain, so that its measured strain grows by `factor`.
ColumnStep go_on(ColumnStep step, const ExistingPoint& run, double factor, double max_strain_cap) {
  const std::string which = "its run at I " + text(run.I_target);
  const double measured = run.strain - run.measuring_start_strain;
  if (!(measured > 0)) return step;
  // σ ∝ 1/√(measured strain): factor times the measured strain, the same start
  const double wanted = std::ceil(run.measuring_start_strain + factor * measured);
  const double max_strain = std::min(wanted, max_strain_cap);
  if (max_strain < run.max_strain + 1) {
    step.reason += "; " + which + " has max_strain " + text(run.max_strain) +
                   ", the refinement's most (refine.max_strain " + text(max_strain_cap) + ")";
    return step;
  }
  const double reached = (max_strain - run.measuring_start_strain) / measured;
  step.kind = ColumnStep::Kind::add;
  step.I_next = run.I_target;
  step.continue_run = run.run_id;
  step.continue_to_max_strain = max_strain;
  step.reason += "; so " + which + " goes on to max_strain " + text(max_strain) + " (" +
                 text(reached) + " x its measured strain " + text(measured) + ", its noise / " +
                 text(std::sqrt(reached)) + ")" +
                 (max_strain < wanted ? ", the refinement's most (refine.max_strain)" : "") +
                 (run.checkpointed ? ", from its checkpoint at strain " + text(run.strain)
                                   : ", from the start: its checkpoint was not kept");
  return step;
}

std::string cannot_go_on(const ExistingPoint& run) {
  return run.left_out.empty() ? std::string("it did not end at its max_strain")
                              : "left out of the analysis: " + run.left_out;
}

}  // namespace

ColumnStep more_strain_on_run(ColumnStep step, const std::vector<ExistingPoint>& existing,
                              double mu_p, double S, double max_strain_cap) {
  if (step.kind != ColumnStep::Kind::stalled || !(step.noisy_I > 0) || !(step.strain_factor > 1))
    return step;
  const ExistingPoint* run = nullptr;  // the run at noisy_I: the nearest target I in ln I
  for (const auto& p : existing)
    if (same_S(p.mu_p, mu_p) && same_S(p.S, S) && p.I_target > 0 && !p.run_id.empty() &&
        (!run || std::abs(std::log(p.I_target / step.noisy_I)) <
                     std::abs(std::log(run->I_target / step.noisy_I))))
      run = &p;
  if (!run) return step;
  if (!run->continuable || !run->left_out.empty()) {
    step.reason +=
        "; its run at I " + text(run->I_target) + " cannot go on (" + cannot_go_on(*run) + ")";
    return step;
  }
  const double factor = step.strain_factor;
  return go_on(std::move(step), *run, factor, max_strain_cap);
}

ColumnStep more_strain_for_fit(ColumnStep step, const std::vector<ExistingPoint>& existing,
                               double mu_p, double S, double tolerance, double max_strain_cap) {
  if (step.kind != ColumnStep::Kind::stalled || !step.at_lower_bound || !(max_strain_cap > 0) ||
      !(step.now > tolerance) || !std::isfinite(step.now))
    return step;
  const ExistingPoint* lowest = nullptr;  // the lowest-I run of the column that can go on
  for (const auto& p : existing)
    if (same_S(p.mu_p, mu_p) && same_S(p.S, S) && p.I_target > 0 && !p.run_id.empty() &&
        p.continuable && p.left_out.empty() && (!lowest || p.I_target < lowest->I_target))
      lowest = &p;
  if (!lowest) {
    step.reason += "; no run of the column can go on to more strain";
    return step;
  }
  // σ ∝ 1/√strain, and the fit's error is more than one run's: twice the strain that would
  // bring one run's error from now to the tolerance, 2 to 16 times its measured strain.
  const double factor = noise_strain_factor(step.now, tolerance);
  step.noisy_I = lowest->I_target;
  step.strain_factor = factor;
  step.bracket_lo = step.bracket_hi = lowest->I_target;  // a fit's "bracket": the run it reads
  return go_on(std::move(step), *lowest, factor, max_strain_cap);
}

}  // namespace refinement_steps

using namespace refinement_steps;

namespace {

constexpr double kSqrt10 = 3.1622776601683795;
constexpr double kTargetOffsetChased = 0.05;  // |ln(target / measured)| above which a step maps

bool repeats(double I, const std::vector<double>& existing_I) {
  return std::any_of(existing_I.begin(), existing_I.end(),
                     [&](double e) { return std::abs(I - e) <= kSameRun * std::max(I, e); });
}

// Which run a sample is, by I: its target I, its measured I where the target is not known.
double run_I(const CrossingSample& sample) {
  return sample.I_target > 0 ? sample.I_target : sample.I;
}

// The samples of the bracket's two runs, by their measured I (none where a run is not there).
struct BracketRuns {
  const CrossingSample* below = nullptr;
  const CrossingSample* above = nullptr;
};
BracketRuns bracket_runs(const std::vector<CrossingSample>& samples, double below, double above) {
  BracketRuns runs;
  for (const auto& sample : samples) {
    if (sample.I == below) runs.below = &sample;
    if (sample.I == above) runs.above = &sample;
  }
  return runs;
}

// The target I to ask a run for, so that it measures I about `measured`: a run measures I off its
// target (by up to about 20 % at I < 1e-4 and N 500 in isostatic_stiff, by 45 % at 60 grains),
// and the secant's I is a measured one. ln(target / measured) is interpolated in ln I between the
// bracket's two runs (`below`, `above`: their measured I); `measured` itself where a run's target
// is not known.
double target_for_measured(const std::vector<CrossingSample>& samples, double below, double above,
                           double measured) {
  const auto [lo, hi] = bracket_runs(samples, below, above);
  if (!lo || !hi || !(lo->I_target > 0) || !(hi->I_target > 0) || !(hi->I > lo->I)) return measured;
  const double x = std::log(measured / lo->I) / std::log(hi->I / lo->I);
  const double offset_lo = std::log(lo->I_target / lo->I),
               offset_hi = std::log(hi->I_target / hi->I);
  return measured * std::exp(offset_lo + x * (offset_hi - offset_lo));
}

bool within(double I, IRange bounds) {
  return I >= bounds.lo * (1 - 1e-9) && I <= bounds.hi * (1 + 1e-9);
}

// A run to add at I (rounded), unless it leaves the bounds or repeats a run of the column.
ColumnStep add_at(ColumnStep step, double I, IRange bounds, const std::vector<double>& existing_I) {
  I = round_significant(std::clamp(I, bounds.lo, bounds.hi));
  // A stalled step keeps what is located (I*, its bracket): the dashboard draws them.
  const auto keeping_location = [&](ColumnStep stopped) {
    stopped.I_star = step.I_star;
    stopped.bracket_lo = step.bracket_lo;
    stopped.bracket_hi = step.bracket_hi;
    return stopped;
  };
  if (!within(I, bounds))
    return keeping_location(stalled("I " + text(I) + " is outside the bounds", step.now));
  if (repeats(I, existing_I)) {
    ColumnStep repeated =
        keeping_location(stalled(step.reason + ": would repeat the run at I " + text(I), step.now));
    repeated.repeated_I = I;
    return repeated;
  }
  step.kind = ColumnStep::Kind::add;
  step.I_next = I;
  return step;
}

// The best relative precision in I* a crossing beyond the column's end could be located to, when
// g is at zero within its noise there (|g| <= 2σ). A crossing between two runs of noise σ_g, a
// fraction x of the way in ln I, has σ_ln I* = σ_g √(x² + (1 − x)²) / |dg/d ln I|, at least
// σ_g / (√2 |dg/d ln I|) (midway); the steepest slope the end run and its neighbour allow is
// their slope plus twice its error. Beyond the end no slope is steeper on a line convex toward
// its end (the isostatic shape flattens toward its plateau at low I), and a new run there is at
// least as noisy as the end's (the same max_strain), so no placement does better.
// NaN where the end is not at zero within its noise or a run stores no error.
struct BestBeyond {
  double precision = std::numeric_limits<double>::quiet_NaN();
  double steepest_slope = 0;  // |dg/d ln I| at most, the two runs' slope + 2σ
};
BestBeyond best_precision_beyond(const CrossingSample& end, const CrossingSample& neighbour) {
  const bool errors = end.g_error > 0 && neighbour.g_error > 0 && std::isfinite(end.g_error) &&
                      std::isfinite(neighbour.g_error);
  if (!errors || std::abs(end.g) > 2 * end.g_error) return {};
  const double log_span = std::abs(std::log(neighbour.I / end.I));
  const double slope = std::abs(neighbour.g - end.g) / log_span;
  const double slope_error = std::hypot(end.g_error, neighbour.g_error) / log_span;
  BestBeyond best;
  best.steepest_slope = slope + 2 * slope_error;
  // σ_ln I* >= σ_g / (√2 |dg/d ln I|)
  best.precision = end.g_error / (std::sqrt(2.0) * best.steepest_slope);
  return best;
}

// How many times the end run's measured strain would let a crossing beyond it be located to the
// precision (σ_g ∝ 1/√strain, the neighbour as it is): the smallest factor 1.25^k, at most 16,
// after which the end is no longer at zero within its noise or best_precision_beyond is within.
double strain_factor_beyond(const CrossingSample& end, const CrossingSample& neighbour,
                            double precision) {
  double factor = 1;
  while (factor < 16) {
    factor *= 1.25;
    CrossingSample quieter = end;
    quieter.g_error = end.g_error / std::sqrt(factor);
    const BestBeyond best = best_precision_beyond(quieter, neighbour);
    if (!(best.precision > precision)) break;  // NaN: no longer at zero within its noise
  }
  return std::min(factor, 16.0);
}

// No sign change among the column's runs: extend past the end nearer to g = 0, 25 % past the
// zero predicted there (analysis/refinement_extension.hpp: on the line's shape, the end's slope
// or the chord), by a factor 2 to 10 in I; stalled where g is flat at zero within its noise at
// that end, so flat that no run beyond it could locate I* to the precision.
ColumnStep extend(const std::vector<CrossingSample>& samples, double precision, IRange bounds,
                  const std::function<double(double)>& cost_of_I,
                  const std::vector<double>& existing_I, std::optional<double> shape_exponent) {
  const CrossingSample &low = samples.front(), &high = samples.back();
  ColumnStep step;
  const std::string sign = low.g > 0 ? "g > 0" : "g < 0";
  if (samples.size() == 1) {
    const double up = std::min(low.I * kSqrt10, bounds.hi),
                 down = std::max(low.I / kSqrt10, bounds.lo);
    const bool up_open = up > low.I * (1 + kSameRun), down_open = down < low.I * (1 - kSameRun);
    if (!up_open && !down_open) return stalled("one run, and no room within the I bounds");
    const bool go_up = up_open && (!down_open || cost_of_I(up) <= cost_of_I(down));
    step.bracket_lo = step.bracket_hi = low.I;
    step.reason = "extend " + std::string(go_up ? "up" : "down") + " from the one run at I " +
                  text(low.I) + " (" + sign + "; the cheaper side first)";
    return add_at(step, go_up ? up : down, bounds, existing_I);
  }
  const bool go_down = std::abs(low.g) < std::abs(high.g);
  const CrossingSample& end = go_down ? low : high;
  const PredictedZero zero = zero_beyond_end(samples, go_down, shape_exponent);
  const double distance = std::clamp(zero.found ? 1.25 * zero.log_distance : std::log(kSqrt10),
                                     std::log(2.0), std::log(10.0));
  const double edge = go_down ? bounds.lo : bounds.hi;
  double next = std::clamp(end.I * std::exp(go_down ? -distance : distance), bounds.lo, bounds.hi);
  // Within 25 % of the bound (the margin the step keeps past the zero), to the bound itself:
  // where g keeps its sign there, the next extension would be the bound, a second dear run a few
  // per cent from the first; at the bound g's sign alone decides (sign_only).
  if (std::abs(std::log(next / edge)) < std::log(1.25)) next = edge;
  // At the bound already: the run there measured its I (near, not at, its target) and was used.
  const bool at_edge =
      std::abs(std::log(end.I / edge)) < kSameRun ||
      (std::abs(std::log(next / edge)) < kSameRun && repeats(round_significant(edge), existing_I));
  if (at_edge)
    return stalled("no crossing within the I bounds: " + sign +
                   " at every run, as far as the run at the bound I " + text(edge));
  const CrossingSample& neighbour = go_down ? samples[1] : samples[samples.size() - 2];
  if (const BestBeyond best = best_precision_beyond(end, neighbour); best.precision > precision) {
    ColumnStep noisy = stalled(
        "g is at zero within its noise at I " + text(end.I) + " (" + text(end.g) + " +- " +
        text(end.g_error) + ") and changes by at most " + text(best.steepest_slope) +
        " per e-fold in I toward I " + text(neighbour.I) + " (" + text(neighbour.g) + " +- " +
        text(neighbour.g_error) + "): a crossing beyond it is located to +- " +
        text(100 * best.precision) + " % at best (its noise over sqrt 2 times that), not " +
        text(100 * precision) + " %: less noise (more strain or more grains), not more points");
    noisy.noisy_I = run_I(end);
    noisy.bracket_lo = noisy.bracket_hi = end.I;  // extended from, as an extension would be
    noisy.strain_factor = strain_factor_beyond(end, neighbour, precision);
    return noisy;
  }
  step.bracket_lo = step.bracket_hi = end.I;
  // To the bound: the run there brackets the crossing or rules it out, by g's sign alone.
  step.sign_only = std::abs(std::log(next / edge)) < kSameRun;
  if (step.sign_only && zero.found && end.g_error > 0 && std::isfinite(end.g_error)) {
    // g is straight in τ = ((I/I_end)^γ − 1)/γ along the rule: g(I) = g_end (1 − τ(I)/τ_zero)
    const auto tau = [&](double ratio) {
      return zero.gamma > 0 ? (std::pow(ratio, zero.gamma) - 1) / zero.gamma : std::log(ratio);
    };
    const double tau_zero = tau(std::exp(go_down ? -zero.log_distance : zero.log_distance));
    const double g_there = end.g * (1 - tau(next / end.I) / tau_zero);
    // 3σ(s) <= |g| with σ(s) = σ_end √(s_end / s): s >= s_end (3 σ_end / g)²
    if (g_there * end.g > 0) {
      step.sign_end_I = run_I(end);
      step.sign_strain_factor = std::pow(3 * end.g_error / g_there, 2);
    }
  }
  const double predicted = end.I * std::exp(go_down ? -zero.log_distance : zero.log_distance);
  step.reason = "extend " + std::string(go_down ? "down" : "up") + " from I " + text(end.I) + " (" +
                sign + " at every run, |g| smaller at that end; " +
                (zero.found ? "g = 0 near I " + text(predicted) + " on " + zero.rule
                            : "no rule points to a zero beyond the end: a factor 3.16") +
                ")" + (step.sign_only ? "; at the I bound, where g's sign decides" : "");
  return add_at(step, next, bounds, existing_I);
}

}  // namespace

const char* to_string(ColumnStep::Kind kind) {
  switch (kind) {
    case ColumnStep::Kind::met:
      return "met";
    case ColumnStep::Kind::add:
      return "add";
    case ColumnStep::Kind::stalled:
      return "stalled";
  }
  return "?";
}

std::string more_strain_prefix(double max_strain) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "more strain (max_strain %.6g): ", max_strain);
  return buffer;
}

std::optional<double> more_strain_of(const std::string& reason) {
  double max_strain = 0;
  int end = -1;
  if (std::sscanf(reason.c_str(), "more strain (max_strain %lf): %n", &max_strain, &end) != 1 ||
      end < 0)
    return std::nullopt;
  return max_strain;
}

double round_significant(double x, int digits) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  const double scale = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(x))));
  return std::round(x * scale) / scale;
}

bool RefinementDecision::all_met() const {
  return !columns.empty() &&
         std::all_of(columns.begin(), columns.end(), [](const TargetColumn& c) { return c.met; });
}

ColumnStep crossing_step(double S, const std::vector<CrossingSample>& given, double common_error,
                         double precision, IRange bounds,
                         const std::function<double(double I)>& cost_of_I,
                         const std::vector<double>& existing_I,
                         std::optional<double> shape_exponent) {
  std::vector<CrossingSample> samples;
  for (const auto& s : given)
    if (std::isfinite(s.g) && s.I > 0) samples.push_back(s);
  if (samples.empty()) return stalled("no run with a finite g");
  std::sort(samples.begin(), samples.end(),
            [](const auto& l, const auto& r) { return std::tie(l.I, l.g) < std::tie(r.I, r.g); });
  const CrossingSearch search = locate_crossing(S, samples, common_error);
  if (!search.found)
    return extend(samples, precision, bounds, cost_of_I, existing_I, shape_exponent);

  const CrossingPoint& p = search.point;
  ColumnStep step;
  step.I_star = p.I;
  step.now = std::isfinite(p.I_error) ? p.I_error / p.I : std::numeric_limits<double>::infinity();
  step.bracket_lo = p.I_below;
  step.bracket_hi = p.I_above;
  if (step.now <= precision) {
    step.kind = ColumnStep::Kind::met;
    step.reason = "I* " + text(p.I) + " +- " + text(100 * step.now) + " %";
    return step;
  }
  const double lo = std::log(p.I_below), hi = std::log(p.I_above), width = hi - lo;
  // A bracket whose error is its runs' noise: the noisier of its two runs, with (twice the
  // square of error now over precision) times its measured strain (σ ∝ 1/√strain; twice, as
  // the other run keeps its noise), 2 to 16 times.
  const auto noise_limited = [&](ColumnStep s) {
    const CrossingSample* noisier = nullptr;
    for (const auto& sample : samples)
      if ((sample.I == p.I_below || sample.I == p.I_above) &&
          (!noisier || sample.g_error > noisier->g_error))
        noisier = &sample;
    if (noisier && noisier->g_error > 0) {
      s.noisy_I = run_I(*noisier);
      s.strain_factor = noise_strain_factor(s.now, precision);
    }
    return s;
  };
  if (p.sign_changes > 1) {
    step.kind = ColumnStep::Kind::stalled;
    step.reason =
        "g changes sign " + std::to_string(p.sign_changes) + " times among the runs (I* " +
        text(p.I) + " +- " + text(100 * step.now) +
        " %): the runs' noise, not their spacing, sets the error (more strain, not more points)";
    return noise_limited(step);
  }
  if (width <= precision) {
    step.kind = ColumnStep::Kind::stalled;
    step.reason = "bracket [" + text(p.I_below) + ", " + text(p.I_above) +
                  "] is narrower than the precision: the error is the runs' noise (more strain, "
                  "not more points)";
    return noise_limited(step);
  }
  const bool bisect = p.poorly_resolved || p.error_from_bracket;
  const double u =
      bisect ? 0.5 * (lo + hi) : std::clamp(std::log(p.I), lo + 0.25 * width, hi - 0.25 * width);
  // The bracket's runs measure I with relative errors ε of their own, and I* carries
  // (1 − t)ε₁ ⊕ tε₂ of them. The run added at u pairs with the run on I*'s side of the
  // bracket's middle, and wherever I* then lies between the two it leaves
  // ε_near ε_new / (ε_near ⊕ ε_new) at least, ε_new the two runs' ε interpolated in ln I to u
  // (the same max_strain; ε grows toward low I). Above the precision no placement meets it
  // (isostatic_stiff, μp 0, S 1000: ε 19 % at the run below I*, 9 % above): more strain on the
  // run whose ε weighs most.
  const auto [below, above] = bracket_runs(samples, p.I_below, p.I_above);
  const auto epsilon = [](const CrossingSample* s) {
    return s && s->I_error > 0 && std::isfinite(s->I_error) ? s->I_error / s->I : 0.0;
  };
  const double epsilon_below = epsilon(below), epsilon_above = epsilon(above);
  if (epsilon_below > 0 && epsilon_above > 0) {
    const double t = std::clamp(std::log(p.I / p.I_below) / width, 0.0, 1.0);
    const double x = (u - lo) / width;
    // ln ε_new = (1 − x) ln ε_below + x ln ε_above
    const double epsilon_new =
        std::exp((1 - x) * std::log(epsilon_below) + x * std::log(epsilon_above));
    const double epsilon_near = t < 0.5 ? epsilon_below : epsilon_above;
    // min over the pair's t of (1 − t)ε_near ⊕ tε_new
    const double best = epsilon_near * epsilon_new / std::hypot(epsilon_near, epsilon_new);
    if (best > precision) {
      const CrossingSample* heavier = (1 - t) * epsilon_below >= t * epsilon_above ? below : above;
      step.kind = ColumnStep::Kind::stalled;
      step.reason = "the bracket [" + text(p.I_below) + ", " + text(p.I_above) +
                    "]'s runs measure I to +- " + text(100 * epsilon_below) + " % and " +
                    text(100 * epsilon_above) + " % (I* " + text(p.I) + " +- " +
                    text(100 * step.now) + " %): a run added at I " + text(std::exp(u)) +
                    " leaves +- " + text(100 * best) + " % at best, not " + text(100 * precision) +
                    " %: the measured I's noise sets the error (more strain, not more points)";
      step.noisy_I = run_I(*heavier);
      step.strain_factor = noise_strain_factor(step.now, precision);
      return step;
    }
  }
  step.reason = std::string(bisect ? "bisect" : "secant step in") + " the bracket [" +
                text(p.I_below) + ", " + text(p.I_above) + "] (I* " + text(p.I) + " +- " +
                text(100 * step.now) + " %)";
  // The bracket and the step are in measured I; the run is asked for by its target, where the
  // runs measure I more than 5 % off their targets (a measured I's own error is a few per cent:
  // a smaller offset is not chased, and a run left out a few per cent away is still repeated).
  const double measured = std::exp(u);
  double target = target_for_measured(samples, p.I_below, p.I_above, measured);
  if (std::abs(std::log(target / measured)) <= kTargetOffsetChased)
    target = measured;
  else
    step.reason += "; asked at I " + text(round_significant(target)) + " to measure I " +
                   text(measured) + " (the bracket's runs measure I off their targets)";
  return add_at(step, target, bounds, existing_I);
}

ColumnStep error_step(double error_now, double tolerance, IRange bounds,
                      const std::vector<double>& existing_I) {
  ColumnStep step;
  step.now = error_now;
  if (error_now <= tolerance) {
    step.kind = ColumnStep::Kind::met;
    step.reason = "error " + text(error_now);
    return step;
  }
  if (existing_I.empty()) return stalled("no run in the column", error_now);
  const double lowest = *std::min_element(existing_I.begin(), existing_I.end());
  if (lowest <= bounds.lo * (1 + kSameRun)) {
    ColumnStep at_bound =
        stalled("error " + text(error_now) + " with a run at the lower I bound already", error_now);
    at_bound.at_lower_bound = true;
    return at_bound;
  }
  step.bracket_lo = step.bracket_hi = lowest;
  step.reason =
      "error " + text(error_now) + " > " + text(tolerance) + ": a lower I than " + text(lowest);
  return add_at(step, std::max(lowest / kSqrt10, bounds.lo), bounds, existing_I);
}

}  // namespace granular::analysis
