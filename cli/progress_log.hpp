#pragma once
// `granular serve` with its output in a log (not a terminal): a line per finished run, whoever
// ran it (local threads or remote workers), and every few minutes a summary per active campaign
// with core-hours spent and left and the ETA (sweeps/progress_report.hpp; issue 21, item 17).
// It reads the store on its own read-only connection, so it never waits for the writer.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace granular {

struct ProgressLogOptions {
  std::chrono::milliseconds poll{10000};      // how often the store is looked at
  std::chrono::milliseconds summary{300000};  // a summary per active campaign this often
};

class ProgressLog {
 public:
  ProgressLog(std::string db_path, ProgressLogOptions options);
  ~ProgressLog();
  void start();
  void stop();

 private:
  void loop();

  std::string db_path_;
  ProgressLogOptions options_;
  std::int64_t log_start_ms_ = 0;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace granular
