// Sweep files: expansion, defaults, the canonical definition, every refusal rule with its
// message, and a fuzz pass over mutated example files.
#include "sweeps/sweep_file.hpp"
#include "sweeps/json_input.hpp"
#include "engine/identity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

namespace granular::sweeps {
namespace {

using nlohmann::json;

std::string example_path(const std::string& name) {
  return std::string(GRANULAR_SOURCE_DIR) + "/sweeps/examples/" + name + ".json";
}

json example(const std::string& name) {
  std::ifstream in(example_path(name));
  return json::parse(in);
}

// The message of the refusal of `text`, or "" if it was accepted.
std::string refusal(const std::string& text) {
  try {
    parse_sweep(text);
  } catch (const SweepError& error) {
    return error.what();
  }
  return "";
}

std::string refusal(const json& sweep) { return refusal(sweep.dump()); }
std::string refusal(const char* text) { return refusal(std::string(text)); }

const json kMinimal = json::parse(R"({"grid": {"S": [1000], "I": [0.01], "mu_p": [0.4]}})");

json with(json base, const std::string& pointer, const json& value) {
  base[json::json_pointer(pointer)] = value;
  return base;
}

json without(json base, const std::string& pointer) {
  json::json_pointer p(pointer);
  base[p.parent_pointer()].erase(p.back());
  return base;
}

TEST(SweepSpec, TheDemoExpandsToTheGridWithSOuterAndMuPInner) {
  SweepSpec spec = load_sweep_file(example_path("demo"));
  EXPECT_EQ(spec.name, "demo");
  json demo = example("demo");
  const std::size_t n_I = demo["grid"]["I"]["count"];
  ASSERT_EQ(spec.runs.size(), 2 * n_I * 2);
  EXPECT_EQ(spec.runs.front().point.stiffness, 100);
  EXPECT_EQ(spec.runs.front().point.friction, 0.0);
  EXPECT_EQ(spec.runs[1].point.friction, 0.4);
  EXPECT_EQ(spec.runs.back().point.stiffness, 1000);
  EXPECT_EQ(spec.runs.back().point.inertial_number, demo["grid"]["I"]["logspace"][1].get<double>());
  for (const auto& run : spec.runs) EXPECT_EQ(run.system.grains, demo["system"]["grains"].get<int>());
}

TEST(SweepSpec, EveryExampleIsValidAndSaysWhatItCosts) {
  for (const auto* name : {"demo", "paper_frictionless", "paper_frictional", "paper_full", "paper_mu_of_I", "validation"}) {
    SweepSpec spec = load_sweep_file(example_path(name));
    EXPECT_FALSE(spec.runs.empty()) << name;
    EXPECT_NE(spec.comment.find("core-hour"), std::string::npos) << name << ": " << spec.comment;
  }
  // The validation campaign (docs/results/validation.md): 6 S × 6 I × 2 μp + 14 points.
  SweepSpec validation = load_sweep_file(example_path("validation"));
  EXPECT_EQ(validation.runs.size(), 86u);
  SweepSpec full = load_sweep_file(example_path("paper_full"));
  std::set<double> S, I, mu_p;
  for (const auto& run : full.runs) {
    S.insert(run.point.stiffness), I.insert(run.point.inertial_number), mu_p.insert(run.point.friction);
  }
  EXPECT_EQ(*S.begin(), 20);
  EXPECT_EQ(*S.rbegin(), 2e4);
  EXPECT_EQ(*I.begin(), 1e-5);
  EXPECT_EQ(*I.rbegin(), 0.1);
  EXPECT_EQ(mu_p.size(), 8u);
  EXPECT_EQ(*mu_p.begin(), 0);
  EXPECT_EQ(*mu_p.rbegin(), 4);
}

TEST(SweepSpec, LogspaceIsGeometricWithExactEndpoints) {
  auto spec = parse_sweep(with(kMinimal, "/grid/I", json::parse(R"({"logspace": [1e-5, 0.1], "count": 5})")).dump());
  ASSERT_EQ(spec.runs.size(), 5u);
  EXPECT_EQ(spec.runs[0].point.inertial_number, 1e-5);
  EXPECT_EQ(spec.runs[4].point.inertial_number, 0.1);
  for (int k = 1; k < 5; ++k)
    EXPECT_NEAR(spec.runs[k].point.inertial_number / spec.runs[k - 1].point.inertial_number, 10.0, 1e-9);
}

TEST(SweepSpec, LinspaceIsEvenlySpaced) {
  auto spec = parse_sweep(with(kMinimal, "/grid/mu_p", json::parse(R"({"linspace": [0, 1], "count": 5})")).dump());
  ASSERT_EQ(spec.runs.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(spec.runs[k].point.friction, 0.25 * k, 1e-15);
  auto single = parse_sweep(with(kMinimal, "/grid/mu_p", json::parse(R"({"linspace": [0.3, 0.3], "count": 1})")).dump());
  ASSERT_EQ(single.runs.size(), 1u);
  EXPECT_EQ(single.runs[0].point.friction, 0.3);
}

TEST(SweepSpec, EverythingButTheGridHasADefault) {
  auto spec = parse_sweep(R"({"grid": {"I": [0.01, 0.1]}})");
  ASSERT_EQ(spec.runs.size(), 2u);
  engine::RunParameters defaults = default_sweep_run();
  engine::StatePoint engine_point;
  for (const auto& run : spec.runs) {
    EXPECT_EQ(run.point.stiffness, engine_point.stiffness);  // an axis left out: engine default
    EXPECT_EQ(run.point.friction, engine_point.friction);
    EXPECT_EQ(run.system.grains, 500);  // docs/design.md §3 example
    EXPECT_EQ(run.system.height, 25);
    EXPECT_EQ(run.convergence.max_strain, 20);
    EXPECT_EQ(run.convergence.rel_tol, 0.02);
    EXPECT_EQ(run.system.dt_fraction, engine::SystemParameters{}.dt_fraction);  // engine default
    EXPECT_EQ(run.system.seed, defaults.system.seed);
  }
  EXPECT_EQ(spec.name, "sweep");
  EXPECT_EQ(spec.priority, 0);
}

TEST(SweepSpec, GivenSectionValuesReachEveryRun) {
  json sweep = kMinimal;
  sweep["system"] = {{"grains", 300}, {"seed", 7}, {"dt_fraction", 0.01}};
  sweep["convergence"] = {{"max_strain", 12}, {"rel_tol", 0}};
  sweep["measure"] = {{"gamma_pdf", false}, {"sample_strain", 0.02}};
  sweep["priority"] = 3;
  sweep["name"] = "mine";
  auto spec = parse_sweep(sweep.dump());
  ASSERT_EQ(spec.runs.size(), 1u);
  const auto& run = spec.runs[0];
  EXPECT_EQ(run.system.grains, 300);
  EXPECT_EQ(run.system.seed, 7u);
  EXPECT_EQ(run.system.dt_fraction, 0.01);
  EXPECT_EQ(run.convergence.max_strain, 12);
  EXPECT_EQ(run.convergence.rel_tol, 0);
  EXPECT_FALSE(run.measure.gamma_pdf);
  EXPECT_EQ(run.measure.sample_strain, 0.02);
  EXPECT_EQ(spec.priority, 3);
  EXPECT_EQ(spec.name, "mine");
}

TEST(SweepSpec, PointsAreAnExplicitSetAddedAfterTheGrid) {
  json sweep = kMinimal;
  sweep["points"] = json::parse(R"([{"S": 50, "I": 0.001, "mu_p": 0}, {"S": 2e4, "I": 0.1, "mu_p": 4}])");
  auto spec = parse_sweep(sweep.dump());
  ASSERT_EQ(spec.runs.size(), 3u);
  EXPECT_EQ(spec.runs[1].point.stiffness, 50);
  EXPECT_EQ(spec.runs[2].point.friction, 4);
  auto only_points = parse_sweep(without(sweep, "/grid").dump());
  EXPECT_EQ(only_points.runs.size(), 2u);
}

TEST(SweepSpec, IntegersMayBeWrittenAsIntegralNumbers) {
  auto spec = parse_sweep(with(kMinimal, "/system/grains", 300.0).dump());
  EXPECT_EQ(spec.runs[0].system.grains, 300);
}

TEST(SweepSpec, TheCanonicalDefinitionIgnoresLayoutAndKeyOrderAndReparsesToTheSameRuns) {
  std::string a = R"({"name":"x","grid":{"S":[100,1000],"I":[0.01]},"system":{"seed":3,"grains":300}})";
  std::string b = "{\n  \"system\": {\"grains\": 300, \"seed\": 3},\n  \"grid\": {\"I\": [0.01], \"S\": [100, 1000]},\n  \"name\": \"x\"\n}";
  auto spec_a = parse_sweep(a), spec_b = parse_sweep(b);
  EXPECT_EQ(spec_a.definition, spec_b.definition);
  auto again = parse_sweep(spec_a.definition);
  EXPECT_EQ(again.definition, spec_a.definition);
  ASSERT_EQ(again.runs.size(), spec_a.runs.size());
  json definition = json::parse(spec_a.definition);
  EXPECT_EQ(definition["convergence"]["max_strain"], 20);  // defaults written out
  EXPECT_EQ(definition["system"]["grains"], 300);
}

TEST(SweepSpec, AFieldAddedAfterCampaignsWereStoredEntersTheDefinitionOnlyWhenOn) {
  // gamma_wide_kernels came after campaigns were stored with every measure key written out: off,
  // it leaves the definition as it was (the same sweep file resumes the stored campaign).
  const json off = json::parse(parse_sweep(kMinimal.dump()).definition);
  EXPECT_EQ(off["measure"], json({{"gamma_pdf", true}, {"sample_strain", 0.01}}));
  auto on = parse_sweep(with(kMinimal, "/measure/gamma_wide_kernels", true).dump());
  EXPECT_EQ(json::parse(on.definition)["measure"]["gamma_wide_kernels"], true);
  EXPECT_TRUE(on.runs.at(0).measure.gamma_wide_kernels);
  EXPECT_EQ(parse_sweep(on.definition).definition, on.definition);
}

// A boolean measure key added after campaigns were stored: off (absent or false) it leaves the
// definition and every run id as they were; on, it is written and reaches the runs.
void expect_measure_key_only_when_on(const std::string& key, bool engine::MeasureParameters::*member) {
  const auto off = parse_sweep(kMinimal.dump());
  EXPECT_FALSE(json::parse(off.definition)["measure"].contains(key));
  const auto written_off = parse_sweep(with(kMinimal, "/measure/" + key, false).dump());
  EXPECT_EQ(written_off.definition, off.definition);
  EXPECT_EQ(engine::run_identity(written_off.runs.at(0)), engine::run_identity(off.runs.at(0)));
  auto on = parse_sweep(with(kMinimal, "/measure/" + key, true).dump());
  EXPECT_EQ(json::parse(on.definition)["measure"][key], true);
  EXPECT_TRUE(on.runs.at(0).measure.*member);
  EXPECT_FALSE(off.runs.at(0).measure.*member);
  EXPECT_EQ(engine::canonical_text(off.runs.at(0)).find(key), std::string::npos);
  EXPECT_NE(engine::run_identity(on.runs.at(0)), engine::run_identity(off.runs.at(0)));
}

TEST(SweepSpec, GammaMeanRateEntersTheDefinitionAndTheRunIdsOnlyWhenOn) {
  // The seed's normalisation of Γ̇ (dGamma_mean_rate), added after campaigns were stored.
  expect_measure_key_only_when_on("gamma_mean_rate", &engine::MeasureParameters::gamma_mean_rate);
}

TEST(SweepSpec, TheWallControlIsNamedAndEntersTheDefinitionAndTheRunOnlyWhenNotTheDefault) {
  // wall_control came after campaigns were stored: our wall (the default) leaves the definition
  // and every run id as they were; the seed's wall is written by name and reaches every run.
  const SweepSpec plain = parse_sweep(kMinimal.dump());
  EXPECT_FALSE(json::parse(plain.definition)["system"].contains("wall_control"));
  const SweepSpec inertial = parse_sweep(with(kMinimal, "/system/wall_control", "inertial").dump());
  EXPECT_EQ(inertial.definition, plain.definition);
  EXPECT_EQ(engine::run_identity(inertial.runs.at(0)), engine::run_identity(plain.runs.at(0)));
  const SweepSpec feedback =
      parse_sweep(with(kMinimal, "/system/wall_control", "pressure_feedback").dump());
  EXPECT_EQ(feedback.runs.at(0).system.wall_control, engine::kPressureFeedbackWall);
  EXPECT_EQ(json::parse(feedback.definition)["system"]["wall_control"], "pressure_feedback");
  EXPECT_EQ(parse_sweep(feedback.definition).definition, feedback.definition);
  EXPECT_NE(engine::run_identity(feedback.runs.at(0)), engine::run_identity(plain.runs.at(0)));
}

TEST(SweepSpecRefusal, TheWallControlMustBeOneOfItsNames) {
  const std::string path = "/system/wall_control";
  EXPECT_EQ(refusal(with(kMinimal, path, "pressure_feedbak")),
            path +
                ": \"pressure_feedbak\" must be one of inertial, pressure_feedback (did you mean "
                "\"pressure_feedback\"?)");
  EXPECT_EQ(refusal(with(kMinimal, path, 1))
                .rfind(path + ": 1 must be one of the names inertial, pressure_feedback", 0),
            0u);
}

TEST(SweepSpec, RotationalEnergyEntersTheDefinitionAndTheRunIdsOnlyWhenOn) {
  // Each grain's rotational part of δE_k (dEk_rot), added after campaigns were stored.
  expect_measure_key_only_when_on("rotational_energy", &engine::MeasureParameters::rotational_energy);
}

TEST(SweepSpec, GammaDisplacementEntersTheDefinitionAndTheRunIdsOnlyWhenOn) {
  // Γ̇ from the grains' displacements between samples (dGamma_displacement), added after
  // campaigns were stored.
  expect_measure_key_only_when_on("gamma_displacement",
                                  &engine::MeasureParameters::gamma_displacement);
}

TEST(SweepSpec, StoppingStatisticsAreNamedAndReachEveryRunAsTheEnginesBits) {
  // bits of engine::statistics::kStoppingStatistics: mu 1, I 2, phi 4, Z 8, dZ 16, Ep 32, dEk 64
  auto mu_only = parse_sweep(with(kMinimal, "/convergence/stopping_statistics", json::array({"mu"})).dump());
  EXPECT_EQ(mu_only.runs.at(0).convergence.stopping_statistics, 1u);
  auto mu_phi = parse_sweep(with(kMinimal, "/convergence/stopping_statistics", json::array({"phi", "mu"})).dump());
  EXPECT_EQ(mu_phi.runs.at(0).convergence.stopping_statistics, 1u | 4u);
  // naming all seven is the default (0), so such runs keep the default's identity
  auto all = parse_sweep(with(kMinimal, "/convergence/stopping_statistics",
                              json::array({"mu", "I", "phi", "Z", "dZ", "Ep", "dEk"})).dump());
  EXPECT_EQ(all.runs.at(0).convergence.stopping_statistics, 0u);
  EXPECT_EQ(parse_sweep(kMinimal.dump()).runs.at(0).convergence.stopping_statistics, 0u);
  // the canonical definition names them and reparses to the same runs
  const json canonical = json::parse(mu_phi.definition);
  EXPECT_EQ(canonical.at("convergence").at("stopping_statistics"), json::array({"mu", "phi"}));
  EXPECT_EQ(parse_sweep(mu_phi.definition).runs.at(0).convergence.stopping_statistics, 5u);
  EXPECT_EQ(json::parse(parse_sweep(kMinimal.dump()).definition).at("convergence").at("stopping_statistics").size(), 7u);
}

TEST(SweepSpecRefusal, StoppingStatisticsMustBeStatisticsTheRuleChecks) {
  const std::string path = "/convergence/stopping_statistics";
  EXPECT_EQ(refusal(with(kMinimal, path, json::array({"mew"}))),
            path + "/0: \"mew\" is not a statistic (did you mean \"mu\"?)");
  EXPECT_EQ(refusal(with(kMinimal, path, json::array({"mu", "H"}))),
            path + "/1: \"H\" is a statistic the stopping rule does not check (it checks mu, I, phi, Z, dZ, Ep, dEk)");
  EXPECT_EQ(refusal(with(kMinimal, path, json::array())), path + ": [] must name at least one of mu, I, phi, Z, dZ, Ep, dEk");
  EXPECT_EQ(refusal(with(kMinimal, path, "mu")).rfind(path + ": \"mu\" must be a list of statistics", 0), 0u);
  EXPECT_EQ(refusal(with(kMinimal, path, json::array({1}))).rfind(path + "/0: 1 must be a statistic's name", 0), 0u);
}

struct Case {
  json sweep;
  std::string message;
};

// docs/perf/dt_rule.md's rule for a mu(I) campaign, dt t_c/10 where S >= 200, written once.
const json kDtRuleSweep = json::parse(R"({
  "grid": {"S": [50, 200, 1000], "I": {"logspace": [1e-3, 0.1], "count": 3}, "mu_p": [0, 0.4]},
  "system": {"dt_fraction": 0.02},
  "overrides": [{"where": {"S": {"min": 200}}, "system": {"dt_fraction": 0.1}}]})");

TEST(SweepSpec, AnOverrideSetsItsValuesOnTheRunsItSelectsOnly) {
  const SweepSpec spec = parse_sweep(kDtRuleSweep.dump());
  ASSERT_EQ(spec.runs.size(), 18u);
  for (const auto& run : spec.runs)
    EXPECT_EQ(run.system.dt_fraction, run.point.stiffness >= 200 ? 0.1 : 0.02) << run.point.stiffness;
  // the bounds are inclusive, an equality matches a generated logspace value, a later entry wins
  json sweep = kDtRuleSweep;
  sweep["overrides"].push_back(json::parse(R"({"where": {"S": 1000, "I": 0.01}, "system": {"dt_fraction": 0.05},
                                               "convergence": {"max_strain": 7}})"));
  sweep["overrides"].push_back(json::parse(R"({"where": {"I": {"max": 1e-3}, "mu_p": {"min": 0.1, "max": 0.4}},
                                               "convergence": {"stopping_statistics": ["mu"]}})"));
  const SweepSpec layered = parse_sweep(sweep.dump());
  for (const auto& run : layered.runs) {
    const bool point = run.point.stiffness == 1000 && std::abs(run.point.inertial_number - 0.01) < 1e-12;
    EXPECT_EQ(run.system.dt_fraction, point ? 0.05 : run.point.stiffness >= 200 ? 0.1 : 0.02);
    EXPECT_EQ(run.convergence.max_strain, point ? 7 : 20);
    const bool mu_only = run.point.inertial_number <= 1e-3 && run.point.friction == 0.4;
    EXPECT_EQ(run.convergence.stopping_statistics, mu_only ? 1u : 0u);
  }
  // the canonical definition keeps the overrides and reparses to the same runs
  const SweepSpec again = parse_sweep(layered.definition);
  ASSERT_EQ(again.runs.size(), layered.runs.size());
  for (std::size_t k = 0; k < again.runs.size(); ++k) {
    EXPECT_EQ(again.runs[k].system.dt_fraction, layered.runs[k].system.dt_fraction);
    EXPECT_EQ(again.runs[k].convergence.max_strain, layered.runs[k].convergence.max_strain);
  }
  // a sweep without overrides keeps its old definition (no "overrides" key)
  EXPECT_FALSE(json::parse(parse_sweep(kMinimal.dump()).definition).contains("overrides"));
}

TEST(SweepSpecRefusal, OverridesAreCheckedLikeSectionsAndNameTheirPath) {
  const std::vector<Case> cases = {
      {with(kDtRuleSweep, "/overrides", json::object()),
       "/overrides: {} must be a list of {\"where\", \"system\"|...}, not an object"},
      {with(kDtRuleSweep, "/overrides", json::array()), "/overrides: [] must not be empty"},
      {with(kDtRuleSweep, "/overrides/0/where/S", json::parse(R"({"min": 1e6})")),
       "/overrides/0/where: {\"S\":{\"min\":1000000.0}} selects no run of the sweep"},
      {with(kDtRuleSweep, "/overrides/0/where/S", json::parse(R"({"min": 300, "max": 100})")),
       "/overrides/0/where/S: {\"max\":100,\"min\":300} needs min <= max"},
      {with(kDtRuleSweep, "/overrides/0/where/S", json::parse(R"({"minimum": 300})")),
       "/overrides/0/where/S/minimum: unknown key (known keys: min, max)"},
      {with(kDtRuleSweep, "/overrides/0/where/s", 100), "/overrides/0/where/s: unknown key (did you mean \"S\"?)"},
      {with(kDtRuleSweep, "/overrides/0/system/dt_fractoin", 0.1),
       "/overrides/0/system/dt_fractoin: unknown key (did you mean \"dt_fraction\"?)"},
      {without(kDtRuleSweep, "/overrides/0/where"),
       "/overrides/0: {\"system\":{\"dt_fraction\":0.1}} needs \"where\": the runs it applies to, e.g. {\"S\": {\"min\": 200}}"},
      {without(kDtRuleSweep, "/overrides/0/system"),
       "/overrides/0: {\"where\":{\"S\":{\"min\":200}}} sets nothing: give \"system\", \"convergence\" or \"measure\" values"},
      {with(kDtRuleSweep, "/overrides/0/system/dt_fraction", "0.1"),
       "/overrides/0/system/dt_fraction: \"0.1\" must be a number, not a string"},
  };
  for (const auto& c : cases) EXPECT_EQ(refusal(c.sweep), c.message) << c.sweep.dump();
  // the engine's rules are reported at the override's path
  const std::string message = refusal(with(kDtRuleSweep, "/overrides/0/system/dt_fraction", 5));
  EXPECT_EQ(message.rfind("/overrides/0/system/dt_fraction: 5 ", 0), 0u) << message;
}

TEST(SweepSpec, ANamelessFileIsNamedAfterItsFile) {
  std::string path = ::testing::TempDir() + "/my_sweep.json";
  std::ofstream(path) << kMinimal.dump();
  EXPECT_EQ(load_sweep_file(path).name, "my_sweep");
  EXPECT_EQ(refusal(kMinimal), "");
}

// ---- refusals: path, value, rule ----

TEST(SweepSpecRefusal, EveryRuleNamesThePathTheValueAndTheRule) {
  const std::vector<Case> cases = {
      {with(kMinimal, "/grid/S", json::parse("[100, -5]")), "/grid/S/1: -5 must be in [1, 1e+07] (softer grains overlap by a diameter; stiffer ones cost too many steps)"},
      {with(kMinimal, "/gird", 1), "/gird: unknown key (did you mean \"grid\"?)"},
      {with(kMinimal, "/system", {{"grain", 10}}), "/system/grain: unknown key (did you mean \"grains\"?)"},
      {with(kMinimal, "/convergence", {{"maxstrain", 10}}),
       "/convergence/maxstrain: unknown key (did you mean \"max_strain\"?)"},
      {with(kMinimal, "/grid/mu", json::array({0})), "/grid/mu: unknown key (did you mean \"mu_p\"?)"},
      {with(kMinimal, "/zzzzzz", 1),
       "/zzzzzz: unknown key (known keys: name, comment, priority, grid, points, system, convergence, measure, "
       "warm_start, overrides, refine)"},
      {with(kMinimal, "/system/grains", "500"), "/system/grains: \"500\" must be a number, not a string"},
      {with(kMinimal, "/system/grains", 2.5), "/system/grains: 2.5 must be an integer"},
      {with(kMinimal, "/system/grains", -3), "/system/grains: -3 must be >= 1"},
      {with(kMinimal, "/system/seed", -1), "/system/seed: -1 must be >= 0"},
      {with(kMinimal, "/system/height", "NaN"), "/system/height: \"NaN\" must be a number, not a string"},
      {with(kMinimal, "/system/height", nullptr), "/system/height: null must be a number, not null"},
      {with(kMinimal, "/measure/gamma_pdf", 1), "/measure/gamma_pdf: 1 must be true or false, not a number"},
      {with(kMinimal, "/system", json::array()), "/system: [] must be an object, not a list"},
      {with(kMinimal, "/grid", json::object()), "/grid: {} must not be empty: give at least one of S, I, mu_p"},
      {with(kMinimal, "/grid/S", json::array()), "/grid/S: [] must not be empty"},
      {with(kMinimal, "/grid/S", 1000),
       "/grid/S: 1000 must be a list of numbers or {\"logspace\"|\"linspace\": [a, b], \"count\": n}, not a number"},
      {with(kMinimal, "/grid/S", json::parse("[100, 100]")), "/grid/S/1: 100 appears twice in the axis (runs must differ)"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0, 0.1], "count": 3})")),
       "/grid/I/logspace/0: 0 must be > 0 for logspace"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0.1], "count": 3})")),
       "/grid/I/logspace: [0.1] must have exactly 2 values [a, b]"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0.001, 0.1]})")),
       "/grid/I: {\"logspace\":[0.001,0.1]} needs \"count\": n"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0.001, 0.1], "count": 0})")),
       "/grid/I/count: 0 must be >= 1"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0.001, 0.1], "count": 100000})")),
       "/grid/I/count: 100000 must be <= 1000"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0.1, 0.1], "count": 3})")),
       "/grid/I/logspace: [0.1,0.1] needs a != b when count > 1"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0.001, 0.1], "linspace": [0, 1], "count": 3})")),
       "/grid/I: {\"count\":3,\"linspace\":[0,1],\"logspace\":[0.001,0.1]} must have one of \"logspace\" or \"linspace\", not both"},
      {with(kMinimal, "/grid/I", json::parse(R"({"count": 3})")),
       "/grid/I: {\"count\":3} must have \"logspace\": [a, b] or \"linspace\": [a, b]"},
      {with(kMinimal, "/grid/I", json::parse(R"({"logspace": [0.001, 0.1], "cout": 3})")),
       "/grid/I/cout: unknown key (did you mean \"count\"?)"},
      {without(kMinimal, "/grid"), "/grid: is missing: give \"grid\" (axes S, I, mu_p) or \"points\""},
      {with(kMinimal, "/points", json::object()),
       "/points: {} must be a list of {\"S\", \"I\", \"mu_p\"}, not an object"},
      {with(kMinimal, "/points", json::array()), "/points: [] must not be empty"},
      {with(kMinimal, "/points", json::parse(R"([{"S": 100, "I": 0.01}])")),
       "/points/0: {\"I\":0.01,\"S\":100} needs \"mu_p\" (a point gives S, I and mu_p)"},
      {with(kMinimal, "/name", 5), "/name: 5 must be a string, not a number"},
      {with(kMinimal, "/name", ""), "/name: \"\" must not be empty"},
      {with(kMinimal, "/comment", json::array()), "/comment: [] must be a string, not a list"},
      {with(kMinimal, "/priority", 0.5), "/priority: 0.5 must be an integer"},
      {with(with(kMinimal, "/grid/S", json::parse(R"({"logspace": [10, 1e4], "count": 1000})")), "/grid/I",
            json::parse(R"({"logspace": [1e-5, 0.1], "count": 1000})")),
       "/grid: expands to 1000000 runs, more than 100000"},
  };
  for (const auto& c : cases) EXPECT_EQ(refusal(c.sweep), c.message) << c.sweep.dump();
}

