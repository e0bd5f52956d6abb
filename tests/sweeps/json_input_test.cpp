// The bounded JSON reader: each limit at and beyond its value, the duplicate-key refusal with
// its path, and files that are devices, directories or too large refused without being read.
#include "sweeps/json_input.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace granular::sweeps {
namespace {

std::string nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

// The refusal of `text`, "" if it was accepted.
std::string refusal(const std::string& text, const JsonLimits& limits = {}) {
  try {
    parse_json(text, limits);
  } catch (const JsonInputError& error) {
    return error.what();
  }
  return "";
}

TEST(JsonInput, SixtyFourLevelsAreReadAndSixtyFiveRefused) {
  EXPECT_EQ(refusal(nested(64)), "");
  EXPECT_EQ(refusal(nested(65)), "/: nested deeper than 64 levels (at byte 64)");
  EXPECT_EQ(refusal("{\"a\":" + nested(63) + "}"), "");
  EXPECT_NE(refusal("{\"a\":" + nested(64) + "}"), "");
}

TEST(JsonInput, SeventyThousandLevelsAreRefusedWithoutParsing) {
  // nlohmann's parser recurses once per level: this depth overflowed the stack (issue 21).
  for (const std::string& text :
       {nested(70000), "{\"grid\":" + nested(70000) + "}", std::string(70000, '{')}) {
    try {
      parse_json(text);
      ADD_FAILURE() << "accepted";
    } catch (const JsonInputError& error) {
      EXPECT_EQ(error.kind(), JsonInputError::Kind::too_deep) << error.what();
    }
  }
}

TEST(JsonInput, BracketsInsideStringsDoNotCount) {
  const std::string deep_text =
      "[\"" + std::string(100, '[') + "\\\"" + std::string(100, '{') + "\"]";
  EXPECT_EQ(refusal(deep_text), "");
}

TEST(JsonInput, TheSizeLimitIsInclusive) {
  const JsonLimits limits{16, 64};
  EXPECT_EQ(refusal("[1, 2, 3, 4, 5 ]", limits), "");  // 16 bytes
  EXPECT_EQ(refusal("[1, 2, 3, 4, 5  ]", limits), "/: is 17 bytes, more than the limit of 16");
  EXPECT_EQ(kMaxJsonBytes, 4u << 20);
}

TEST(JsonInput, DuplicateKeysAreRefusedAtTheirPath) {
  EXPECT_EQ(refusal(R"({"a": 1, "a": 2})"),
            "/a: duplicate key (a key may appear once in an object)");
  EXPECT_EQ(refusal(R"({"grid": {"S": [1], "I": [2], "S": [3]}})"),
            "/grid/S: duplicate key (a key may appear once in an object)");
  EXPECT_EQ(refusal(R"({"points": [{"S": 1}, [0, {"x": 1}], {"I": 1, "I": 1}]})"),
            "/points/2/I: duplicate key (a key may appear once in an object)");
  EXPECT_EQ(refusal(R"({"a/b": {"k": 1, "k": 1}})"),
            "/a~1b/k: duplicate key (a key may appear once in an object)");
  // the same key in sibling objects is not a duplicate
  EXPECT_EQ(refusal(R"({"a": {"k": 1}, "b": {"k": 1}, "c": [{"k": 1}, {"k": 2}]})"), "");
}

TEST(JsonInput, EmptyAndBrokenTextsNameWhatIsWrong) {
  EXPECT_EQ(refusal(""), "/: is empty: expected a JSON value");
  EXPECT_EQ(refusal(" \n"), "/: is empty: expected a JSON value");
  EXPECT_EQ(refusal("{").rfind("/: not valid JSON: ", 0), 0u);
  EXPECT_EQ(refusal("[1e400]"), "/: not valid JSON: number overflow parsing '1e400'");
  EXPECT_EQ(parse_json(R"({"x": [1, {"y": null}]})")["x"][1].contains("y"), true);
}

TEST(JsonInput, DevicesAndDirectoriesAreRefusedWithoutReading) {
  const auto start = std::chrono::steady_clock::now();
  try {
    read_json_file("/dev/zero");
    ADD_FAILURE() << "/dev/zero accepted";
  } catch (const JsonInputError& error) {
    EXPECT_EQ(std::string(error.what()),
              "/: /dev/zero: is not a regular file (a device or a socket), not a JSON file");
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  EXPECT_THROW(read_json_file("/tmp"), JsonInputError);
  try {
    read_json_file("/nonexistent/sweep.json");
    ADD_FAILURE();
  } catch (const JsonInputError& error) {
    EXPECT_EQ(error.kind(), JsonInputError::Kind::unreadable);
    EXPECT_NE(std::string(error.what()).find("/nonexistent/sweep.json: cannot read"),
              std::string::npos)
        << error.what();
  }
}

TEST(JsonInput, AFileAtTheLimitIsReadAndOneByteMoreRefused) {
  const std::string path = ::testing::TempDir() + "/json_input_limit.json";
  std::ofstream(path) << std::string(100, ' ');
  EXPECT_EQ(read_json_file(path, 100).size(), 100u);
  try {
    read_json_file(path, 99);
    ADD_FAILURE();
  } catch (const JsonInputError& error) {
    EXPECT_EQ(error.kind(), JsonInputError::Kind::too_large);
    EXPECT_NE(std::string(error.what()).find("is 100 bytes, more than the limit of 99 bytes"),
              std::string::npos)
        << error.what();
  }
  std::filesystem::remove(path);
}

TEST(JsonInput, APipeIsReadUpToTheLimit) {
  // /dev/stdin of a pipe, as `granular plan <(cat sweep.json)` gives it: bounded like a file.
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  ASSERT_EQ(::write(fds[1], "[1, 2]", 6), 6);
  ::close(fds[1]);
  EXPECT_EQ(read_json_file("/proc/self/fd/" + std::to_string(fds[0])), "[1, 2]");
  ::close(fds[0]);
}

}  // namespace
}  // namespace granular::sweeps
