// The per-campaign cache of analyses: one computation per campaign version, none shared
// between campaigns, and a slow campaign never holds up another.
#include "server/http/analysis_cache.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace granular::server {
namespace {

using Cache = VersionedCache<std::string>;
using namespace std::chrono_literals;

Cache::Entry entry(std::int64_t version, std::string value) {
  return {version, std::make_shared<const std::string>(std::move(value))};
}

TEST(AnalysisCache, ComputesOncePerVersionAndAgainWhenTheCampaignChanges) {
  Cache cache;
  int computed = 0;
  const auto at = [&](std::int64_t version) {
    return cache.get(1, version, [&] { ++computed; return entry(version, "v" + std::to_string(version)); });
  };
  EXPECT_EQ(*at(3).value, "v3");
  EXPECT_EQ(*at(3).value, "v3");
  EXPECT_EQ(computed, 1);
  // An older version asked for (a reader behind the writer) is served by the newer entry.
  EXPECT_EQ(at(2).version, 3);
  EXPECT_EQ(computed, 1);
  EXPECT_EQ(*at(4).value, "v4");
  EXPECT_EQ(computed, 2);
}

TEST(AnalysisCache, ConcurrentRequestsForOneCampaignShareOneComputation) {
  Cache cache;
  std::atomic<int> computed = 0;
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::vector<std::future<std::string>> answers;
  for (int k = 0; k < 8; ++k)
    answers.push_back(std::async(std::launch::async, [&] {
      return *cache.get(7, 1, [&] {
        ++computed;
        released.wait();  // every other request arrives while this one computes
        return entry(1, "fits");
      }).value;
    }));
  std::this_thread::sleep_for(100ms);
  release.set_value();
  for (auto& answer : answers) EXPECT_EQ(answer.get(), "fits");
  EXPECT_EQ(computed.load(), 1);
}

TEST(AnalysisCache, ASlowCampaignDoesNotBlockAnotherNorItsOwnCachedVersion) {
  Cache cache;
  cache.get(1, 1, [] { return entry(1, "one at 1"); });
  std::promise<void> release;
  std::promise<void> started;
  auto slow = std::async(std::launch::async, [&] {
    return *cache.get(1, 2, [&] {
      started.set_value();
      release.get_future().wait();
      return entry(2, "one at 2");
    }).value;
  });
  started.get_future().wait();
  // Campaign 1 is being computed (version 2) and holds its slot: campaign 2 computes and
  // answers meanwhile, and campaign 1's cached version 1 is still served without waiting.
  auto other = std::async(std::launch::async, [&] { return *cache.get(2, 1, [] { return entry(1, "two"); }).value; });
  auto cached = std::async(std::launch::async, [&] { return *cache.get(1, 1, [] { return entry(1, "recomputed"); }).value; });
  ASSERT_EQ(other.wait_for(10s), std::future_status::ready);
  ASSERT_EQ(cached.wait_for(10s), std::future_status::ready);
  EXPECT_EQ(other.get(), "two");
  EXPECT_EQ(cached.get(), "one at 1");
  EXPECT_EQ(slow.wait_for(0ms), std::future_status::timeout);
  release.set_value();
  EXPECT_EQ(slow.get(), "one at 2");
  EXPECT_EQ(cache.get(1, 2, [] { return entry(2, "recomputed"); }).value->c_str(), std::string("one at 2"));
}

TEST(AnalysisCache, AFailedComputationKeepsThePreviousEntryAndIsRetried) {
  Cache cache;
  cache.get(1, 1, [] { return entry(1, "good"); });
  EXPECT_THROW(cache.get(1, 2, []() -> Cache::Entry { throw std::runtime_error("store busy"); }), std::runtime_error);
  EXPECT_EQ(*cache.get(1, 1, [] { return entry(1, "again"); }).value, "good");
  EXPECT_EQ(*cache.get(1, 2, [] { return entry(2, "retried"); }).value, "retried");
}

TEST(PerRunMemo, ComputesEachRunOnceWhileItsInputStaysTheSame) {
  PerRunMemo<std::vector<double>, double> memo;
  int computed = 0;
  const auto sum_of = [&](const std::string& run, const std::vector<double>& input) {
    return *memo.get(run, input, [&] {
      ++computed;
      double sum = 0;
      for (double x : input) sum += x;
      return sum;
    });
  };
  EXPECT_EQ(sum_of("a", {1, 2}), 3);
  EXPECT_EQ(sum_of("b", {1, 2}), 3);
  EXPECT_EQ(computed, 2);  // by run, not by value
  EXPECT_EQ(sum_of("a", {1, 2}), 3);
  EXPECT_EQ(computed, 2);
  // A run whose input changed (extended: a new histogram) is computed again, the others not.
  EXPECT_EQ(sum_of("a", {1, 2, 4}), 7);
  EXPECT_EQ(sum_of("b", {1, 2}), 3);
  EXPECT_EQ(computed, 3);
  EXPECT_EQ(memo.size(), 2u);
}

}  // namespace
}  // namespace granular::server