TEST(SweepSpecRefusal, EngineRulesAreReportedAtTheJsonPathOfTheValue) {
  // The rule's words are the engine's; the path and the value are the sweep file's.
  auto expect_at = [](const json& sweep, const std::string& prefix) {
    std::string message = refusal(sweep);
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
    EXPECT_GT(message.size(), prefix.size()) << "no rule in: " << message;
  };
  expect_at(with(kMinimal, "/system/restitution", 1.5), "/system/restitution: 1.5 ");
  expect_at(with(kMinimal, "/system/polydispersity", 1.2), "/system/polydispersity: 1.2 ");
  expect_at(with(kMinimal, "/grid/I/0", -0.01), "/grid/I/0: -0.01 ");
  expect_at(with(kMinimal, "/measure/sample_strain", -1), "/measure/sample_strain: -1 ");
  expect_at(with(kMinimal, "/system/height", 0), "/system/height: 0 ");
  expect_at(with(kMinimal, "/points", json::parse(R"([{"S": 100, "I": 0.01, "mu_p": -1}])")), "/points/0/mu_p: -1 ");
  // A generated value points at its axis.
  expect_at(with(kMinimal, "/grid/I", json::parse(R"({"linspace": [-0.1, 0.1], "count": 3})")), "/grid/I: ");
}

