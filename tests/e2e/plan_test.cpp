// `granular plan` as a user runs it: the real binary on the example sweeps, its JSON, its errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/subprocess.hpp"

namespace {

// A plan with --db on a fresh store probes the machine first: four scenes prepared and sheared
// for at most kProbeCpuSeconds each, a few seconds in Release and a few minutes under the
// sanitizers' Debug build on a loaded machine (CI once needed more than two).
granular::process::Result plan(std::vector<std::string> arguments) {
  granular::process::Request request;
  request.argv = {GRANULAR_BINARY, "plan"};
  request.argv.insert(request.argv.end(), arguments.begin(), arguments.end());
  request.timeout = std::chrono::minutes(8);
  return granular::process::run(request);
}

const std::string kDemo = std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/demo.json";

TEST(PlanCommand, JsonHasEveryRunTheLongestTheTotalAndTheWallTime) {
  const auto result = plan({kDemo, "--json", "--jobs", "2", "--workers", "4"});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  const auto out = nlohmann::json::parse(result.standard_output);
  std::ifstream demo_file(kDemo);
  const nlohmann::json demo = nlohmann::json::parse(demo_file);
  const nlohmann::json& demo_convergence = demo["convergence"];
  ASSERT_EQ(out["runs"], 16);  // 2 S × 4 I × 2 μp
  ASSERT_EQ(out["per_run"].size(), 16u);
  double sum = 0, longest = 0;
  for (const auto& run : out["per_run"]) {
    EXPECT_EQ(run["grains"], 400);
    // steps per unit strain = 1/(I dt)
    EXPECT_NEAR(run["steps_per_strain"].get<double>(), 1 / (run["I"].get<double>() * run["dt"].get<double>()),
                1e-9 * run["steps_per_strain"].get<double>());
    // transient + min_strain <= strain <= max_strain, from the demo file itself
    EXPECT_GE(run["strain"].get<double>(), demo_convergence["transient_strain"].get<double>() +
                                               demo_convergence["min_strain"].get<double>());
    EXPECT_LE(run["strain"].get<double>(), demo_convergence["max_strain"].get<double>());
    sum += run["core_hours"].get<double>();
    longest = std::max(longest, run["core_hours"].get<double>());
  }
  EXPECT_NEAR(out["core_hours"].get<double>(), sum, 1e-9 * sum);
  EXPECT_DOUBLE_EQ(out["longest"]["core_hours"].get<double>(), longest);
  // the slowest flow (the demo's lowest I) takes the most steps
  EXPECT_EQ(out["longest"]["I"], demo["grid"]["I"]["logspace"][0]);
  const auto& wall = out["wall_hours"];
  EXPECT_EQ(wall["jobs"], 2);
  // two cores: at least half the total and the longest run, at most the total
  EXPECT_GE(wall["local"].get<double>(), std::max(sum / 2, longest) * (1 - 1e-12));
  EXPECT_LE(wall["local"].get<double>(), sum * (1 + 1e-12));
  EXPECT_LE(wall["slurm"].get<double>(), wall["local"].get<double>());  // 4 workers × 2 runs each
}

TEST(PlanCommand, TableNamesTheLongestRunAndTheTotal) {
  const auto result = plan({kDemo});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  for (const char* text : {"16 runs", "longest run:", "total:", "core-hours", "wall time on 1 local core"})
    EXPECT_NE(result.standard_output.find(text), std::string::npos) << text << " in:\n" << result.standard_output;
}

TEST(PlanCommand, ARefinedSweepSaysItsBudgetTheGridsShareAndWhatIsLeft) {
  const auto file = std::filesystem::temp_directory_path() / ("granular_plan_refine_" + std::to_string(getpid()) + ".json");
  std::ofstream(file) << R"({"name": "refined", "grid": {"S": [1000], "I": [0.1, 0.01], "mu_p": [0.4]},
    "refine": {"budget_core_hours": 5, "targets": [{"line": "isostatic", "precision": 0.1}], "bounds": {"I": [1e-3, 0.3]}}})";
  const auto table = plan({file.string()});
  ASSERT_EQ(table.exit_code, 0) << table.standard_error;
  EXPECT_NE(table.standard_output.find("refine: budget 5 core-hours, the grid "), std::string::npos) << table.standard_output;
  const auto json = plan({file.string(), "--json"});
  std::filesystem::remove(file);
  ASSERT_EQ(json.exit_code, 0) << json.standard_error;
  const auto refine = nlohmann::json::parse(json.standard_output)["refine"];
  EXPECT_EQ(refine["budget_core_hours"], 5);
  EXPECT_GT(refine["grid_core_hours"].get<double>(), 0);
  EXPECT_NEAR(refine["left_for_refinement_core_hours"].get<double>(), 5 - refine["grid_core_hours"].get<double>(), 1e-12);
}

