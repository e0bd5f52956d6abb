// GET /api/schema (server/http/schema_routes.cpp): the engine's tables as served, checked row by
// row against the tables themselves, so nothing is spelled twice.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "api_server.hpp"
#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/run_statuses.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "engine/identity.hpp"
#include "server/http/api_json.hpp"
#include "server/schema_json.hpp"
#include "store/transitions.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::server {
namespace {

using nlohmann::json;
using testing::ApiTest;

TEST_F(ApiTest, SchemaServesEveryParameterStatisticAndRunStatusOfTheTables) {
  const json schema = get("/api/schema");
  const auto parameters = engine::schema::parameter_fields();
  ASSERT_EQ(schema.at("parameters").size(), parameters.size());
  const engine::RunParameters defaults = sweeps::default_sweep_run();
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    const json& row = schema["parameters"][k];
    EXPECT_EQ(row.at("name"), std::string(parameters[k].name));
    EXPECT_EQ(row.at("section"), std::string(engine::schema::section_name(parameters[k].section)));
    EXPECT_EQ(row.at("default").get<double>(), engine::schema::value_of(parameters[k], defaults)) << parameters[k].name;
    // An unbounded end is null, a bound end its number.
    if (std::isfinite(parameters[k].maximum))
      EXPECT_EQ(row.at("maximum").get<double>(), parameters[k].maximum) << parameters[k].name;
    else
      EXPECT_TRUE(row.at("maximum").is_null()) << parameters[k].name;
  }
  const auto statistics = engine::schema::statistic_fields();
  ASSERT_EQ(schema.at("statistics").size(), statistics.size());
  for (std::size_t k = 0; k < statistics.size(); ++k) {
    EXPECT_EQ(schema["statistics"][k].at("key"), std::string(statistics[k].key));
    EXPECT_EQ(schema["statistics"][k].at("reducer"), std::string(engine::schema::reducer_name(statistics[k].reducer)));
    EXPECT_EQ(schema["statistics"][k].at("series"), std::string(statistics[k].series));
    EXPECT_EQ(schema["statistics"][k].at("with_error"), statistics[k].estimate != nullptr);
  }
  // The reducers as the run applies them: a mean with its error, the finite samples' mean, a
  // time standard deviation of a column, a per-run scalar, the Γ̇ histogram.
  auto row = [&schema](std::string_view key) {
    for (const json& statistic : schema["statistics"])
      if (statistic.at("key") == key) return statistic;
    ADD_FAILURE() << key;
    return json{};
  };
  EXPECT_EQ(row("mu").at("reducer"), "mean_with_block_error");
  EXPECT_EQ(row("mu").at("series"), "mu");
  EXPECT_EQ(row("Z_nr").at("reducer"), "finite_mean_with_block_error");
  EXPECT_EQ(row("dEp").at("reducer"), "time_standard_deviation");
  EXPECT_EQ(row("dEp").at("series"), "Ep");
  EXPECT_EQ(row("dH_err").at("reducer"), "time_standard_deviation_error");
  EXPECT_EQ(row("slip_top").at("reducer"), "block_mean");
  EXPECT_EQ(row("dGamma").at("reducer"), "histogram");
  EXPECT_EQ(row("strain").at("reducer"), "scalar");
  EXPECT_EQ(row("strain").at("series"), "");
  const auto statuses = engine::schema::run_statuses();
  ASSERT_EQ(schema.at("run_statuses").size(), statuses.size());
  for (std::size_t k = 0; k < statuses.size(); ++k) {
    EXPECT_EQ(schema["run_statuses"][k].at("name"), statuses[k].name);
    EXPECT_EQ(schema["run_statuses"][k].at("measured"), statuses[k].measured);
    EXPECT_EQ(schema["run_statuses"][k].at("kind"), std::string(statuses[k].kind));
    EXPECT_EQ(schema["run_statuses"][k].at("counted_as"), engine::schema::run_status(statuses[k].counted_as).name);
  }
  const auto campaign_statuses = store::campaign_statuses();
  ASSERT_EQ(schema.at("campaign_statuses").size(), campaign_statuses.size());
  for (std::size_t k = 0; k < campaign_statuses.size(); ++k) {
    const json& row = schema["campaign_statuses"][k];
    EXPECT_EQ(row.at("name"), campaign_statuses[k].name);
    EXPECT_EQ(row.at("actions"), campaign_actions_json(campaign_statuses[k].status)) << row.dump();
    EXPECT_EQ(row.at("open"), campaign_statuses[k].open);
    EXPECT_EQ(row.at("follows_runs"), campaign_statuses[k].follows_runs);
  }
  // A second GET with the tag answers 304 (the body is the same for the server's life).
  auto first = client_->Get("/api/schema");
  ASSERT_TRUE(first);
  const std::string tag = first->get_header_value("ETag");
  ASSERT_FALSE(tag.empty());
  auto again = client_->Get("/api/schema", {{"If-None-Match", tag}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
}

// Every progress key a campaign answer has is a run status the table counts a run as, and every
// status is counted in one of them (the dashboard's progress bar reads them from the schema).
TEST_F(ApiTest, SchemaStatusesCountedAsAreTheProgressKeys) {
  const json schema = get("/api/schema");
  const json progress = progress_json(store::CampaignProgress{});
  for (const json& row : schema.at("run_statuses"))
    EXPECT_TRUE(progress.contains(row.at("counted_as").get<std::string>())) << row.dump();
}

// The example sweep the dashboard inserts is the parser's own canonical text: it parses back to
// the runs of its grid alone with every section at its default (the same run ids as before the
// example was served).
TEST_F(ApiTest, SchemaExampleSweepIsTheGridWithEverySectionAtItsDefault) {
  const json file = get("/api/schema").at("sweep_file");
  const sweeps::SweepSpec example = sweeps::parse_sweep(file.at("example").dump());
  const json grid = file.at("example").at("grid");
  const sweeps::SweepSpec bare = sweeps::parse_sweep(json{{"name", "demo"}, {"grid", grid}}.dump());
  ASSERT_EQ(example.runs.size(), 12u);
  ASSERT_EQ(example.runs.size(), bare.runs.size());
  for (std::size_t k = 0; k < example.runs.size(); ++k)
    EXPECT_EQ(engine::run_identity(example.runs[k]), engine::run_identity(bare.runs[k])) << k;
  // Its sections are the defaults served, and every key of the file is one the parser knows.
  for (const auto& [section, values] : file.at("defaults").items()) EXPECT_EQ(file["example"][section], values);
  for (const json& key : file.at("keys")) {
    json probe = {{"name", "probe"}, {"grid", grid}};
    const std::string name = key.at("key").get<std::string>();
    if (file["example"].contains(name)) continue;
    probe[name] = nullptr;  // a known key may refuse null for its type, never as an unknown key
    try {
      sweeps::parse_sweep(probe.dump());
    } catch (const sweeps::SweepError& error) {
      EXPECT_NE(error.rule().rfind("unknown key", 0), 0u) << name << ": " << error.what();
    }
  }
}

}  // namespace
}  // namespace granular::server