TEST(SweepSpecRefusal, SyntaxErrorsAndNonObjectsAreRefusedAsTheWholeFile) {
  EXPECT_EQ(refusal("[1, 2]"), "/: [1,2] must be an object, not a list");
  std::string broken = refusal("{\"grid\": {\"S\": [1,}");
  EXPECT_EQ(broken.rfind("/: not valid JSON: parse error at line 1, column 19", 0), 0u) << broken;
  EXPECT_EQ(refusal("{\"grid\": {\"S\": [1e400]}}"), "/: not valid JSON: number overflow parsing '1e400'");
  EXPECT_THROW(load_sweep_file("/nonexistent/sweep.json"), SweepError);
}

TEST(SweepSpecRefusal, ASyntaxErrorInsideAMultiByteCharacterIsReportedAsValidUtf8) {
  // The parser stops after the first byte of the second "é" and quotes what it read.
  const std::string message = refusal("{\"name\": \"\xc3\xa9\"\xc3\xa9}");
  EXPECT_EQ(message.rfind("/: not valid JSON: parse error at line 1, column 14", 0), 0u) << message;
  EXPECT_NO_THROW(json(message).dump()) << "the message is not valid UTF-8";
}

TEST(SweepSpecRefusal, NamesArePrintableOneLineAndShort) {
  EXPECT_EQ(refusal(with(kMinimal, "/name", "two\nlines")),
            "/name: \"two\\nlines\" must be printable: character 3 is a control character (code 10)");
  EXPECT_EQ(refusal(with(kMinimal, "/name", "red\x1b[31m")),
            "/name: \"red\\u001b[31m\" must be printable: character 3 is a control character (code 27)");
  EXPECT_EQ(refusal(with(kMinimal, "/name", std::string("nul\0byte", 8))),
            "/name: \"nul\\u0000byte\" must be printable: character 3 is a control character (code 0)");
  EXPECT_EQ(refusal(with(kMinimal, "/name", " padded")), "/name: \" padded\" must not begin or end with a space");
  EXPECT_EQ(refusal(with(kMinimal, "/name", std::string(kMaxNameLength, 'x'))), "");
  EXPECT_EQ(refusal(with(kMinimal, "/name", std::string(kMaxNameLength + 1, 'x'))).rfind("/name: \"xxx", 0), 0u);
  EXPECT_NE(refusal(with(kMinimal, "/name", std::string(kMaxNameLength + 1, 'x'))).find("must be at most 100 bytes long"),
            std::string::npos);
  EXPECT_EQ(refusal(with(kMinimal, "/name", "µ-sweep é 2")), "");  // UTF-8 letters are printable
}

