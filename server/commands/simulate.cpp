// `granular simulate`: one state point of the shear cell from the command line. Builds the run
// from flags (defaults: the paper's scene, DESIGN.md §3), drives it in chunks with a progress line
// on stderr, then prints the statistics as JSON (--json) or as a table.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "engine/parameters.hpp"
#include "engine/simulation.hpp"
#include "server/cli_args.hpp"
#include "server/commands.hpp"
#include "server/results_json.hpp"

namespace granular::commands {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string shortest(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

cli::Args declare_flags() {
  const engine::RunParameters d;
  cli::Args args(
      "granular simulate [options] [--json]",
      "Runs one state point (S, I, mu_p) of the 2D plane-shear cell: prepares a packing under the\n"
      "confining pressure P, shears it at the target inertial number, and stops when the\n"
      "relative error of mu is below --rel-tol (status converged) or at --max-strain\n"
      "(unconverged). Units: d = m = P = 1. Exit 0 converged/unconverged, 1 unstable, 2 bad "
      "input.");
  args.option("S", shortest(d.point.stiffness), "stiffness S = k_n / P")
      .option("I", shortest(d.point.inertial_number),
              "target inertial number I = shear rate * sqrt(m/P)")
      .option("mu-p", shortest(d.point.friction),
              "grain friction coefficient mu_p (0: frictionless kernel)")
      .option("grains", std::to_string(d.system.grains), "number N of free grains")
      .option("height", shortest(d.system.height), "gap H between the wall rows, in mean diameters")
      .option("seed", std::to_string(d.system.seed),
              "seed of grain sizes, positions and wall roughness")
      .option("polydispersity", shortest(d.system.polydispersity),
              "w: diameters uniform in [1-w, 1+w] d")
      .option("restitution", shortest(d.system.restitution),
              "restitution coefficient e of every pair")
      .option("kt-over-kn", shortest(d.system.kt_over_kn),
              "tangential over normal stiffness k_t / k_n")
      .option("wall-mass-ratio", shortest(d.system.wall_mass_ratio),
              "top wall mass over the mass of its grains (delta H depends on it)")
      .option("overlap-limit", shortest(d.system.overlap_limit),
              "validity bound: deepest contact allowed, as a fraction of the smaller radius (<= 1)")
      .option("dt-fraction", shortest(d.system.dt_fraction),
              "time step as a fraction of the lightest pair's contact time")
      .option("bulk-margin", shortest(d.system.bulk_margin),
              "width next to each wall excluded from the bulk, in d")
      .option("transient-strain", shortest(d.convergence.transient_strain),
              "least shear strain discarded before measuring (measuring starts once the flow is steady)")
      .option("max-transient-strain", shortest(d.convergence.max_transient_strain),
              "strain at which a flow still not steady ends the run unconverged; 0: measure from "
              "--transient-strain on, untested")
      .option("min-strain", shortest(d.convergence.min_strain),
              "measured strain before the run may stop")
      .option("max-strain", shortest(d.convergence.max_strain),
              "total strain at which the run stops unconverged")
      .option("rel-tol", shortest(d.convergence.rel_tol),
              "target relative standard error of mu; 0 runs to --max-strain")
      .option("sample-strain", shortest(d.measure.sample_strain), "strain between two samples")
      .flag("no-gamma-pdf", "skip the local shear rate (Gamma) histogram and dGamma")
      .flag("json", "print the statistics as one JSON object on stdout");
  return args;
}

engine::RunParameters read_parameters(const cli::Args& args) {
  engine::RunParameters p;
  p.point.stiffness = args.number("S");
  p.point.inertial_number = args.number("I");
  p.point.friction = args.number("mu-p");
  const std::int64_t grains = args.integer("grains");
  if (grains < 0 || grains > 2'000'000'000)
    throw cli::UsageError("--grains " + args.text("grains") + ": must be >= 2");
  p.system.grains = static_cast<int>(grains);
  p.system.height = args.number("height");
  const std::int64_t seed = args.integer("seed");
  if (seed < 0) throw cli::UsageError("--seed " + args.text("seed") + ": must be >= 0");
  p.system.seed = static_cast<std::uint64_t>(seed);
  p.system.polydispersity = args.number("polydispersity");
  p.system.restitution = args.number("restitution");
  p.system.kt_over_kn = args.number("kt-over-kn");
  p.system.wall_mass_ratio = args.number("wall-mass-ratio");
  p.system.overlap_limit = args.number("overlap-limit");
  p.system.dt_fraction = args.number("dt-fraction");
  p.system.bulk_margin = args.number("bulk-margin");
  p.convergence.transient_strain = args.number("transient-strain");
  p.convergence.max_transient_strain = args.number("max-transient-strain");
  p.convergence.min_strain = args.number("min-strain");
  p.convergence.max_strain = args.number("max-strain");
  p.convergence.rel_tol = args.number("rel-tol");
  p.measure.sample_strain = args.number("sample-strain");
  p.measure.gamma_pdf = !args.is_set("no-gamma-pdf");
  return p;
}

// The engine names a broken rule by its snake_case field ("mu_p"); the user typed a flag
// ("--mu-p"), so the message names the flag and the text as typed: "--mu-p -1: must be >= 0".
cli::UsageError as_usage_error(const engine::ParameterError& error, const cli::Args& args) {
  std::string flag = error.field();
  std::replace(flag.begin(), flag.end(), '_', '-');
  std::string value = error.value();
  try {
    value = args.text(flag);
  } catch (const std::logic_error&) {
    flag = error.field();  // not a flag of this command: keep the engine's own wording
  }
  return cli::UsageError("--" + flag + " " + value + ": " + error.rule());
}

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char buffer[32];
  const long s = std::lround(seconds);
  if (s >= 3600)
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  return buffer;
}

// One progress line on stderr, at most every `interval` seconds: rewritten in place with \r on a
// terminal, one line per report (every few seconds) when stderr goes to a file.
class ProgressLine {
 public:
  ProgressLine() : terminal_(isatty(fileno(stderr)) != 0), interval_(terminal_ ? 0.5 : 5.0) {}

  void report(const engine::Progress& p, Clock::time_point now,
              std::optional<Clock::time_point> shear_start, double strain_at_shear_start) {
    if (seconds_between(last_, now) < interval_) return;
    last_ = now;
    char line[256];
    if (p.phase == engine::Phase::preparing) {
      std::snprintf(line, sizeof line, "preparing  step %llu",
                    static_cast<unsigned long long>(p.steps));
    } else {
      // ETA from the strain rate since the start of shear; an upper bound since the run may
      // converge earlier.
      double eta = NAN;
      if (shear_start) {
        const double rate = (p.strain - strain_at_shear_start) / seconds_between(*shear_start, now);
        if (rate > 0) eta = (p.target_strain - p.strain) / rate;
      }
      std::snprintf(line, sizeof line, "%-10s strain %.3g/%.3g  mu %.4g +- %.2g  ETA <= %s",
                    engine::to_string(p.phase), p.strain, p.target_strain, p.mu, p.mu_err,
                    duration_text(eta).c_str());
    }
    if (terminal_) {
      std::fprintf(stderr, "\r%-79s", line);
      dirty_ = true;
    } else {
      std::fprintf(stderr, "%s\n", line);
    }
    std::fflush(stderr);
  }

  void finish() {
    if (dirty_) std::fprintf(stderr, "\r%-79s\r", "");
    std::fflush(stderr);
  }

 private:
  bool terminal_;
  double interval_;
  bool dirty_ = false;
  Clock::time_point last_{};
};

void print_table(const std::vector<std::pair<std::string, nlohmann::json>>& fields) {
  auto find = [&](const std::string& key) -> const nlohmann::json* {
    for (const auto& [k, v] : fields)
      if (k == key) return &v;
    return nullptr;
  };
  auto text = [](const nlohmann::json& v) {
    if (v.is_null()) return std::string("-");
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_float()) return shortest(v.get<double>());
    return v.dump();
  };
  for (const auto& [key, value] : fields) {
    if (key.size() > 4 && key.ends_with("_err")) continue;
    std::string row = text(value);
    if (const nlohmann::json* error = find(key + "_err")) row += "  +- " + text(*error);
    std::printf("  %-26s %s\n", key.c_str(), row.c_str());
  }
}

}  // namespace

