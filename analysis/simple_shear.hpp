#pragma once
// Which finished runs are simple shear, the only flow the paper's laws (and so the fits and the
// crossovers) describe: a steady window was measured, the two walls carry the same shear stress
// (the grains' momentum is bounded), and the bulk shears at one rate (a linear velocity profile,
// not a band). A run that fails a test is left out of every fit and crossover of the campaign
// and listed with the rule and a reason giving its numbers. The thresholds are defined here once.
//
// Not a rule: the measured I being off the target. The fits are against the measured I, so a run
// that delivered 0.09 for a target of 0.1 is a good point at I = 0.09.
#include <optional>
#include <string>

#include "analysis/run_point.hpp"

namespace granular::analysis {

// Walls disagree when |μ_top − μ_bot| > max(kWallSigmas · σ, kWallFloor), σ the block error of the
// imbalance. 3σ: a steady run passes 99.7 % of the time; the floor 0.02 in μ is the imbalance a
// still-accelerating flow cannot hide behind a small error bar, and what issue 11 asks a steady
// run to meet (the engine's own transient test is the looser max(2σ, 0.02, momentum term)).
inline constexpr double kWallSigmas = 3;
inline constexpr double kWallFloor = 0.02;

// Localized when |I_upper − I_lower| > max(kLocalizationSigmas · σ, kLocalizationTolerance · I):
// the two halves of the bulk shear at rates more than 20 % of the measured I apart, beyond the
// noise of the two fits (σ² = σ_upper² + σ_lower²). A linear profile gives 3 % at I = 0.1 on the
// paper's scene (docs/results/steady_state.md); a shear band gives differences of order I.
inline constexpr double kLocalizationSigmas = 3;
inline constexpr double kLocalizationTolerance = 0.2;

// The rule that kept a run out, with a stable name for the API: "unstable", "failed",
// "nothing_measured", "too_short", "walls_disagree", "localized". Too short: the measured window
// is shorter than the run's own min_strain (no threshold of its own). A run stopped early (the
// overlap bound) after 0.1 strain of measuring has 10 samples, whose block errors cannot be
// trusted, and the stopping rule never judges a window that short.
enum class ExclusionRule { unstable, failed, nothing_measured, too_short, walls_disagree, localized };
const char* to_string(ExclusionRule rule);

struct Exclusion {
  ExclusionRule rule;
  std::string
      reason;  // the numbers and the threshold, e.g. "walls disagree: mu_top - mu_bot = ..."
};

// True for the statuses of a finished run that measured (or may have measured) a steady window.
bool measuring_status(const std::string& status);

// True for the statuses of a run that has not finished (pending, running) or was dropped
// (cancelled): neither used nor listed.
bool unfinished_status(const std::string& status);

// Why a finished run is left out, or nothing when its flow is simple shear. The length test needs
// measured_strain and min_strain (runs without them are not tested). The walls' test uses
// wall_imbalance, or μ_top − μ_bot with σ² = σ_top² + σ_bot² for runs of engines that did not
// report it; a test whose inputs were not measured (NaN) is not applied.
std::optional<Exclusion> simple_shear_exclusion(const RunPoint& run);

}  // namespace granular::analysis
