#pragma once
// `granular run` minus the terminal: a campaign's runs from the store, scheduled by a Plan,
// executed on a ThreadPoolRunner through execute_run + StoreSink (checkpoints, packing cache,
// resume), with a thread-safe board of what is running for the live display.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "store/store.hpp"
#include "sweeps/plan.hpp"

namespace granular::sweeps {

// The scheduling view of a stored run's state.
RunState plan_state(store::RunState state);
// One description per stored run, in the order given (for a Plan: the store's claim order):
// id and state. `attempts` counts failures only (an interruption is not a failed attempt).
std::vector<RunDescription> describe_runs(const std::vector<store::RunRecord>& records);

struct LiveRun {
  std::string run_id;
  engine::StatePoint point;
  engine::Progress progress;
};

// What is running now, written by the executing threads, read by the display.
class ProgressBoard {
 public:
  void update(const std::string& run_id, const engine::StatePoint& point, const engine::Progress& progress);
  void remove(const std::string& run_id);
  std::vector<LiveRun> running() const;  // by run id

 private:
  mutable std::mutex mutex_;
  std::map<std::string, LiveRun> runs_;
};

struct CampaignRunOptions {
  std::size_t jobs = 1;
  std::chrono::duration<double> checkpoint_interval{120};
};

// Executes one ticket of the campaign (the ThreadPoolRunner's Execute): claims exactly that run
// in the store, continues it from its checkpoint or a cached packing, stores its result, and
// releases it (checkpoint kept) when asked to stop.
class CampaignExecutor {
 public:
  CampaignExecutor(store::SharedStore& store, std::int64_t campaign_id, ProgressBoard& board,
                   CampaignRunOptions options);
  Outcome operator()(const RunTicket& ticket, const std::atomic<bool>& stop);
  // Set when the store handed out another run than the plan asked for (another process is
  // running this campaign); the caller should stop.
  bool conflict() const { return conflict_; }

 private:
  store::SharedStore& store_;
  std::int64_t campaign_id_;
  ProgressBoard& board_;
  CampaignRunOptions options_;
  std::atomic<int> next_worker_{1};
  std::atomic<bool> conflict_{false};
};

}  // namespace granular::sweeps
