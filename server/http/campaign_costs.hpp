#pragma once
// The campaign answer's core-hours and ETA (sweeps/progress_report.hpp), computed off the request
// path: they read every run of the campaign and run the plan's cost model on each (seconds at
// 100 000 runs), so one thread computes them, once per results_revision (a run's state or
// statistics changed), on its own read-only connection, and the answer carries the latest. The
// model is priced on the calibration `plan --db` would choose for the store
// (sweeps::cached_store_calibration), named in the answer.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "sweeps/cost_calibration.hpp"

namespace granular::server {

class CampaignCosts {
 public:
  struct Cost {
    std::int64_t results_revision = -1;  // what it was computed from; -1: nothing yet
    // core-seconds: spent measured where runs have their CPU time (measured_runs of them), the
    // model's elsewhere; left by the model
    double spent = 0, left = 0;
    int measured_runs = 0;
    sweeps::CalibrationOrigin calibration;  // the model's
    double eta_seconds = -1;             // < 0: unknown (nothing has progressed yet)
    std::int64_t computed_ms = 0;        // Unix ms: the ETA counts from here
  };

  explicit CampaignCosts(std::string db_path) : db_path_(std::move(db_path)) {}
  ~CampaignCosts();
  CampaignCosts(const CampaignCosts&) = delete;
  CampaignCosts& operator=(const CampaignCosts&) = delete;

  // The latest cost of the campaign; if it is older than `results_revision`, a new one is asked
  // for and waited for up to `wait` (a small campaign's comes in time; a huge one's later).
  Cost get(std::int64_t campaign, std::int64_t results_revision, std::chrono::milliseconds wait);

 private:
  void loop();

  std::string db_path_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::int64_t, Cost> costs_;
  std::map<std::int64_t, std::int64_t> wanted_;  // campaign -> results_revision asked for
  std::map<std::int64_t, std::chrono::steady_clock::time_point> next_allowed_;  // throttle
  bool stopping_ = false;
  std::thread thread_;  // started by the first get()
};

}  // namespace granular::server