TEST(SweepSpecRefusal, ANamelessSweepIsRefusedWhenNoDefaultNameIsGiven) {
  // Over HTTP there is no file to name a sweep after (README, Decisions).
  try {
    parse_sweep(kMinimal.dump(), "");
    ADD_FAILURE() << "accepted";
  } catch (const SweepError& error) {
    EXPECT_EQ(error.path(), "/name");
    EXPECT_NE(std::string(error.what()).find("is missing"), std::string::npos) << error.what();
  }
  // another mistake is reported first
  try {
    parse_sweep(with(kMinimal, "/grid/S/0", -5).dump(), "");
    ADD_FAILURE() << "accepted";
  } catch (const SweepError& error) {
    EXPECT_EQ(error.path(), "/grid/S/0");
  }
  EXPECT_EQ(parse_sweep(with(kMinimal, "/name", "named").dump(), "").name, "named");
}

TEST(SweepSpecRefusal, DuplicateKeysDeepNestingAndHugeFilesAreRefused) {
  EXPECT_EQ(refusal(R"({"grid": {"S": [100], "I": [0.01], "mu_p": [0.4], "S": [1000]}})"),
            "/grid/S: duplicate key (a key may appear once in an object)");
  const std::string deep = "{\"grid\":" + std::string(70000, '[') + std::string(70000, ']') + "}";
  EXPECT_EQ(refusal(deep), "/: nested deeper than 64 levels (at byte 71)");
  const std::string path = ::testing::TempDir() + "/huge_sweep.json";
  std::ofstream(path) << kMinimal.dump() << std::string(kMaxJsonBytes, ' ');
  try {
    load_sweep_file(path);
    ADD_FAILURE() << "accepted";
  } catch (const SweepError& error) {
    EXPECT_NE(std::string(error.what()).find("huge_sweep.json: is "), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("more than the limit of 4194304 bytes"), std::string::npos) << error.what();
  }
  std::remove(path.c_str());
  EXPECT_THROW(load_sweep_file("/dev/zero"), SweepError);
}

