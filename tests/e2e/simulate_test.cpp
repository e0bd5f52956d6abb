// `granular simulate` as a user runs it: the real binary, its exit codes, messages and JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/subprocess.hpp"
#include "tests/design_keys.hpp"

namespace {

granular::process::Result simulate(std::vector<std::string> arguments) {
  granular::process::Request request;
  request.argv = {GRANULAR_BINARY, "simulate"};
  request.argv.insert(request.argv.end(), arguments.begin(), arguments.end());
  request.timeout = std::chrono::minutes(10);
  return granular::process::run(request);
}

void expect_usage_error(const std::vector<std::string>& arguments, const std::string& message) {
  const auto result = simulate(arguments);
  EXPECT_EQ(result.exit_code, 2) << result.standard_error;
  EXPECT_NE(result.standard_error.find(message), std::string::npos)
      << "expected \"" << message << "\" in: " << result.standard_error;
  EXPECT_TRUE(result.standard_output.empty()) << result.standard_output;
}

TEST(SimulateCommand, BadValuesExitTwoNamingFlagValueAndRule) {
  expect_usage_error({"--S", "-5"}, "--S -5: must be in [1, 1e+07]");
  expect_usage_error({"--S", "1e300"}, "--S 1e300: must be in [1, 1e+07]");
  expect_usage_error({"--mu-p", "abc"}, "--mu-p abc: not a number");
  expect_usage_error({"--grains", "2.5"}, "--grains 2.5: not an integer");
  // Rules checked by the engine come back under the flag's name, with the value as typed.
  expect_usage_error({"--rel-tol", "2"}, "--rel-tol 2: must be in [0, 1)");
  expect_usage_error({"--transient-strain", "3", "--max-strain", "2.5"},
                     "--max-strain 2.5: must be > transient_strain");
}

TEST(SimulateCommand, UnknownFlagSuggestsTheClosestOne) {
  expect_usage_error({"--grians", "100"}, "--grians: unknown option (did you mean --grains?)");
}

TEST(SimulateCommand, HelpListsEveryFlagWithItsDefault) {
  const auto result = simulate({"--help"});
  EXPECT_EQ(result.exit_code, 0);
  for (const char* flag : {"--S VALUE  (default 1000)", "--I VALUE  (default 0.01)",
                           "--mu-p VALUE  (default 0.4)", "--grains VALUE  (default 2000)",
                           "--height VALUE  (default 50)", "--seed", "--polydispersity",
                           "--restitution", "--kt-over-kn", "--transient-strain VALUE  (default 2)",
                           "--min-strain VALUE  (default 5)", "--max-strain VALUE  (default 50)",
                           "--rel-tol VALUE  (default 0.01)", "--dt-fraction VALUE  (default 0.02)",
                           "--sample-strain", "--bulk-margin", "--no-gamma-pdf", "--json"})
    EXPECT_NE(result.standard_output.find(flag), std::string::npos) << flag;
  // An on-by-default switch says what --no- turns off.
  EXPECT_NE(result.standard_output.find("do not measure the local shear rate"), std::string::npos)
      << result.standard_output;
}

TEST(SimulateCommand, SeriesAddsEverySampleOfTheShearToTheJson) {
  expect_usage_error({"--series"}, "--series adds the series to the JSON output: it needs --json");
  const auto result = simulate({"--grains", "200", "--height", "12", "--bulk-margin", "3", "--S", "100", "--I",
                                "0.05", "--transient-strain", "0.2", "--max-transient-strain", "0", "--min-strain",
                                "0.3", "--max-strain", "0.6", "--sample-strain", "0.01", "--json", "--series"});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  const nlohmann::json json = nlohmann::json::parse(result.standard_output);
  const nlohmann::json& series = json.at("series");
  // One sample per 0.01 strain from the start of shear to the end, every quantity as long.
  const std::size_t samples = series.at("strain").size();
  EXPECT_NEAR(static_cast<double>(samples), json["strain"].get<double>() / 0.01, 1.5);
  for (const char* key : {"mu", "mu_bulk", "phi", "Z", "H", "Ek", "Ep", "I", "V"})
    EXPECT_EQ(series.at(key).size(), samples) << key;
  // V is the wall speed I_target H, held on the target from the end of the transient (also with
  // the truncation off) by at most ×1.1 per 0.25-strain window: one ends within this record.
  const double V = series["V"].back().get<double>(), H = series["H"].back().get<double>();
  EXPECT_NEAR(V, 0.05 * H, 0.25 * 0.05 * H);
  EXPECT_GT(series["I"].back().get<double>(), 0.0);
}

TEST(SimulateCommand, ShortRunPrintsEveryStatisticAsFiniteJson) {
  const auto result = simulate({"--grains", "200", "--height", "12", "--bulk-margin", "3", "--S",
                                "100", "--I", "0.05", "--transient-strain", "0.2", "--max-transient-strain", "0", "--min-strain",
                                "0.3", "--max-strain", "0.6", "--sample-strain", "0.01", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  const nlohmann::json json = nlohmann::json::parse(result.standard_output);
  const std::string status = json.at("status");
  EXPECT_TRUE(status == "converged" || status == "unconverged") << status;
  // docs/design.md §3 keys, and the error of every estimate among them
  std::vector<std::string> keys(granular::testing::kDesignNumericKeys.begin(), granular::testing::kDesignNumericKeys.end());
  for (const char* key : {"I_err",
                          "mu_top_err",
                          "mu_bot_err",
                          "mu_bulk_err",
                          "Z_err",
                          "Z_nr_err",
                          "zeta_err",
                          "dZ_err",
                          "dEk_err",
                          "Ep_err",
                          "H_err",
                          "slip_bottom",
                          "slip_top",
                          "wall_pressure_ratio"})
    keys.push_back(key);
  for (const std::string& key : keys) {
    ASSERT_TRUE(json.contains(key)) << key;
    ASSERT_TRUE(json[key].is_number()) << key << " = " << json[key].dump();
    EXPECT_TRUE(std::isfinite(json[key].get<double>())) << key;
  }
  EXPECT_TRUE(json.contains("energy_balance_residual"));
  EXPECT_TRUE(json.contains("message"));
  // The physics of the short run is plausible, not just present.
  EXPECT_DOUBLE_EQ(json["S"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(json["I_target"].get<double>(), 0.05);
  EXPECT_GE(json["strain"].get<double>(), 0.3);
  EXPECT_LE(json["strain"].get<double>(), 0.6 + 0.05);
  EXPECT_GT(json["mu"].get<double>(), 0.0);
  EXPECT_LT(json["mu"].get<double>(), 1.5);
  EXPECT_GT(json["phi"].get<double>(), 0.5);
  EXPECT_LT(json["phi"].get<double>(), 0.95);
  EXPECT_NEAR(json["H"].get<double>(), 12.0, 3.0);
  EXPECT_GT(json["particle_steps_per_second"].get<double>(), 0.0);
  EXPECT_GT(json["wall_seconds"].get<double>(), 0.0);
  // The histogram of |Γ̇ − γ̇|/γ̇: log bins with one density each, integrating to at most 1
  const auto& edges = json.at("gamma_pdf").at("edges");
  const auto& density = json.at("gamma_pdf").at("density");
  ASSERT_EQ(edges.size(), density.size() + 1);
  ASSERT_GT(density.size(), 0u);
  double integral = 0;
  for (std::size_t k = 0; k < density.size(); ++k)
    integral += density[k].get<double>() * (edges[k + 1].get<double>() - edges[k].get<double>());
  EXPECT_GT(integral, 0.5);
  EXPECT_LE(integral, 1.0 + 1e-9);
}

// The grid point where a grain passed through the top wall with engine 9 (issue 22: S 20, I 0.2,
// μp 0, N 2000, H 50, at strain 5.61 of the transient, whose overlaps the validity bound does not
// stop): with the walls' backing lines (engine/dynamics/wall_backing.hpp) the run ends without a
// grain out of the cell. The real binary, because the trajectory depends on the last bits of the
// Release engine's arithmetic, and this one crossed. About 10 s.
TEST(SlowSimulateCommand, NoGrainPassesThroughAWallAtS20) {
  const auto result = simulate({"--S", "20", "--I", "0.2", "--mu-p", "0", "--grains", "2000", "--height", "50",
                                "--transient-strain", "2", "--min-strain", "4", "--max-strain", "6", "--rel-tol",
                                "0.02", "--no-gamma-pdf", "--json"});
  EXPECT_EQ(result.exit_code, 0) << result.standard_error;
  EXPECT_EQ(result.standard_error.find("left the cell"), std::string::npos) << result.standard_error;
  const auto out = nlohmann::json::parse(result.standard_output, nullptr, false);
  ASSERT_TRUE(out.is_object()) << result.standard_output;
  EXPECT_NE(out.value("status", ""), "unstable") << out.value("message", "");
}

}  // namespace
