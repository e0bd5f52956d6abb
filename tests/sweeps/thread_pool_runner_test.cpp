// The thread-pool runner with the Plan: `jobs` tickets really run at once, every ticket
// completes exactly once, and the stop flag reaches tickets that are running.
#include "sweeps/thread_pool_runner.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

namespace granular::sweeps {
namespace {

TEST(ThreadPoolRunner, RunsAsManyTicketsAtOnceAsItHasJobsAndCompletesEachOnce) {
  std::mutex mutex;
  std::condition_variable changed;
  int inside = 0, most_inside = 0;
  std::map<std::string, int> executions;
  std::atomic<bool> stop{false};
  ThreadPoolRunner pool(
      2,
      [&](const RunTicket& ticket, const std::atomic<bool>&) {
        std::unique_lock<std::mutex> lock(mutex);
        ++executions[ticket.id];
        most_inside = std::max(most_inside, ++inside);
        changed.notify_all();
        // Hold the slot until a second ticket is inside too (or give up after a long while,
        // which would fail the test rather than hang it).
        changed.wait_for(lock, std::chrono::seconds(20), [&] { return most_inside >= 2; });
        --inside;
        return Outcome::finished;
      },
      stop);
  std::vector<RunDescription> runs;
  for (const char* id : {"a", "b", "c", "d", "e"}) runs.push_back({id});
  Plan plan(runs);
  drive(plan, pool, [] { return false; });
  EXPECT_EQ(most_inside, 2);
  EXPECT_EQ(plan.counts().finished, 5u);
  for (const auto& [id, count] : executions) EXPECT_EQ(count, 1) << id;
  EXPECT_EQ(executions.size(), 5u);
}

TEST(ThreadPoolRunner, StopReachesRunningTicketsWhichComeBackInterrupted) {
  std::atomic<bool> stop{false};
  std::atomic<int> started{0};
  ThreadPoolRunner pool(
      2,
      [&](const RunTicket&, const std::atomic<bool>& stop_flag) {
        ++started;
        while (!stop_flag) std::this_thread::yield();  // a run checks the flag between chunks
        return Outcome::interrupted;
      },
      stop);
  Plan plan({{"a"}, {"b"}, {"c"}});
  // Like a SIGTERM handler: another thread raises the flag while two runs are going.
  std::thread signal([&] {
    while (started < 2) std::this_thread::yield();
    stop = true;
  });
  drive(plan, pool, [&] { return stop.load(); });
  signal.join();
  EXPECT_EQ(plan.counts().pending, 3u);  // nothing lost: all can resume
  EXPECT_EQ(plan.counts().running, 0u);
}

TEST(ThreadPoolRunner, AnExceptionEscapingATicketIsAFailureNotACrash) {
  std::atomic<bool> stop{false};
  ThreadPoolRunner pool(
      1, [](const RunTicket&, const std::atomic<bool>&) -> Outcome { throw std::runtime_error("disk full"); }, stop);
  Plan plan({{"a"}});
  drive(plan, pool, [] { return false; });
  EXPECT_EQ(plan.run("a").state, RunState::failed);
}

}  // namespace
}  // namespace granular::sweeps
