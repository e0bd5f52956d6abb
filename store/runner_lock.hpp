#pragma once
// The one process that executes the local runs of a database file (`granular run` or `granular
// serve`). Local runs hold no expiring lease, and such a process gives the runs left `running`
// back when it starts (reset_interrupted_runs): a second one on the same file would take over
// the first one's runs and execute them twice. So the second one refuses to start.
//
// The lock is flock(2) on "<db>.lock": the kernel releases it when the process ends, even when
// it is killed, so a crash never leaves a stale lock. Readers (`granular campaigns`, `export`,
// the HTTP handlers) and remote workers (over HTTP) do not take it.
#include <string>

#include "store/errors.hpp"

namespace granular::store {

// Another process runs this file's local runs. The message names it and says what to do.
class InUseError : public StoreError {
 public:
  using StoreError::StoreError;
};

class RunnerLock {
 public:
  // Takes the lock for `holder` (e.g. "granular serve"), or throws InUseError naming the
  // process that holds it.
  static RunnerLock acquire(const std::string& db_path, const std::string& holder);

  RunnerLock(RunnerLock&& other) noexcept;
  RunnerLock& operator=(RunnerLock&&) = delete;
  ~RunnerLock();

 private:
  explicit RunnerLock(int descriptor) : descriptor_(descriptor) {}
  int descriptor_ = -1;
};

}  // namespace granular::store
