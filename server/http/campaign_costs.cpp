#include "server/http/campaign_costs.hpp"

#include <algorithm>
#include <optional>

#include "store/store.hpp"
#include "sweeps/machine_calibration.hpp"
#include "sweeps/progress_report.hpp"

namespace granular::server {

CampaignCosts::~CampaignCosts() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

CampaignCosts::Cost CampaignCosts::get(std::int64_t campaign, std::int64_t results_revision,
                                       std::chrono::milliseconds wait) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto fresh = [&] { return costs_[campaign].results_revision >= results_revision; };
  if (fresh()) return costs_[campaign];
  if (!thread_.joinable()) thread_ = std::thread([this] { loop(); });
  wanted_[campaign] = std::max(wanted_[campaign], results_revision);
  changed_.notify_all();
  // Only the first cost is waited for; later, the previous one answers until the new one is in.
  if (costs_[campaign].results_revision < 0) changed_.wait_for(lock, wait, fresh);
  return costs_[campaign];
}

void CampaignCosts::loop() {
  std::optional<store::Store> reader;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return stopping_ || !wanted_.empty(); });
    if (stopping_) return;
    const auto [campaign, asked] = *wanted_.begin();
    // A running campaign changes all the time: each is recomputed at most every 5 s, or five
    // times as long as its last computation took, so the thread stays a small share of a core.
    const auto now = std::chrono::steady_clock::now();
    if (auto next = next_allowed_.find(campaign);
        next != next_allowed_.end() && now < next->second) {
      changed_.wait_until(lock, next->second, [this] { return stopping_; });
      continue;
    }
    wanted_.erase(wanted_.begin());
    lock.unlock();
    Cost cost;
    try {
      if (!reader) reader.emplace(store::Store::open_read_only(db_path_));
      // The revision before the runs: the cost is of that revision or newer.
      const auto revisions = reader->find_campaign_revisions(std::to_string(campaign));
      const auto runs = reader->runs_of_campaign(campaign);
      const sweeps::MachineCalibration calibration = sweeps::cached_store_calibration(*reader);
      const sweeps::CostProgress model = sweeps::cost_progress(runs, calibration.constants);
      std::optional<std::int64_t> first_start;
      for (const auto& run : runs)
        if (run.started_ms)
          first_start = std::min(first_start.value_or(*run.started_ms), *run.started_ms);
      cost.computed_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
      // At the pace since the campaign's first run started, in the model's core-seconds (those of
      // `left`: a model off by a factor is off by it in both).
      const auto eta = sweeps::eta_seconds(
          model.left, model.spent, first_start ? (cost.computed_ms - *first_start) / 1000.0 : 0);
      cost.spent = model.spent_measured;
      cost.measured_runs = model.measured_runs;
      cost.calibration = calibration.origin;
      cost.left = model.left;
      cost.eta_seconds = eta.value_or(-1);
      cost.results_revision = std::max(asked, revisions ? revisions->results_revision : asked);
    } catch (const std::exception&) {
      // An unreadable moment (e.g. the file replaced): the answer goes without; asked again later.
      reader.reset();
    }
    const auto took = std::chrono::steady_clock::now() - now;
    lock.lock();
    next_allowed_[campaign] =
        std::chrono::steady_clock::now() +
        std::max<std::chrono::steady_clock::duration>(std::chrono::seconds(5), 5 * took);
    if (cost.results_revision >= 0 && cost.results_revision >= costs_[campaign].results_revision)
      costs_[campaign] = cost;
    changed_.notify_all();
  }
}

}  // namespace granular::server
