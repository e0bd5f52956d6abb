// `granular plan SWEEP.json [--db FILE [--recalibrate]] [--jobs J] [--workers W] [--json]`: what a
// campaign will cost, before anything runs: every run with its estimated particle-steps and
// core-hours, the longest run, the total, and the wall time on J local cores or W Slurm workers of
// J runs each. The model: sweeps/cost.hpp; its calibration (compiled-in, or with --db this
// machine's probe refined by the store's finished runs): sweeps/machine_calibration.hpp,
// docs/perf/cost_model.md. With --db, when the store has the sweep's campaign with finished runs
// that measured their CPU time: planned against measured over those runs. Writes nothing, except
// the probe's rows in the --db store.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/cost_json.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/machine_calibration.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::commands {
namespace {

constexpr double kSecondsPerHour = 3600.0;

void print_run(std::size_t index, const engine::RunParameters& run, const sweeps::RunEstimate& e) {
  std::printf("%5zu %9.4g %9.3g %6.3g %6d %10.3e %9.3e %7.2f %11.3e %10.3g\n", index, run.point.stiffness,
              run.point.inertial_number, run.point.friction, run.system.grains, e.dt, e.steps_per_strain, e.strain,
              e.particle_steps, e.core_seconds / kSecondsPerHour);
}

std::string hours_text(double hours) {
  char text[64];
  if (hours < 1.0 / 60) std::snprintf(text, sizeof text, "%.0f s", hours * kSecondsPerHour);
  else if (hours < 1) std::snprintf(text, sizeof text, "%.1f min", hours * 60);
  else if (hours < 48) std::snprintf(text, sizeof text, "%.1f h", hours);
  else if (hours < 2 * 8766) std::snprintf(text, sizeof text, "%.1f days", hours / 24);
  else std::snprintf(text, sizeof text, "%.3g years", hours / 8766);  // %.1f of 1e60 days: 63 digits
  return text;
}

sweeps::MachineCalibration chosen_calibration(const cli::Args& args,
                                              std::optional<store::Store>& store) {
  const bool recalibrate = args.is_set("recalibrate");
  if (!store) return recalibrate ? sweeps::probe_calibration() : sweeps::compiled_in_calibration();
  return sweeps::store_calibration(
      *store, recalibrate ? sweeps::ProbePolicy::always : sweeps::ProbePolicy::when_missing);
}

// The plan against what was measured: the sweep's campaign in the store, over its finished runs
// that recorded their CPU time, each priced as plan prices it before it runs (its expected strain).
struct PlannedAgainstMeasured {
  int runs = 0;
  double planned = 0, compiled_in = 0;  // core-seconds: this calibration's, the compiled-in one's
  double cpu = 0, wall = 0;             // measured CPU seconds; wall seconds from claim to end
};

std::optional<PlannedAgainstMeasured> planned_against_measured(
    const store::Store& store, const std::string& name,
    const sweeps::CostCalibration& calibration) {
  const auto campaign = store.find_campaign(std::string_view(name));
  if (!campaign) return std::nullopt;
  PlannedAgainstMeasured out;
  std::vector<engine::RunParameters> finished;
  for (const store::RunRecord& run : store.runs_of_campaign(campaign->id)) {
    const bool ended_with_statistics = run.state == store::RunState::converged ||
                                       run.state == store::RunState::unconverged ||
                                       run.state == store::RunState::overlap_bound;
    if (!ended_with_statistics || !run.cpu_seconds) continue;
    finished.push_back(run.parameters);
    out.cpu += *run.cpu_seconds;
    if (run.started_ms && run.finished_ms)
      out.wall += static_cast<double>(*run.finished_ms - *run.started_ms) / 1000;
  }
  if (finished.empty()) return std::nullopt;
  out.runs = static_cast<int>(finished.size());
  out.planned = sweeps::estimate_campaign(finished, calibration).core_seconds;
  out.compiled_in =
      sweeps::estimate_campaign(finished, sweeps::measured_calibration()).core_seconds;
  return out;
}

nlohmann::json planned_against_measured_json(const PlannedAgainstMeasured& p) {
  return {{"runs", p.runs},
          {"planned_core_hours", p.planned / kSecondsPerHour},
          {"compiled_in_core_hours", p.compiled_in / kSecondsPerHour},
          {"measured_cpu_core_hours", p.cpu / kSecondsPerHour},
          {"wall_hours", p.wall / kSecondsPerHour},
          {"measured_over_planned",
           p.planned > 0 ? nlohmann::json(p.cpu / p.planned) : nlohmann::json(nullptr)}};
}

void print_planned_against_measured(const PlannedAgainstMeasured& p, const std::string& name) {
  std::printf(
      "planned vs measured over the %d finished runs of campaign \"%s\" in the store: planned %.4g"
      " core-hours (%.4g compiled-in), measured %.4g CPU core-hours (wall %.4g h); "
      "measured/planned %.3g\n",
      p.runs, name.c_str(), p.planned / kSecondsPerHour, p.compiled_in / kSecondsPerHour,
      p.cpu / kSecondsPerHour, p.wall / kSecondsPerHour, p.planned > 0 ? p.cpu / p.planned : 0.0);
}

void print_calibration(const sweeps::MachineCalibration& calibration, bool with_store) {
  const auto& c = calibration.constants;
  const auto& origin = calibration.origin;
  std::printf("calibration: %s%s\n", origin.text().c_str(),
              with_store || origin.probe_ms != 0 ? "" : " (--db FILE calibrates on this machine)");
  std::printf("  rates at S %g: frictionless %.3g, frictional %.3g particle-steps per core-second;"
              " exponents in S %.2f, %.2f; %.2g s per run; %.2g s (%.2g with the Gamma p.d.f.) per grain"
              " per sample\n",
              c.rate_reference_stiffness, c.frictionless_rate, c.frictional_rate, c.frictionless_stiffness_exponent,
              c.frictional_stiffness_exponent, c.run_overhead_seconds, c.sample_seconds_per_grain,
              c.gamma_pdf_sample_seconds_per_grain);
  if (c.claim_over_cpu != 1)
    std::printf(
        "  load: the store's runs took %.2f wall seconds of their claim per CPU second (the local"
        " wall time counts it)\n",
        c.claim_over_cpu);
  std::printf("  strain: steady start %.2g after transient_strain; v_s x (N/%g)^-%.2f\n",
              c.steady_start_after_transient, c.variance_reference_grains, c.variance_grains_exponent);
  std::printf(
      "  steps per strain: 1/(I dt) x %.3g (I/0.01)^%.3g frictionless, x %.3g (I/0.01)^%.3g "
      "frictional\n",
      c.frictionless_steps.at_reference, c.frictionless_steps.exponent,
      c.frictional_steps.at_reference, c.frictional_steps.exponent);
  if (origin.probe_ms != 0)
    std::printf("  probe: %s on %s (%s), wall/CPU %.2f\n", store::iso8601_utc(origin.probe_ms).c_str(),
                origin.host.c_str(), origin.cpu_model.c_str(), origin.probe_wall_over_cpu);
}

}  // namespace

