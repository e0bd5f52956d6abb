#include "sweeps/thread_pool_runner.hpp"

#include <exception>

namespace granular::sweeps {

ThreadPoolRunner::ThreadPoolRunner(std::size_t jobs, Execute execute, std::atomic<bool>& stop)
    : execute_(std::move(execute)), stop_(stop) {
  if (jobs == 0) jobs = 1;
  for (std::size_t k = 0; k < jobs; ++k) threads_.emplace_back([this] { work(); });
}

ThreadPoolRunner::~ThreadPoolRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  work_ready_.notify_all();
  for (auto& thread : threads_) thread.join();
}

std::size_t ThreadPoolRunner::default_jobs() {
  unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : cores;
}

void ThreadPoolRunner::start(const RunTicket& ticket) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(ticket);
  }
  work_ready_.notify_one();
}

Runner::Completion ThreadPoolRunner::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  completion_ready_.wait(lock, [this] { return !completions_.empty(); });
  Completion completion = completions_.front();
  completions_.pop_front();
  return completion;
}

std::optional<Runner::Completion> ThreadPoolRunner::wait_for(std::chrono::duration<double> limit) {
  std::unique_lock<std::mutex> lock(mutex_);
  completion_ready_.wait_for(lock, limit, [this] { return !completions_.empty() || wait_interrupted_; });
  wait_interrupted_ = false;
  if (completions_.empty()) return std::nullopt;
  Completion completion = completions_.front();
  completions_.pop_front();
  return completion;
}

void ThreadPoolRunner::interrupt_wait() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    wait_interrupted_ = true;
  }
  completion_ready_.notify_all();
}

void ThreadPoolRunner::stop() { stop_ = true; }

void ThreadPoolRunner::work() {
  for (;;) {
    RunTicket ticket;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_ready_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing
      ticket = queue_.front();
      queue_.pop_front();
    }
    Outcome outcome;
    try {
      // A ticket started after stop() was asked still goes through execute(), which sees the
      // flag at once and reports it interrupted.
      outcome = execute_(ticket, stop_);
    } catch (const std::exception&) {
      outcome = Outcome::failed;  // execute() records its own failures; this is a last resort
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      completions_.push_back({ticket.id, outcome});
    }
    completion_ready_.notify_one();
  }
}

}  // namespace granular::sweeps
