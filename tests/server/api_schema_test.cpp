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
#include "sweeps/sweep_spec.hpp"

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

}  // namespace
}  // namespace granular::server
