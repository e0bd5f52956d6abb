#pragma once
// Keeps the store's view of the Slurm jobs the service started: one batched squeue call per
// poll for every job not yet final, with the client's exponential back-off while squeue fails.
// Final states are the service's own record (workers report results); squeue forgets ended jobs
// after MinJobAge, which is then recorded as "gone" only if nothing better is known.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "server/slurm_client.hpp"
#include "store/store.hpp"

namespace granular {

class SlurmPoller {
 public:
  explicit SlurmPoller(store::SharedStore& store, std::chrono::seconds interval = std::chrono::seconds(10));
  ~SlurmPoller();
  void start();
  void stop();
  // One poll now (also what the thread does every interval). Returns how many jobs were asked.
  int poll_once();

 private:
  store::SharedStore& store_;
  std::chrono::seconds interval_;
  slurm::SlurmClient client_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
};

}  // namespace granular
