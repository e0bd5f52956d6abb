#include "server/backoff.hpp"

#include <gtest/gtest.h>

namespace granular {
namespace {

using namespace std::chrono_literals;

TEST(Backoff, WaitDoublesPerConsecutiveFailureUpToTheCap) {
  Backoff backoff(1s, 5s);
  auto now = Backoff::Clock::time_point{} + 100s;
  EXPECT_TRUE(backoff.ready(now));
  std::vector<Backoff::Clock::duration> waits;
  for (int i = 0; i < 5; ++i) {
    backoff.failed(now);
    waits.push_back(backoff.current_wait());
    EXPECT_FALSE(backoff.ready(now + backoff.current_wait() - 1ms));
    EXPECT_TRUE(backoff.ready(now + backoff.current_wait()));
    now += backoff.current_wait();
  }
  std::vector<Backoff::Clock::duration> expected = {1s, 2s, 4s, 5s, 5s};
  EXPECT_EQ(waits, expected);
}

TEST(Backoff, OneSuccessStartsOver) {
  Backoff backoff(1s, 60s);
  auto now = Backoff::Clock::time_point{} + 100s;
  backoff.failed(now);
  backoff.failed(now + 1s);
  backoff.succeeded();
  EXPECT_TRUE(backoff.ready(now + 1s));
  EXPECT_EQ(backoff.consecutive_failures(), 0);
  backoff.failed(now + 2s);
  EXPECT_EQ(backoff.current_wait(), 1s);
}

}  // namespace
}  // namespace granular