TEST(SweepSpecRefusal, MeaninglessNumbersAreRefused) {
  // issue 21: accepted before, and `plan` printed a 63-digit wall time
  for (const auto& [sweep, prefix] : std::vector<std::pair<json, std::string>>{
           {with(kMinimal, "/grid/S", json::parse("[1e300]")), "/grid/S/0: 1e+300 must be in [1, 1e+07]"},
           {with(kMinimal, "/grid/I", json::parse("[1e-300]")), "/grid/I/0: 1e-300 must be in [1e-06, 1]"},
           {with(kMinimal, "/measure", {{"sample_strain", 1e-300}}), "/measure/sample_strain: 1e-300 must be >= 1e-06"},
           {with(kMinimal, "/measure", {{"sample_strain", 3}}),
            "/measure/sample_strain: 3 must be <= (max_strain - transient_strain) / 8: a run takes at least 8 samples"},
       }) {
    const std::string message = refusal(sweep);
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
  }
}

// ---- fuzz: thousands of mutated example files ----

class Mutator {
 public:
  explicit Mutator(std::uint32_t seed) : random_(seed) {}

  void mutate(json& document) {
    std::vector<json::json_pointer> places;
    collect(document, json::json_pointer(), places);
    const auto& place = places[pick(places.size())];
    json& target = document[place];
    switch (pick(7)) {
      case 0:  // delete a key or an element
        if (!place.empty()) {
          json& parent = document[place.parent_pointer()];
          if (parent.is_object()) parent.erase(place.back());
          else parent.erase(parent.begin() + static_cast<long>(pick(parent.size())));
        }
        break;
      case 1: target = swapped_type(); break;  // a value of another type
      case 2:                                   // a key with a typo
        if (!place.empty() && document[place.parent_pointer()].is_object()) {
          json& parent = document[place.parent_pointer()];
          std::string key = place.back();
          json value = parent[key];
          parent.erase(key);
          parent[typo(key)] = value;
        }
        break;
      case 3:  // negative
        if (target.is_number()) target = -target.get<double>();
        break;
      case 4:  // huge or tiny
        if (target.is_number()) target = target.get<double>() * (pick(2) ? 1e300 : 1e-300);
        break;
      case 5:  // zero or an odd integer
        target = pick(2) ? json(0) : json(std::int64_t(-9000000000000000000));
        break;
      default:  // an unknown key
        if (target.is_object()) target[typo("grid")] = 1;
        break;
    }
  }