int plan(int argc, char** argv) {
  cli::Args args("granular plan SWEEP.json [--db FILE [--recalibrate]] [--jobs J] [--workers W] [--json]",
                 "Estimates what a sweep costs before anything runs: each run's time step, steps per unit strain,\n"
                 "expected strain (the transient, measured steady-state strain when the test is on, + measured\n"
                 "strain until the slowest statistic of the stopping rule reaches its tolerance, at most\n"
                 "max_strain), particle-steps and core-hours; the longest run; the total; and the wall time on J\n"
                 "local cores, or on W Slurm workers running J runs each. Prepared packings shared by runs that\n"
                 "differ only in I are counted once. The model is calibrated on measured runs\n"
                 "(docs/perf/cost_model.md): without --db the compiled-in constants; with --db this machine's\n"
                 "rates, from a probe of a few seconds at first use (kept in the store, per host and engine\n"
                 "version) refined by the store's finished runs. Writes nothing else. With --json: one object,\n"
                 "the total in \"core_hours\", the calibration's source in \"calibration\".\"source\". With --db, when the\n"
                 "store has the sweep's campaign with finished runs: their planned core-hours against their measured\n"
                 "CPU time (\"planned_vs_measured\").");
  args.positional("SWEEP.json", "the sweep file")
      .option("jobs", "1", "local cores (or runs per Slurm worker) for the wall-time estimate")
      .option("workers", "0", "Slurm workers for the wall-time estimate (0: local only)")
      .flag("json", "print one JSON object instead of the table")
      .option("db", "", "the store whose machine calibration to use (probed and recorded at first use)")
      .flag("recalibrate", "probe this machine's rates again (recorded in --db when given)");
  if (!args.parse(argc, argv)) return 0;
  const std::int64_t jobs = args.integer("jobs");
  if (jobs < 1) throw cli::UsageError("--jobs " + args.text("jobs") + ": must be >= 1");
  const std::int64_t workers = args.integer("workers");
  if (workers < 0) throw cli::UsageError("--workers " + args.text("workers") + ": must be >= 0");

  sweeps::SweepSpec spec;
  try {
    spec = sweeps::load_sweep_file(args.positionals()[0]);
  } catch (const sweeps::SweepError& error) {
    throw cli::UsageError(args.positionals()[0] + ": " + error.what());
  }
  std::optional<store::Store> store;
  if (!args.text("db").empty()) store.emplace(store::Store::open(args.text("db")));
  const sweeps::MachineCalibration calibration = chosen_calibration(args, store);
  const sweeps::CampaignEstimate estimate = sweeps::estimate_campaign(spec.runs, calibration.constants);
  const auto measured =
      store ? planned_against_measured(*store, spec.name, calibration.constants) : std::nullopt;
  const server::WallTimeSlots slots{static_cast<int>(jobs), static_cast<int>(workers)};
  if (args.is_set("json")) {
    nlohmann::json out = server::campaign_estimate_json(spec.runs, estimate, slots, true, calibration);
    out["name"] = spec.name;
    if (spec.refine) {
      const double grid = estimate.core_seconds / kSecondsPerHour, budget = spec.refine->budget_core_hours;
      out["refine"] = {{"budget_core_hours", budget}, {"grid_core_hours", grid},
                       {"left_for_refinement_core_hours", std::max(0.0, budget - grid)}};
    }
    out["planned_vs_measured"] =
        measured ? planned_against_measured_json(*measured) : nlohmann::json(nullptr);
    std::cout << out.dump(2) << "\n";
    return 0;
  }

  std::printf("sweep \"%s\": %zu runs\n", spec.name.c_str(), spec.runs.size());
  print_calibration(calibration, !args.text("db").empty());
  std::printf("\n");
  std::printf("%5s %9s %9s %6s %6s %10s %9s %7s %11s %10s\n", "run", "S", "I", "mu_p", "N", "dt", "steps/str",
              "strain", "part-steps", "core-hours");
  for (std::size_t k = 0; k < spec.runs.size(); ++k) print_run(k, spec.runs[k], estimate.runs[k]);
  const auto& longest = estimate.runs[estimate.longest];
  const auto& longest_run = spec.runs[estimate.longest];
  std::printf("\nlongest run: #%zu (S %g, I %g, mu_p %g): %.3e particle-steps, %.4g core-hours (%s)\n",
              estimate.longest, longest_run.point.stiffness, longest_run.point.inertial_number,
              longest_run.point.friction, longest.particle_steps, longest.core_seconds / kSecondsPerHour,
              hours_text(longest.core_seconds / kSecondsPerHour).c_str());
  std::printf("total: %.3e particle-steps, %.4g core-hours\n", estimate.particle_steps,
              estimate.core_seconds / kSecondsPerHour);
  // this machine's load counts on local cores (a Slurm node's is its own)
  const double local_wall = sweeps::wall_seconds(estimate, slots.jobs, calibration.constants.claim_over_cpu);
  std::printf("wall time on %lld local core%s: %s\n", static_cast<long long>(jobs), jobs == 1 ? "" : "s",
              hours_text(local_wall / kSecondsPerHour).c_str());
  if (workers > 0)
    std::printf("wall time on %lld Slurm workers x %lld runs each: %s\n", static_cast<long long>(workers),
                static_cast<long long>(jobs),
                hours_text(sweeps::wall_seconds(estimate, slots.workers * slots.jobs) / kSecondsPerHour).c_str());
  // The "refine" section's budget is the whole campaign's, this grid included (issue 25).
  if (spec.refine) {
    const double grid = estimate.core_seconds / kSecondsPerHour, budget = spec.refine->budget_core_hours;
    std::printf("refine: budget %.4g core-hours, the grid %.4g, left for refinement %.4g%s\n", budget, grid,
                std::max(0.0, budget - grid), grid > budget ? " (the grid alone is over the budget: nothing is added)" : "");
  }
  if (measured) print_planned_against_measured(*measured, spec.name);
  return 0;
}

}  // namespace granular::commands
