// `granular schema` as a user runs it: the real binary prints GET /api/schema's body with --json,
// the tables in words without it, and its usage with --help.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/schema/run_statuses.hpp"
#include "server/schema_json.hpp"
#include "server/subprocess.hpp"

namespace {

granular::process::Result schema(std::vector<std::string> arguments) {
  granular::process::Request request;
  request.argv = {GRANULAR_BINARY, "schema"};
  request.argv.insert(request.argv.end(), arguments.begin(), arguments.end());
  request.timeout = std::chrono::minutes(1);
  return granular::process::run(request);
}

TEST(SchemaCommand, JsonIsExactlyTheBodyOfTheRoute) {
  const auto result = schema({"--json"});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  EXPECT_EQ(result.standard_output, granular::server::schema_text() + "\n");
}

TEST(SchemaCommand, TablesNameEveryRunStatus) {
  const auto result = schema({});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  for (const auto& row : granular::engine::schema::run_statuses())
    EXPECT_NE(result.standard_output.find(std::string("  ") + row.name + " "), std::string::npos) << row.name;
  EXPECT_NE(result.standard_output.find("dZ_bulk"), std::string::npos);
}

TEST(SchemaCommand, HelpAndUnknownFlags) {
  const auto help = schema({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.standard_output.find("granular schema [--json]"), std::string::npos) << help.standard_output;
  EXPECT_EQ(schema({"--jsn"}).exit_code, 2);
}

}  // namespace
