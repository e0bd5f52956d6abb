// The Slurm client's behaviour when Slurm is not there. (Against a real Slurm:
// tests/e2e/slurm_submit_test.cpp.)
#include "server/slurm_client.hpp"

#include <gtest/gtest.h>

namespace granular::slurm {
namespace {

using namespace std::chrono_literals;

ClientOptions without_slurm() {
  ClientOptions options;
  options.sbatch = "/nonexistent/sbatch";
  options.squeue = "/nonexistent/squeue";
  options.scancel = "/nonexistent/scancel";
  options.backoff = Backoff(2s, 10s);
  return options;
}

TEST(SlurmClient, PollBacksOffExponentiallyWhileSqueueFails) {
  SlurmClient client(without_slurm());
  const auto t0 = Backoff::Clock::time_point{} + 1000s;

  PollResult first = client.poll({"12", "13"}, t0);
  EXPECT_EQ(first.outcome, PollResult::Outcome::failed);
  EXPECT_NE(first.error.find("/nonexistent/squeue"), std::string::npos) << first.error;
  EXPECT_EQ(first.next_attempt, t0 + 2s);

  // Asked again too early: squeue is not run, the caller learns when it will be.
  PollResult early = client.poll({"12", "13"}, t0 + 1s);
  EXPECT_EQ(early.outcome, PollResult::Outcome::deferred);
  EXPECT_EQ(early.next_attempt, t0 + 2s);
  EXPECT_EQ(client.backoff().consecutive_failures(), 1);

  EXPECT_EQ(client.poll({"12"}, t0 + 2s).next_attempt, t0 + 2s + 4s);
  EXPECT_EQ(client.poll({"12"}, t0 + 6s).next_attempt, t0 + 6s + 8s);
  EXPECT_EQ(client.poll({"12"}, t0 + 14s).next_attempt, t0 + 14s + 10s);  // capped
  EXPECT_EQ(client.backoff().consecutive_failures(), 4);
}

TEST(SlurmClient, NoJobsNeedNoSqueue) {
  SlurmClient client(without_slurm());
  PollResult result = client.poll({});
  EXPECT_EQ(result.outcome, PollResult::Outcome::polled);
  EXPECT_TRUE(result.jobs.empty());
  EXPECT_EQ(client.backoff().consecutive_failures(), 0);
}

TEST(SlurmClient, SubmitAndCancelWithoutSlurmAreErrorsThatSaySo) {
  SlurmClient client(without_slurm());
  try {
    client.submit("#!/bin/bash\ntrue\n");
    FAIL() << "submitted without sbatch";
  } catch (const SlurmError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sbatch"), std::string::npos) << e.what();
  }
  EXPECT_THROW(client.cancel({"12"}), SlurmError);
}

}  // namespace
}  // namespace granular::slurm
