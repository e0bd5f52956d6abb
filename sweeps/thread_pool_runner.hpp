#pragma once
// The one pool of local workers: a Runner (sweeps/plan.hpp) that executes tickets on `jobs`
// threads, one ticket per thread at a time (one per core by default). What a ticket does is the
// injected `Execute` function; it is told to stop through the shared flag and reports how the
// ticket ended. `granular run` feeds it from its Plan (drive()); `granular serve` from the
// store's claims (server/local_workers.hpp). Nothing else in the project owns worker threads.
#include <atomic>
#include <chrono>
#include <optional>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "sweeps/plan.hpp"

namespace granular::sweeps {

class ThreadPoolRunner : public Runner {
 public:
  // `stop` is read by the executing tickets; stop() sets it, and so may a signal handler.
  using Execute = std::function<Outcome(const RunTicket&, const std::atomic<bool>& stop)>;
  ThreadPoolRunner(std::size_t jobs, Execute execute, std::atomic<bool>& stop);
  ~ThreadPoolRunner() override;  // stops and joins

  std::size_t slots() const override { return threads_.size(); }
  void start(const RunTicket& ticket) override;
  Completion wait() override;
  // wait() with a time limit, so the caller can redraw a display while runs go on.
  // Also returns (none) early once interrupt_wait() is called: new work may be ready.
  std::optional<Completion> wait_for(std::chrono::duration<double> limit);
  void interrupt_wait();
  void stop() override;

  // One per core (at least 1).
  static std::size_t default_jobs();

 private:
  void work();

  Execute execute_;
  std::atomic<bool>& stop_;
  std::mutex mutex_;
  std::condition_variable work_ready_, completion_ready_;
  std::deque<RunTicket> queue_;
  std::deque<Completion> completions_;
  bool closing_ = false;
  bool wait_interrupted_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace granular::sweeps
