#include "server/subprocess.hpp"

#include <gtest/gtest.h>

#include <system_error>

namespace granular::process {
namespace {

TEST(Subprocess, FeedsStdinAndSeparatesStdoutFromStderr) {
  Result result = run({{"sh", "-c", "tr a-z A-Z; echo oops >&2; exit 3"}, "hello\n", {}, std::chrono::seconds(30)});
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.standard_output, "HELLO\n");
  EXPECT_EQ(result.standard_error, "oops\n");
}

TEST(Subprocess, ArgumentsReachTheProgramUninterpreted) {
  Result result = run({{"printf", "%s|", "a b", "$HOME", "'q'", ";rm"}, "", {}, std::chrono::seconds(30)});
  EXPECT_EQ(result.standard_output, "a b|$HOME|'q'|;rm|");
}

TEST(Subprocess, LargeInputAndOutputDoNotDeadlock) {
  // Far more than a pipe holds (64 KiB) in both directions at once.
  std::string input(1 << 20, 'x');
  Result result = run({{"cat"}, input, {}, std::chrono::seconds(30)});
  EXPECT_TRUE(result.ok());
  EXPECT_EQ(result.standard_output.size(), input.size());
}

TEST(Subprocess, AChildThatIgnoresItsInputDoesNotKillUs) {
  // `true` exits without reading: writing the rest raises SIGPIPE, which must be absorbed.
  Result result = run({{"true"}, std::string(1 << 20, 'x'), {}, std::chrono::seconds(30)});
  EXPECT_TRUE(result.ok());
}

TEST(Subprocess, EnvironmentOverridesReachTheChildOnly) {
  Result result = run({{"sh", "-c", "echo \"$GRANULAR_TEST_VAR\""}, "", {{"GRANULAR_TEST_VAR", "v 1"}},
                       std::chrono::seconds(30)});
  EXPECT_EQ(result.standard_output, "v 1\n");
  EXPECT_EQ(std::getenv("GRANULAR_TEST_VAR"), nullptr);
}

TEST(Subprocess, AHungProgramIsKilledAtTheTimeout) {
  Result result = run({{"sleep", "30"}, "", {}, std::chrono::milliseconds(200)});
  EXPECT_TRUE(result.timed_out);
  EXPECT_EQ(result.signal, 9);
  EXPECT_FALSE(result.ok());
}

TEST(Subprocess, AMissingProgramIsASystemError) {
  EXPECT_THROW(run({{"/nonexistent/program"}, "", {}, std::chrono::seconds(5)}), std::system_error);
}

}  // namespace
}  // namespace granular::process
