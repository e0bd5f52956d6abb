#include "analysis/simple_shear.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/schema/run_statuses.hpp"

namespace granular::analysis {
namespace {

std::string with_error(double value, double error) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  if (std::isfinite(error)) out << " +- " << error;
  return out.str();
}

std::string short_number(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

// A finite error counts; a missing one leaves only the floor.
double sigmas(double count, double error) { return std::isfinite(error) ? count * error : 0.0; }

std::optional<Exclusion> walls_test(const RunPoint& run) {
  engine::Estimate imbalance = run.wall_imbalance;
  if (!std::isfinite(imbalance.mean) && std::isfinite(run.mu_top.mean) &&
      std::isfinite(run.mu_bot.mean)) {
    // σ(μ_top − μ_bot)² = σ_top² + σ_bot², ignoring their covariance.
    imbalance = {run.mu_top.mean - run.mu_bot.mean, std::hypot(run.mu_top.error, run.mu_bot.error)};
  }
  if (!std::isfinite(imbalance.mean)) return std::nullopt;
  const double allowed = std::max(sigmas(kWallSigmas, imbalance.error), kWallFloor);
  if (std::abs(imbalance.mean) <= allowed) return std::nullopt;
  return Exclusion{
      ExclusionRule::walls_disagree,
      "walls disagree: mu_top - mu_bot = " + with_error(imbalance.mean, imbalance.error) +
          ", allowed max(3 sigma, 0.02) = " + short_number(allowed) +
          " (the flow was still accelerating)"};
}

std::optional<Exclusion> localization_test(const RunPoint& run) {
  const double lower = run.I_lower.mean, upper = run.I_upper.mean;
  if (!std::isfinite(lower) || !std::isfinite(upper) || !std::isfinite(run.I) || !(run.I > 0))
    return std::nullopt;
  const double difference = upper - lower;
  // σ of the difference of two independent fits.
  const double error = std::hypot(run.I_lower.error, run.I_upper.error);
  const double allowed =
      std::max(sigmas(kLocalizationSigmas, error), kLocalizationTolerance * run.I);
  if (std::abs(difference) <= allowed) return std::nullopt;
  return Exclusion{ExclusionRule::localized,
                   "localized: I_upper = " + with_error(upper, run.I_upper.error) +
                       ", I_lower = " + with_error(lower, run.I_lower.error) +
                       ": |difference| / I = " + short_number(std::abs(difference) / run.I) +
                       ", allowed max(3 sigma, 0.2 I) / I = " + short_number(allowed / run.I) +
                       " (the bulk does not shear uniformly)"};
}

}  // namespace

const char* to_string(ExclusionRule rule) {
  switch (rule) {
    case ExclusionRule::unstable:
      return "unstable";
    case ExclusionRule::failed:
      return "failed";
    case ExclusionRule::nothing_measured:
      return "nothing_measured";
    case ExclusionRule::too_short:
      return "too_short";
    case ExclusionRule::walls_disagree:
      return "walls_disagree";
    case ExclusionRule::localized:
      return "localized";
  }
  return "unknown";
}

bool measuring_status(const std::string& status) {
  const auto* row = engine::schema::find_run_status(status);
  return row && row->measured;
}

bool unfinished_status(const std::string& status) {
  const auto* row = engine::schema::find_run_status(status);
  return row && !row->finished;
}

std::optional<Exclusion> simple_shear_exclusion(const RunPoint& run) {
  const auto because = [&run](const char* what) {
    return run.message.empty() ? std::string(what) : run.message;
  };
  if (run.status == "failed") return Exclusion{ExclusionRule::failed, because("failed")};
  if (!measuring_status(run.status)) return Exclusion{ExclusionRule::unstable, because("unstable")};
  if (!std::isfinite(run.mu.mean))
    return Exclusion{ExclusionRule::nothing_measured,
                     run.message.find("nothing measured") != std::string::npos
                         ? run.message
                         : "nothing measured: " + because("no steady window")};
  if (std::isfinite(run.measured_strain) && std::isfinite(run.min_strain) &&
      run.measured_strain < run.min_strain)
    return Exclusion{ExclusionRule::too_short,
                     "too short: measured " + short_number(run.measured_strain) +
                         " strain, less than min_strain " + short_number(run.min_strain) + " (" +
                         because("stopped early") + ")"};
  if (auto walls = walls_test(run)) return walls;
  return localization_test(run);
}

}  // namespace granular::analysis
