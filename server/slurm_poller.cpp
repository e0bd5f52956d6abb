#include "server/slurm_poller.hpp"

#include <algorithm>

namespace granular {

SlurmPoller::SlurmPoller(store::SharedStore& store, std::chrono::seconds interval)
    : store_(store), interval_(interval) {}

SlurmPoller::~SlurmPoller() { stop(); }

void SlurmPoller::start() {
  thread_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stopping_) {
      lock.unlock();
      try {
        poll_once();
      } catch (const std::exception&) {
        // A broken squeue must not stop the service; the client backs off.
      }
      lock.lock();
      wake_.wait_for(lock, interval_, [this] { return stopping_; });
    }
  });
}

void SlurmPoller::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int SlurmPoller::poll_once() {
  std::vector<std::string> ids;
  for (const auto& job : store_.with([](store::Store& s) { return s.list_slurm_jobs(); }))
    if (!slurm::is_final_state(job.state)) ids.push_back(job.job_id);
  if (ids.empty()) return 0;
  slurm::PollResult result = client_.poll(ids);
  if (result.outcome != slurm::PollResult::Outcome::polled) return 0;
  std::vector<std::pair<std::string, std::string>> states;
  for (const auto& job : result.jobs) states.emplace_back(job.job_id, job.state());
  store_.with([&](store::Store& s) { s.update_slurm_job_states(states); });
  return static_cast<int>(ids.size());
}

}  // namespace granular