TEST(PlanCommand, WithoutAStoreTheCalibrationIsTheCompiledInOne) {
  const auto result = plan({kDemo, "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.standard_error;
  const auto source = nlohmann::json::parse(result.standard_output)["calibration"]["source"];
  EXPECT_EQ(source["text"], "compiled-in");
  EXPECT_TRUE(source["probe"].is_null());
}

// A fresh store: the first plan probes this machine and records it, the second reads it back
// (the same probe, not a new one). No timing is asserted: only where the calibration came from.
TEST(PlanCommand, OnAFreshStoreTheProbeIsMeasuredOnceAndNamed) {
  const auto directory = std::filesystem::temp_directory_path() / ("granular-plan-" + std::to_string(::getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  const std::string db = (directory / "granular.db").string();
  const auto first = plan({kDemo, "--db", db, "--json"});
  ASSERT_EQ(first.exit_code, 0) << first.standard_error;
  const auto calibration = nlohmann::json::parse(first.standard_output)["calibration"];
  const auto& source = calibration["source"];
  EXPECT_EQ(source["frictionless"], "probe");
  EXPECT_EQ(source["frictional"], "probe");
  ASSERT_TRUE(source["probe"].is_object());
  EXPECT_EQ(source["text"].get<std::string>().rfind("probe of ", 0), 0u) << source;
  EXPECT_GT(calibration["frictionless_rate"].get<double>(), 0);
  EXPECT_GT(source["probe"]["wall_over_cpu"].get<double>(), 0);
  const auto second = plan({kDemo, "--db", db});
  ASSERT_EQ(second.exit_code, 0) << second.standard_error;
  const std::string measured_at = source["probe"]["measured_at"];
  EXPECT_NE(second.standard_output.find("calibration: probe of "), std::string::npos)
      << second.standard_output;
  EXPECT_NE(second.standard_output.find(measured_at), std::string::npos) << second.standard_output;
  std::filesystem::remove_all(directory);
}

// A sweep whose campaign ran in the store: plan --db sets what it planned for the finished runs
// against the CPU time they measured.
TEST(PlanCommand, WithTheSweepsCampaignInTheStorePlannedIsSetAgainstMeasured) {
  const auto directory = std::filesystem::temp_directory_path() /
                         ("granular-plan-measured-" + std::to_string(::getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  const std::string db = (directory / "granular.db").string(),
                    sweep = (directory / "tiny.json").string();
  std::ofstream(sweep)
      << R"({"name": "measured", "grid": {"S": [1000], "I": [0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2},
  "convergence": {"transient_strain": 0.2, "max_transient_strain": 0, "min_strain": 0.3, "max_strain": 0.6,
                  "rel_tol": 0}})";
  const auto before = plan({sweep, "--db", db, "--json"});
  ASSERT_EQ(before.exit_code, 0) << before.standard_error;
  EXPECT_TRUE(nlohmann::json::parse(before.standard_output)["planned_vs_measured"]
                  .is_null());  // nothing ran
  granular::process::Request run;
  run.argv = {GRANULAR_BINARY, "run", sweep, "--db", db, "--jobs", "1"};
  run.timeout = std::chrono::minutes(2);
  const auto ran = granular::process::run(run);
  ASSERT_EQ(ran.exit_code, 0) << ran.standard_error;
  const auto json = plan({sweep, "--db", db, "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.standard_error;
  const auto measured = nlohmann::json::parse(json.standard_output)["planned_vs_measured"];
  ASSERT_TRUE(measured.is_object()) << json.standard_output;
  EXPECT_EQ(measured["runs"], 2);
  EXPECT_GT(measured["planned_core_hours"].get<double>(), 0);
  EXPECT_GT(measured["measured_cpu_core_hours"].get<double>(), 0);
  EXPECT_NEAR(measured["measured_over_planned"].get<double>(),
              measured["measured_cpu_core_hours"].get<double>() /
                  measured["planned_core_hours"].get<double>(),
              1e-9);
  const auto table = plan({sweep, "--db", db});
  EXPECT_NE(table.standard_output.find(
                "planned vs measured over the 2 finished runs of campaign \"measured\""),
            std::string::npos)
      << table.standard_output;
  std::filesystem::remove_all(directory);
}

TEST(PlanCommand, BadInputExitsTwoWithThePathAndTheRule) {
  auto result = plan({kDemo, "--jobs", "0"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.standard_error.find("--jobs 0: must be >= 1"), std::string::npos) << result.standard_error;
  result = plan({"/nonexistent/sweep.json"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.standard_error.find("/nonexistent/sweep.json"), std::string::npos) << result.standard_error;
}

}  // namespace
