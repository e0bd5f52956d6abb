#pragma once
// Progress for people not at a terminal (issue 21, item 17): a campaign's core-hours spent and
// left by the plan's cost model (sweeps/cost.hpp) on the machine's calibration (its callers pass
// cached_store_calibration, sweeps/machine_calibration.hpp, the one `plan --db` uses), the
// spent core-hours measured where runs recorded their CPU time, the ETA at the pace so far, and
// the plain lines `run`, `serve` and `worker` print to a log: one per finished run and a summary.
// The words are store::CampaignProgress's (finished, converged, ...), as in the API and on the
// dashboard.
#include <optional>
#include <string>
#include <vector>

#include "store/store.hpp"
#include "sweeps/cost.hpp"

namespace granular::sweeps {

// The model's core-seconds of a campaign's runs (estimate_campaign: a shared packing paid once),
// split by the strain each run has reached: a finished run's at its end, a running or pending
// one's at its latest checkpoint (a run costs its estimate per unit of its expected strain).
struct CostProgress {
  double total = 0;  // spent + left
  double spent = 0;  // every run up to the strain it reached (cancelled ones included)
  double left = 0;   // pending and running runs, from their strain to the expected end
  // spent with each run's measured CPU seconds (store::RunRecord::cpu_seconds, up to its latest
  // checkpoint or its end) in place of the model's where it has them: what the campaign used of
  // the machine. The model's `spent` stays what the ETA's pace and the refinement's budget count
  // (in the units of `left`, and the same for the same results: decisions replay).
  double spent_measured = 0;
  int measured_runs = 0;  // runs with a measured CPU time
};
CostProgress cost_progress(const std::vector<store::RunRecord>& runs,
                           const CostCalibration& calibration = measured_calibration());

// Seconds until `left` core-seconds are done, at the pace of `gained` core-seconds in `elapsed`
// wall seconds; none before anything was gained.
std::optional<double> eta_seconds(double left, double gained, double elapsed);

// x with `precision` significant digits; "-" when not finite.
std::string number_text(double x, int precision = 4);

// "1h05m", "3m07s", "12s"; "?" for none.
std::string duration_text(std::optional<double> seconds);

// A finished run for a log: id, point, status, μ ± err, strain and its wall time (and CPU time
// when measured), e.g. "run 3f2a9c01 S=1000 I=0.01 mu_p=0.4 converged mu 0.3812 +- 0.0021
// strain 12.5 in 3m07s (CPU 3m01s)".
std::string finished_run_line(const store::RunRecord& run);

// "3/16 finished (2 converged, 0 failed), 2 running, 11 pending; core-hours 0.41 spent,
// 1.9 left; ETA 25m10s", spent as spent_measured, followed by "(CPU time of 5 runs)" when runs
// have one.
std::string summary_line(const store::CampaignProgress& progress, const CostProgress& cost,
                         std::optional<double> eta);

// The campaign's counts from its runs (as the store counts them, store::CampaignProgress).
store::CampaignProgress progress_of(const std::vector<store::RunRecord>& runs);

}  // namespace granular::sweeps
