#include "cli/progress_log.hpp"

#include <iostream>
#include <optional>

#include "store/store.hpp"
#include "sweeps/machine_calibration.hpp"
#include "sweeps/progress_report.hpp"

namespace granular {
namespace {

using Clock = std::chrono::steady_clock;

// What the log has said of a campaign so far.
struct Seen {
  std::int64_t revision = -1;
  std::int64_t last_finished_ms = 0;  // runs finished up to here are logged
  store::CampaignStatus status = store::CampaignStatus::active;
  double spent_at_first_sight = -1;  // model core-seconds when serve first saw it
  Clock::time_point first_sight = Clock::now(), last_summary = Clock::now();
};

}  // namespace

ProgressLog::ProgressLog(std::string db_path, ProgressLogOptions options)
    : db_path_(std::move(db_path)), options_(options) {}

ProgressLog::~ProgressLog() { stop(); }

void ProgressLog::start() {
  // What finished before the log started is not news; what finished since is, even if the first
  // look comes after it (the store's clock: Unix ms). Taken here, before any worker starts.
  log_start_ms_ = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  thread_ = std::thread([this] { loop(); });
}

void ProgressLog::stop() {
  stopping_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ProgressLog::loop() {
  std::map<std::int64_t, Seen> seen;
  while (!stopping_) {
    try {
      store::Store reader = store::Store::open_read_only(db_path_);
      for (const auto& campaign : reader.list_campaigns()) {
        Seen& known = seen[campaign.id];
        if (known.revision == campaign.revision &&
            Clock::now() - known.last_summary < options_.summary)
          continue;
        const bool first_sight = known.revision < 0;
        const auto runs = reader.runs_of_campaign(campaign.id);
        const std::int64_t logged_up_to = std::max(known.last_finished_ms, log_start_ms_);
        std::int64_t newest = logged_up_to;
        int news = 0;
        for (const auto& run : runs) {
          if (!run.finished_ms || !store::is_terminal(run.state) ||
              run.state == store::RunState::cancelled)
            continue;
          if (*run.finished_ms > logged_up_to) {
            ++news;
            std::cerr << "serve: " << campaign.name << ": " << sweeps::finished_run_line(run)
                      << "\n";
          }
          newest = std::max(newest, *run.finished_ms);
        }
        known.last_finished_ms = newest;
        // First seen already ended, but with runs that ended since the log started: it ended
        // under our eyes, and gets its summary.
        if (first_sight) known.status = news > 0 ? store::CampaignStatus::active : campaign.status;
        known.revision = campaign.revision;
        const sweeps::CostProgress cost =
            sweeps::cost_progress(runs, sweeps::cached_store_calibration(reader).constants);
        if (known.spent_at_first_sight < 0)
          known.spent_at_first_sight = cost.spent, known.first_sight = Clock::now();
        const bool ended = campaign.status != known.status;
        known.status = campaign.status;
        const bool due = campaign.status == store::CampaignStatus::active &&
                         Clock::now() - known.last_summary >= options_.summary;
        if (!ended && !due) continue;
        known.last_summary = Clock::now();
        const double elapsed =
            std::chrono::duration<double>(Clock::now() - known.first_sight).count();
        const auto eta =
            sweeps::eta_seconds(cost.left, cost.spent - known.spent_at_first_sight, elapsed);
        std::cerr << "serve: " << campaign.name << " (" << store::to_string(campaign.status)
                  << "): " << sweeps::summary_line(sweeps::progress_of(runs), cost, eta)
                  << std::endl;
      }
    } catch (const std::exception& e) {
      std::cerr << "serve: progress log: " << e.what() << "\n";
    }
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, options_.poll, [this] { return stopping_.load(); });
  }
}

}  // namespace granular
