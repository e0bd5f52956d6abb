// Parsing of what sbatch and squeue print. Every squeue text below was captured from the real
// single-node Slurm 22.05 of scripts/slurm-start.sh (`squeue -h -t all -j IDS -o '%i %T'`).
#include "server/slurm_squeue.hpp"

#include <gtest/gtest.h>

namespace granular::slurm {
namespace {

TEST(SbatchJobId, ParsableOutputGivesTheId) {
  EXPECT_EQ(parse_sbatch_job_id("1234\n"), "1234");
  EXPECT_EQ(parse_sbatch_job_id("1234;cluster-a\n"), "1234");  // multi-cluster form
}

TEST(SbatchJobId, AnythingElseIsAnErrorQuotingIt) {
  EXPECT_THROW(parse_sbatch_job_id(""), SlurmError);
  try {
    parse_sbatch_job_id("Submitted batch job 12\n");
    FAIL() << "accepted a non --parsable line";
  } catch (const SlurmError& e) {
    EXPECT_NE(std::string(e.what()).find("Submitted batch job 12"), std::string::npos) << e.what();
  }
}

// Two arrays just after submission: a throttled one with two tasks started, a plain job, and an
// array with an irregular index list.
constexpr const char* kJustSubmitted =
    "8_[2-5%2] PENDING\n"
    "9 PENDING\n"
    "10_[0,3,7-9] PENDING\n"
    "8_0 RUNNING\n"
    "8_1 RUNNING\n";

TEST(ParseSqueue, CountsTheTasksOfPendingRangesAndSplitsArrayIds) {
  auto lines = parse_squeue(kJustSubmitted);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0].job_id, "8");
  EXPECT_EQ(lines[0].tasks, 4);  // 2..5; the %2 throttle does not change the count
  EXPECT_EQ(lines[0].state, "PENDING");
  EXPECT_EQ(lines[1].job_id, "9");
  EXPECT_EQ(lines[1].tasks, 1);
  EXPECT_EQ(lines[2].job_id, "10");
  EXPECT_EQ(lines[2].tasks, 5);  // 0, 3, 7, 8, 9
  EXPECT_EQ(lines[3].job_id, "8");
  EXPECT_EQ(lines[3].tasks, 1);
  EXPECT_EQ(lines[3].state, "RUNNING");
}

TEST(ParseSqueue, SteppedRangesAndHeterogeneousComponents) {
  auto lines = parse_squeue("15_[0-8:2] PENDING\n16+0 RUNNING\n16+1 RUNNING\n");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].tasks, 5);  // 0, 2, 4, 6, 8
  EXPECT_EQ(lines[1].job_id, "16");
  EXPECT_EQ(lines[2].job_id, "16");
}

TEST(ParseSqueue, EmptyOutputAndBlankLinesMeanNoJobs) {
  EXPECT_TRUE(parse_squeue("").empty());
  EXPECT_EQ(parse_squeue("\n9 RUNNING\n\n").size(), 1u);
}

TEST(ParseSqueue, MalformedLinesAreErrorsNamingTheLine) {
  for (const char* bad : {"slurm_load_jobs error: Socket timed out\n", "8_[5-2] PENDING\n",
                          "8_x RUNNING\n", "8 RUNNING extra\n", "8\n", "abc PENDING\n"}) {
    try {
      parse_squeue(bad);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const SlurmError& e) {
      std::string first_line(bad, std::string(bad).find('\n'));
      EXPECT_NE(std::string(e.what()).find(first_line), std::string::npos) << e.what();
    }
  }
}

TEST(Summarize, OneStatusPerAskedIdWithTaskCounts) {
  auto statuses = summarize(parse_squeue(kJustSubmitted), {"8", "9", "10", "77"});
  ASSERT_EQ(statuses.size(), 4u);
  EXPECT_EQ(statuses[0].job_id, "8");
  EXPECT_EQ(statuses[0].state(), "running");
  EXPECT_EQ(statuses[0].detail(), "4 pending, 2 running");
  EXPECT_TRUE(statuses[0].active());
  EXPECT_EQ(statuses[1].state(), "pending");
  EXPECT_EQ(statuses[2].detail(), "5 pending");
  // Not listed at all: ended longer than MinJobAge ago, or never existed.
  EXPECT_FALSE(statuses[3].listed());
  EXPECT_FALSE(statuses[3].active());
  EXPECT_EQ(statuses[3].state(), "gone");
  EXPECT_EQ(statuses[3].detail(), "");
}

// Captured later: array 13 ran `exit 3`, array 14 hit its one-minute limit, array 15 finished,
// array 18 was held and then cancelled.
constexpr const char* kEnded =
    "18_[0-1] CANCELLED\n"
    "15_4 COMPLETED\n"
    "15_0 COMPLETED\n"
    "15_2 COMPLETED\n"
    "13_2 FAILED\n"
    "13_3 FAILED\n"
    "13_0 FAILED\n"
    "13_1 FAILED\n"
    "14_0 TIMEOUT\n"
    "14_1 TIMEOUT\n";

TEST(Summarize, EndedArraysReportTheirCommonFinalState) {
  auto statuses = summarize(parse_squeue(kEnded), {"13", "14", "15", "18"});
  EXPECT_EQ(statuses[0].state(), "failed");
  EXPECT_EQ(statuses[0].detail(), "4 failed");
  EXPECT_EQ(statuses[1].state(), "timeout");
  EXPECT_EQ(statuses[2].state(), "completed");
  EXPECT_EQ(statuses[3].state(), "cancelled");
  EXPECT_EQ(statuses[3].detail(), "2 cancelled");
  for (const auto& status : statuses) {
    EXPECT_FALSE(status.active()) << status.job_id;
    EXPECT_TRUE(is_final_state(status.state())) << status.job_id;
  }
}

TEST(Summarize, AnArrayStillWorkingIsActiveEvenWithEndedTasks) {
  // Captured mid-run: two tasks of array 13 failed while two still waited.
  auto statuses = summarize(parse_squeue("13_0 FAILED\n13_1 FAILED\n13_[2-3] PENDING\n"), {"13"});
  EXPECT_TRUE(statuses[0].active());
  EXPECT_EQ(statuses[0].state(), "pending");
  EXPECT_FALSE(is_final_state(statuses[0].state()));
  EXPECT_EQ(statuses[0].detail(), "2 pending, 2 failed");
}

TEST(Summarize, MixedFinalStatesAreEnded) {
  auto statuses = summarize(parse_squeue("20_0 COMPLETED\n20_1 CANCELLED\n"), {"20"});
  EXPECT_EQ(statuses[0].state(), "ended");
  EXPECT_EQ(statuses[0].detail(), "1 cancelled, 1 completed");
  EXPECT_TRUE(is_final_state("ended"));
}

TEST(StateWords, ActiveAndFinalAreComplementsForSlurmStates) {
  for (const char* state : {"PENDING", "RUNNING", "COMPLETING", "REQUEUED", "SUSPENDED"}) {
    EXPECT_TRUE(is_active_state(state)) << state;
  }
  for (const char* state : {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY",
                            "PREEMPTED", "BOOT_FAIL", "DEADLINE"}) {
    EXPECT_FALSE(is_active_state(state)) << state;
    JobStatus status{"1", {{state, 1}}};
    EXPECT_TRUE(is_final_state(status.state())) << state;
  }
  EXPECT_FALSE(is_final_state("running"));
  EXPECT_FALSE(is_final_state("pending"));
  EXPECT_FALSE(is_final_state("requeued"));
  EXPECT_TRUE(is_final_state("gone"));
}

}  // namespace
}  // namespace granular::slurm