int simulate(int argc, char** argv) {
  const Clock::time_point start = Clock::now();
  cli::Args args = declare_flags();
  if (!args.parse(argc, argv)) return 0;
  const engine::RunParameters parameters = read_parameters(args);
  try {
    engine::validate(parameters);
  } catch (const engine::ParameterError& error) {
    throw as_usage_error(error, args);
  }

  engine::Simulation simulation(parameters);
  ProgressLine progress_line;
  // Shear-phase timing: chunks that end while preparing are preparation; the chunk in which
  // shear starts is split in proportion to its steps (preparation_steps is known at the end).
  std::optional<Clock::time_point> shear_start;
  double strain_at_shear_start = 0;
  std::uint64_t straddle_first_step = 0, straddle_last_step = 0;
  double straddle_seconds = 0, later_shear_seconds = 0;
  // Chunks of about 0.2 s: short enough for a live progress line, long enough to cost nothing.
  std::uint64_t chunk = 1000;
  std::uint64_t steps_before = simulation.progress().steps;
  while (!simulation.done()) {
    const Clock::time_point before = Clock::now();
    const engine::Progress p = simulation.advance(chunk);
    const Clock::time_point after = Clock::now();
    const double took = seconds_between(before, after);
    if (shear_start) {
      later_shear_seconds += took;
    } else if (p.phase != engine::Phase::preparing) {
      shear_start = after, strain_at_shear_start = p.strain;
      straddle_first_step = steps_before, straddle_last_step = p.steps, straddle_seconds = took;
    }
    steps_before = p.steps;
    chunk = std::clamp<std::uint64_t>(
        static_cast<std::uint64_t>(static_cast<double>(chunk) * 0.2 / std::max(took, 1e-4)), 100,
        10'000'000);
    progress_line.report(p, after, shear_start, strain_at_shear_start);
  }
  progress_line.finish();
  const Clock::time_point end = Clock::now();

  const engine::RunResults results = simulation.results();
  server::RunCost cost;
  cost.wall_seconds = seconds_between(start, end);
  if (shear_start && straddle_last_step > straddle_first_step) {
    // t_shear = t_later + t_straddle · (shear steps in the straddling chunk / its steps)
    const double straddle_shear_steps =
        static_cast<double>(straddle_last_step) -
        static_cast<double>(std::max(results.preparation_steps, straddle_first_step));
    const double shear_seconds =
        later_shear_seconds + straddle_seconds * straddle_shear_steps /
                                  static_cast<double>(straddle_last_step - straddle_first_step);
    // particle-steps/s = N · shear steps / t_shear
    if (shear_seconds > 0)
      cost.particle_steps_per_second =
          parameters.system.grains * static_cast<double>(results.steps) / shear_seconds;
  }
  if (args.is_set("json")) {
    std::cout << server::results_to_json(parameters, results, cost).dump(2) << "\n";
  } else {
    std::printf("granular simulate: %s\n", engine::to_string(results.status));
    print_table(server::scalar_fields(parameters, results, cost));
  }
  std::cout.flush();
  if (results.status == engine::RunStatus::unstable) {
    std::cerr << "granular simulate: unstable run: " << results.message << "\n";
    return 1;
  }
  return 0;
}

}  // namespace granular::commands
