// Core-hours, ETA and the plain progress lines of a campaign (progress_report.hpp).
#include "sweeps/progress_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "sweeps/cost.hpp"

namespace granular::sweeps {

std::string number_text(double x, int precision) {
  if (!std::isfinite(x)) return "-";
  std::ostringstream out;
  out << std::setprecision(precision) << x;
  return out.str();
}

CostProgress cost_progress(const std::vector<store::RunRecord>& runs, const CostCalibration& calibration) {
  std::vector<engine::RunParameters> parameters;
  parameters.reserve(runs.size());
  for (const auto& run : runs) parameters.push_back(run.parameters);
  const CampaignEstimate estimate = estimate_campaign(parameters, calibration);
  CostProgress cost;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const RunEstimate& e = estimate.runs[k];
    const store::RunRecord& run = runs[k];
    const double per_strain = e.strain > 0 ? e.core_seconds / e.strain : 0;
    const double reached = std::isfinite(run.strain) ? std::max(0.0, run.strain) : 0;
    const bool open =
        run.state == store::RunState::pending || run.state == store::RunState::running;
    // A finished run cost what it ran (more or less than expected); an open one at least so far.
    const double spent = per_strain > 0 ? per_strain * reached : (open ? 0 : e.core_seconds);
    cost.spent += spent;
    // What an open run has still to run: from where it is (running) or from where it will go on
    // (pending: its checkpoint, or the start without one; what it ran before is spent again).
    const double from = run.state == store::RunState::running ? spent
                        : per_strain > 0 ? per_strain * run.checkpoint_strain.value_or(0)
                                         : 0;
    if (open) cost.left += std::max(0.0, e.core_seconds - from);
    cost.spent_measured += run.cpu_seconds ? *run.cpu_seconds : spent;
    if (run.cpu_seconds) ++cost.measured_runs;
  }
  cost.total = cost.spent + cost.left;
  return cost;
}

std::optional<double> eta_seconds(double left, double gained, double elapsed) {
  if (left <= 0) return 0.0;
  if (!(gained > 0) || !(elapsed > 0)) return std::nullopt;
  return left * elapsed / gained;
}

std::string duration_text(std::optional<double> seconds) {
  if (!seconds || !std::isfinite(*seconds) || *seconds < 0) return "?";
  const long s = std::lround(*seconds);
  char text[48];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  else if (s >= 60)
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%lds", s);
  return text;
}

std::string finished_run_line(const store::RunRecord& run) {
  std::ostringstream out;
  out << "run " << run.run_id.substr(0, 12) << " S=" << number_text(run.parameters.point.stiffness)
      << " I=" << number_text(run.parameters.point.inertial_number)
      << " mu_p=" << number_text(run.parameters.point.friction) << " "
      << store::to_string(run.state);
  if (run.statistics)
    out << " mu " << number_text(run.statistics->mu.mean) << " +- "
        << number_text(run.statistics->mu.error, 2);
  out << " strain " << number_text(run.strain, 3);
  if (run.started_ms && run.finished_ms)
    out << " in " << duration_text((*run.finished_ms - *run.started_ms) / 1000.0);
  if (run.cpu_seconds) out << " (CPU " << duration_text(*run.cpu_seconds) << ")";
  if ((run.state == store::RunState::failed || run.state == store::RunState::unstable) &&
      !run.message.empty())
    out << ": " << run.message;
  return out.str();
}

std::string summary_line(const store::CampaignProgress& p, const CostProgress& cost,
                         std::optional<double> eta) {
  std::ostringstream out;
  out << p.finished() << "/" << p.total << " finished (" << p.converged << " converged, "
      << p.failed << " failed), " << p.running << " running, " << p.pending << " pending";
  if (p.cancelled) out << ", " << p.cancelled << " cancelled";
  out << "; core-hours " << number_text(cost.spent_measured / 3600, 3) << " spent";
  if (cost.measured_runs > 0) out << " (CPU time of " << cost.measured_runs << " runs)";
  out << ", " << number_text(cost.left / 3600, 3) << " left; ETA " << duration_text(eta);
  return out.str();
}

store::CampaignProgress progress_of(const std::vector<store::RunRecord>& runs) {
  store::CampaignProgress p;
  p.total = static_cast<int>(runs.size());
  for (const auto& run : runs) {
    switch (run.state) {
      case store::RunState::pending:
        ++p.pending;
        break;
      case store::RunState::running:
        ++p.running;
        break;
      case store::RunState::converged:
        ++p.converged;
        break;
      case store::RunState::unconverged:
        ++p.unconverged;
        break;
      case store::RunState::unstable:
      case store::RunState::failed:
        ++p.failed;
        break;
      case store::RunState::overlap_bound:
        ++p.overlap_bound;
        break;
      case store::RunState::cancelled:
        ++p.cancelled;
        break;
    }
  }
  return p;
}

}  // namespace granular::sweeps
