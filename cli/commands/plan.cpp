// `granular plan SWEEP.json [--jobs J] [--workers W] [--json]`: what a campaign will cost, before
// anything runs: every run with its estimated particle-steps and core-hours, the longest run, the
// total, and the wall time on J local cores or W Slurm workers of J runs each. The model and its
// calibration: sweeps/cost.hpp, docs/perf/cost_model.md. Nothing is written anywhere.
#include <cstdio>
#include <iostream>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/cost_json.hpp"
#include "sweeps/cost.hpp"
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

}  // namespace

int plan(int argc, char** argv) {
  cli::Args args("granular plan SWEEP.json [--jobs J] [--workers W] [--json]",
                 "Estimates what a sweep costs before anything runs: each run's time step, steps per unit strain,\n"
                 "expected strain (the transient, measured steady-state strain when the test is on, + measured\n"
                 "strain until the slowest statistic of the stopping rule reaches its tolerance, at most\n"
                 "max_strain), particle-steps and core-hours; the longest run; the total; and the wall time on J\n"
                 "local cores, or on W Slurm workers running J runs each. Prepared packings shared by runs that\n"
                 "differ only in I are counted once. The model is calibrated on measured runs\n"
                 "(docs/perf/cost_model.md). Writes nothing. With --json: one object, the total in \"core_hours\".");
  args.positional("SWEEP.json", "the sweep file")
      .option("jobs", "1", "local cores (or runs per Slurm worker) for the wall-time estimate")
      .option("workers", "0", "Slurm workers for the wall-time estimate (0: local only)")
      .flag("json", "print one JSON object instead of the table");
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
  const sweeps::CampaignEstimate estimate = sweeps::estimate_campaign(spec.runs);
  const server::WallTimeSlots slots{static_cast<int>(jobs), static_cast<int>(workers)};
  if (args.is_set("json")) {
    nlohmann::json out = server::campaign_estimate_json(spec.runs, estimate, slots);
    out["name"] = spec.name;
    std::cout << out.dump(2) << "\n";
    return 0;
  }

  std::printf("sweep \"%s\": %zu runs\n\n", spec.name.c_str(), spec.runs.size());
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
  std::printf("wall time on %lld local core%s: %s\n", static_cast<long long>(jobs), jobs == 1 ? "" : "s",
              hours_text(sweeps::wall_seconds(estimate, slots.jobs) / kSecondsPerHour).c_str());
  if (workers > 0)
    std::printf("wall time on %lld Slurm workers x %lld runs each: %s\n", static_cast<long long>(workers),
                static_cast<long long>(jobs),
                hours_text(sweeps::wall_seconds(estimate, slots.workers * slots.jobs) / kSecondsPerHour).c_str());
  return 0;
}

}  // namespace granular::commands
