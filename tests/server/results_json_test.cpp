// The single JSON/CSV mapping of a run's statistics.
#include "server/results_json.hpp"
#include "tests/design_keys.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace granular::server {
namespace {

engine::RunResults measured_results() {
  engine::RunResults r;
  r.status = engine::RunStatus::converged;
  r.message = "relative error 0.009 <= 0.01";
  r.strain = 7.5;
  r.steps = 123456;
  r.mu = {0.38, 0.004};
  r.phi = {0.81, 0.001};
  r.slip_bottom = 0.01, r.slip_top = 0.03, r.slip = 0.04;
  r.gamma_pdf = {{0.1, 1.0, 10.0}, {0.5, 0.05}};
  return r;
}

TEST(ResultsJson, EveryEstimateCarriesItsErrorAndTheDesignKeysArePresent) {
  const engine::RunParameters p;
  const nlohmann::json json = results_to_json(p, measured_results(), RunCost{12.5, 3.2e6});
  EXPECT_EQ(json.at("status"), "converged");
  EXPECT_DOUBLE_EQ(json.at("mu").get<double>(), 0.38);
  EXPECT_DOUBLE_EQ(json.at("mu_err").get<double>(), 0.004);
  EXPECT_DOUBLE_EQ(json.at("phi_err").get<double>(), 0.001);
  EXPECT_DOUBLE_EQ(json.at("S").get<double>(), p.point.stiffness);
  EXPECT_DOUBLE_EQ(json.at("I_target").get<double>(), p.point.inertial_number);
  EXPECT_EQ(json.at("steps").get<std::uint64_t>(), 123456u);
  EXPECT_DOUBLE_EQ(json.at("particle_steps_per_second").get<double>(), 3.2e6);
  EXPECT_DOUBLE_EQ(json.at("slip").get<double>(), 0.04);
  EXPECT_EQ(json.at("gamma_pdf").at("edges").size(), 3u);
  EXPECT_DOUBLE_EQ(json.at("gamma_pdf").at("density")[1].get<double>(), 0.05);
  EXPECT_TRUE(json.contains("status"));
  // Every parameter of the table is in the output (I and height under their _target names).
  for (const char* key : {"dt_fraction", "wall_mass_ratio", "restitution", "max_strain", "gamma_pdf_measured"})
    EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_TRUE(json.at("gamma_pdf").is_object());  // the histogram keeps its key
  for (const char* key : granular::testing::kDesignNumericKeys) EXPECT_TRUE(json.contains(key)) << key;
}

TEST(ResultsJson, UnmeasuredValuesAreNullNotNaN) {
  const nlohmann::json json =
      results_to_json(engine::RunParameters{}, measured_results(), RunCost{});
  EXPECT_TRUE(json.at("Z").is_null());  // never set: NaN
  EXPECT_TRUE(json.at("dGamma").is_null());
  EXPECT_NO_THROW(nlohmann::json::parse(json.dump()));
}

TEST(ResultsJson, CsvKeysAreTheScalarFieldsInOrderWithoutTheHistogram) {
  const auto keys = scalar_keys();
  const auto fields = scalar_fields(engine::RunParameters{}, measured_results(), RunCost{});
  ASSERT_EQ(keys.size(), fields.size());
  for (std::size_t k = 0; k < keys.size(); ++k) EXPECT_EQ(keys[k], fields[k].first);
  EXPECT_EQ(std::find(keys.begin(), keys.end(), "gamma_pdf"), keys.end());
  EXPECT_EQ(keys.front(), "S");
  const nlohmann::json json =
      results_to_json(engine::RunParameters{}, measured_results(), RunCost{});
  EXPECT_EQ(json.size(), keys.size() + 1);  // every scalar plus gamma_pdf, no duplicates
}

}  // namespace
}  // namespace granular::server
