#pragma once
// Exponential back-off for retrying a remote call (squeue, a server that restarts): after each
// consecutive failure the wait doubles, up to a cap; one success resets it. The caller passes
// the time, so the policy is tested without sleeping.
//
//   Backoff backoff;                       // 1 s, 2 s, 4 s, ... at most 60 s
//   if (backoff.ready(now)) { if (call()) backoff.succeeded(); else backoff.failed(now); }
#include <algorithm>
#include <chrono>

namespace granular {

class Backoff {
 public:
  using Clock = std::chrono::steady_clock;

  explicit Backoff(Clock::duration first = std::chrono::seconds(1),
                   Clock::duration longest = std::chrono::seconds(60))
      : first_(first), longest_(longest) {}

  // May the call be tried now?
  bool ready(Clock::time_point now) const { return failures_ == 0 || now >= next_attempt_; }

  // wait_n = min(first · 2^(n-1), longest) after the n-th consecutive failure.
  void failed(Clock::time_point now) {
    wait_ = failures_ == 0 ? first_ : std::min(wait_ * 2, longest_);
    ++failures_;
    next_attempt_ = now + wait_;
  }

  void succeeded() {
    failures_ = 0;
    wait_ = Clock::duration::zero();
  }

  int consecutive_failures() const { return failures_; }
  Clock::duration current_wait() const { return wait_; }
  Clock::time_point next_attempt() const { return next_attempt_; }

 private:
  Clock::duration first_, longest_;
  Clock::duration wait_ = Clock::duration::zero();
  Clock::time_point next_attempt_{};
  int failures_ = 0;
};

}  // namespace granular