 private:
  std::size_t pick(std::size_t n) { return n == 0 ? 0 : random_() % n; }

  void collect(const json& value, const json::json_pointer& here, std::vector<json::json_pointer>& out) {
    out.push_back(here);
    if (value.is_object())
      for (const auto& [key, item] : value.items()) collect(item, here / key, out);
    else if (value.is_array())
      for (std::size_t k = 0; k < value.size(); ++k) collect(value[k], here / k, out);
  }

  json swapped_type() {
    switch (pick(8)) {
      case 0: return "NaN";
      case 1: return "-inf";
      case 2: return nullptr;
      case 3: return true;
      case 4: return json::array();
      case 5: return json::object();
      case 6: return "1000";
      default: return json::array({1, "x", nullptr});
    }
  }

  std::string typo(std::string key) {
    if (key.empty()) return "x";
    std::size_t at = pick(key.size());
    switch (pick(3)) {
      case 0: key.erase(at, 1); break;
      case 1: key.insert(at, 1, 'x'); break;
      default: key[at] = key[at] == 'q' ? 'z' : 'q'; break;
    }
    return key.empty() ? "x" : key;
  }

  std::mt19937 random_;
};

TEST(SweepSpecFuzz, MutatedExamplesAreAcceptedOrRefusedWithAJsonPath) {
  const std::vector<std::string> names = {"demo", "paper_frictionless", "paper_frictional"};
  std::vector<json> originals;
  for (const auto& name : names) originals.push_back(example(name));
  std::set<std::string> roots = {"name", "comment", "priority", "grid", "points", "system", "convergence", "measure"};
  Mutator mutator(12345);
  std::size_t accepted = 0, refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    json document = originals[trial % originals.size()];
    for (int m = 0, n = 1 + trial % 3; m < n; ++m) mutator.mutate(document);
    if (!document.is_object()) document = json::object();
    const std::string text = document.dump();
    try {
      SweepSpec spec = parse_sweep(text);
      ++accepted;
      ASSERT_FALSE(spec.runs.empty()) << text;
      for (const auto& run : spec.runs) ASSERT_NO_THROW(engine::validate(run)) << text;
    } catch (const SweepError& error) {
      ++refused;
      const std::string message = error.what();
      ASSERT_FALSE(error.path().empty()) << message << "\n" << text;
      ASSERT_EQ(error.path()[0], '/') << message;
      ASSERT_EQ(message.rfind(error.path() + ": ", 0), 0u) << message;
      ASSERT_GT(error.rule().size(), 5u) << message;
      // The path points into the file: its first segment is a key the file has, or the one it lacks.
      std::string first = error.path().substr(1, error.path().find('/', 1) - 1);
      ASSERT_TRUE(document.contains(first) || roots.count(first)) << message << "\n" << text;
    }
  }
  EXPECT_GT(accepted, 100u);
  EXPECT_GT(refused, 1000u);
}

}  // namespace
}  // namespace granular::sweeps

namespace granular::sweeps {
namespace {

const json kRefine = json::parse(R"({"budget_core_hours": 2,
  "targets": [{"line": "isostatic", "precision": 0.1}, {"fit": "mu_c", "error": 0.003}],
  "bounds": {"I": [1e-4, 0.3], "S": [20, 2000]}})");

TEST(SweepRefine, TheSectionIsReadAndKeptInTheDefinitionWithoutChangingTheRuns) {
  const SweepSpec fixed = parse_sweep(kMinimal.dump());
  const SweepSpec refined = parse_sweep(with(kMinimal, "/refine", kRefine).dump());
  ASSERT_TRUE(refined.refine);
  EXPECT_FALSE(fixed.refine);
  EXPECT_EQ(refined.refine->budget_core_hours, 2);
  ASSERT_EQ(refined.refine->targets.size(), 2u);
  EXPECT_EQ(refined.refine->targets[0].kind, sched::RefineTarget::Kind::line);
  EXPECT_EQ(refined.refine->targets[0].name, "isostatic");
  EXPECT_EQ(refined.refine->targets[1].kind, sched::RefineTarget::Kind::fit);
  EXPECT_EQ(refined.refine->targets[1].tolerance, 0.003);
  EXPECT_EQ(refined.refine->I_bounds, std::make_pair(1e-4, 0.3));
  ASSERT_TRUE(refined.refine->S_bounds);
  // The same runs; the definition (the campaign) differs, and a fixed grid's is unchanged.
  ASSERT_EQ(fixed.runs.size(), refined.runs.size());
  EXPECT_EQ(engine::run_identity(fixed.runs[0]), engine::run_identity(refined.runs[0]));
  EXPECT_NE(fixed.definition, refined.definition);
  EXPECT_FALSE(json::parse(fixed.definition).contains("refine"));
  EXPECT_EQ(json::parse(refined.definition)["refine"], kRefine);
  EXPECT_EQ(parse_sweep(with(kMinimal, "/refine", kRefine).dump()).definition, refined.definition);
}

TEST(SweepRefine, RunAtMakesTheGridsRunAtAPointWithItsOverrides) {
  json sweep = with(kMinimal, "/grid/I", json::array({0.01, 0.1}));
  sweep["overrides"] = json::parse(R"([{"where": {"I": {"max": 0.02}}, "convergence": {"max_strain": 7}}])");
  const SweepSpec spec = parse_sweep(sweep.dump());
  EXPECT_EQ(engine::run_identity(spec.run_at(1000, 0.01, 0.4)), engine::run_identity(spec.runs[0]));
  EXPECT_EQ(engine::run_identity(spec.run_at(1000, 0.1, 0.4)), engine::run_identity(spec.runs[1]));
  EXPECT_EQ(spec.run_at(1000, 0.005, 0.4).convergence.max_strain, 7);
  EXPECT_EQ(spec.run_at(1000, 0.05, 0.4).convergence.max_strain, 20);
  EXPECT_THROW(spec.run_at(1000, 5, 0.4), SweepError);
}

TEST(SweepRefine, EveryBrokenRuleNamesItsPointer) {
  auto refused = [](const std::string& pointer, const json& value) {
    return refusal(with(with(kMinimal, "/refine", kRefine), pointer, value));
  };
  EXPECT_EQ(refused("/refine/budget_core_hours", 0), "/refine/budget_core_hours: 0 must be > 0");
  EXPECT_EQ(refused("/refine/budget_core_hours", "2"), "/refine/budget_core_hours: \"2\" must be a number, not a string");
  EXPECT_EQ(refused("/refine/targets", json::array()), "/refine/targets: [] must not be empty");
  EXPECT_NE(refused("/refine/targets/0/line", "isostatik").find("/refine/targets/0/line: \"isostatik\" is not a known line"),
            std::string::npos);
  EXPECT_NE(refused("/refine/targets/0/line", "isostatik").find("did you mean \"isostatic\""), std::string::npos);
  EXPECT_EQ(refused("/refine/targets/0/precision", -0.1), "/refine/targets/0/precision: -0.1 must be > 0");
  EXPECT_EQ(refused("/refine/targets/1/error", 0), "/refine/targets/1/error: 0 must be > 0");
  EXPECT_NE(refused("/refine/targets/1/fit", "beta").find("/refine/targets/1/fit: \"beta\" is not a known fit"),
            std::string::npos);
  EXPECT_NE(refused("/refine/targets/0/error", 0.1).find("/refine/targets/0/error"), std::string::npos);
  EXPECT_NE(refused("/refine/targets/1", json::parse(R"({"line": "isostatic", "precision": 0.2})")).find("given before"),
            std::string::npos);
  EXPECT_NE(refused("/refine/bounds/I/0", 0).find("/refine/bounds/I/0: 0 must be"), std::string::npos);
  EXPECT_NE(refused("/refine/bounds/I/1", 2).find("/refine/bounds/I/1: 2 must be"), std::string::npos);
  EXPECT_EQ(refused("/refine/bounds/I", json::array({0.1, 0.01})), "/refine/bounds/I: [0.1,0.01] needs lo < hi");
  EXPECT_NE(refused("/refine/bounds/S/0", 0.5).find("/refine/bounds/S/0"), std::string::npos);
  EXPECT_NE(refused("/refine/bounds", json::object()).find("/refine/bounds: {} needs \"I\""), std::string::npos);
  EXPECT_NE(refused("/refine/budget", 1).find("/refine/budget: unknown key"), std::string::npos);
  EXPECT_NE(refusal(with(kMinimal, "/refine", without(kRefine, "/targets"))).find("/refine: "), std::string::npos);
}

// refine.max_strain: how far the refinement may take a noisy run on; by default 4 × the sweep's
// max_strain, not written into the definition (a section without it is the campaign it was).
TEST(SweepRefine, MaxStrainDefaultsToFourTimesTheSweepsAndIsCheckedAtItsPath) {
  const SweepSpec plain = parse_sweep(with(kMinimal, "/refine", kRefine).dump());
  EXPECT_EQ(plain.refine->max_strain, 4 * plain.runs[0].convergence.max_strain);
  EXPECT_FALSE(json::parse(plain.definition)["refine"].contains("max_strain"));
  const SweepSpec given =
      parse_sweep(with(with(kMinimal, "/refine", kRefine), "/refine/max_strain", 50).dump());
  EXPECT_EQ(given.refine->max_strain, 50);
  EXPECT_EQ(parse_sweep(with(with(kMinimal, "/refine", kRefine), "/refine/max_strain", 0).dump())
                .refine->max_strain,
            0);  // never
  EXPECT_EQ(refusal(with(with(kMinimal, "/refine", kRefine), "/refine/max_strain", -1)),
            "/refine/max_strain: -1 must be >= 0 (0: never more strain on a run than the sweep's "
            "max_strain)");
  EXPECT_NE(refusal(with(with(kMinimal, "/refine", kRefine), "/refine/max_strain", "80"))
                .find("/refine/max_strain: \"80\" must be a number"),
            std::string::npos);
}

TEST(SweepRefine, NewSValuesAndWarmStartsAreAskedForInTheSection) {
  const SweepSpec plain = parse_sweep(with(kMinimal, "/refine", kRefine).dump());
  EXPECT_FALSE(plain.refine->warm_start);  // off unless asked: the measured saving was nil
  EXPECT_FALSE(plain.refine->max_S_ratio);
  json asked = with(with(kMinimal, "/refine", kRefine), "/refine/max_S_ratio", 4);
  asked = with(asked, "/refine/warm_start", true);
  const SweepSpec spec = parse_sweep(asked.dump());
  EXPECT_TRUE(spec.refine->warm_start);
  EXPECT_EQ(spec.refine->max_S_ratio, 4.0);
  EXPECT_EQ(engine::run_identity(spec.runs[0]), engine::run_identity(plain.runs[0]));
  auto refused = [](const std::string& pointer, const json& value) {
    return refusal(with(with(kMinimal, "/refine", kRefine), pointer, value));
  };
  EXPECT_EQ(refused("/refine/max_S_ratio", 1), "/refine/max_S_ratio: 1 must be > 1");
  EXPECT_NE(refused("/refine/warm_start", "yes").find("/refine/warm_start: \"yes\""),
            std::string::npos);
  const json no_S = with(without(kRefine, "/bounds/S"), "/max_S_ratio", 4);
  EXPECT_NE(
      refusal(with(kMinimal, "/refine", no_S)).find("/refine/max_S_ratio: 4 adds S values: needs"),
      std::string::npos);
}

}  // namespace
}  // namespace granular::sweeps
