// `granular simulate`: one state point of the shear cell from the command line. Builds the run
// from flags (defaults: the paper's scene, docs/design.md §3), drives it in chunks with a progress line
// on stderr, then prints the statistics as JSON (--json) or as a table.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "engine/parameters.hpp"
#include "engine/schema/parameter_fields.hpp"
#include "engine/simulation.hpp"
#include "server/results_json.hpp"
#include "sweeps/thread_cpu_time.hpp"

namespace granular::commands {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The flag of a parameter: its table name with dashes (dt_fraction: --dt-fraction).
std::string flag_name(const engine::schema::ParameterField& field) {
  std::string flag(field.name);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

std::string shortest(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

cli::Args declare_flags() {
  engine::RunParameters d;
  cli::Args args(
      "granular simulate [options] [--json [--series]]",
      "Runs one state point (S, I, mu_p) of the 2D plane-shear cell: prepares a packing under the\n"
      "confining pressure P, shears it at the target inertial number, and stops when the\n"
      "relative error of mu is below --rel-tol (status converged) or at --max-strain\n"
      "(unconverged), or at a contact deeper than --overlap-limit (overlap_bound: the linear law's\n"
      "validity bound, statistics measured before it kept). Units: d = m = P = 1. Exit 0\n"
      "converged/unconverged/overlap_bound, 1 unstable, 2 bad input.");
  // One flag per parameter of the table (engine/schema/parameter_fields.hpp): --dt-fraction for
  // dt_fraction; an on-by-default switch becomes --no-<name>.
  for (const auto& field : engine::schema::parameter_fields()) {
    if (!field.value_names.empty()) {
      // A named field takes its value's name: --wall-control pressure_feedback.
      const auto code = static_cast<std::size_t>(engine::schema::value_of(field, d));
      args.option(
          flag_name(field), std::string(field.value_names[code]),
          std::string(field.help) + " (one of " + engine::schema::value_names_text(field) + ")");
      continue;
    }
    std::visit(
        [&](auto* member) {
          using Value = std::remove_cvref_t<decltype(*member)>;
          if constexpr (std::is_same_v<Value, bool>)
            // The table's help says what the switch does when on; --no-<name> turns it off.
            args.flag((*member ? "no-" : "") + flag_name(field),
                      *member ? "do not " + std::string(field.help) + " (on by default)" : std::string(field.help));
          else if constexpr (std::is_same_v<Value, double>)
            args.option(flag_name(field), shortest(*member), std::string(field.help));
          else
            args.option(flag_name(field), std::to_string(*member), std::string(field.help));
        },
        field.member(d));
  }
  args.flag("json", "print the statistics as one JSON object on stdout");
  args.flag("series", "with --json: add every sample of the shear (strain, mu, I, V, ...) as \"series\"");
  return args;
}

engine::RunParameters read_parameters(const cli::Args& args) {
  engine::RunParameters p;
  for (const auto& field : engine::schema::parameter_fields()) {
    const std::string flag = flag_name(field);
    if (!field.value_names.empty()) {
      const auto code = engine::schema::named_value(field, args.text(flag));
      if (!code)
        throw cli::UsageError("--" + flag + " " + args.text(flag) + ": must be one of " +
                              engine::schema::value_names_text(field));
      std::visit(
          [&](auto* member) {
            *member = static_cast<std::remove_cvref_t<decltype(*member)>>(*code);
          },
          field.member(p));
      continue;
    }
    std::visit(
        [&](auto* member) {
          using Value = std::remove_cvref_t<decltype(*member)>;
          if constexpr (std::is_same_v<Value, bool>) {
            *member = *member ? !args.is_set("no-" + flag) : args.is_set(flag);
          } else if constexpr (std::is_same_v<Value, double>) {
            *member = args.number(flag);
          } else {
            // Counts and the seed: integers >= 0 that fit the member (the engine checks the range).
            const std::int64_t value = args.integer(flag);
            if (value < 0) throw cli::UsageError("--" + flag + " " + args.text(flag) + ": must be >= 0");
            if (static_cast<std::uint64_t>(value) > static_cast<std::uint64_t>(std::numeric_limits<Value>::max()))
              throw cli::UsageError("--" + flag + " " + args.text(flag) + ": too large");
            *member = static_cast<Value>(value);
          }
        },
        field.member(p));
  }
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
  const double cpu_start = sweeps::thread_cpu_seconds();
  cli::Args args = declare_flags();
  if (!args.parse(argc, argv)) return 0;
  if (args.is_set("series") && !args.is_set("json"))
    throw cli::UsageError("--series adds the series to the JSON output: it needs --json");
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
  cost.cpu_seconds = sweeps::thread_cpu_seconds() - cpu_start;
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
    nlohmann::json out = server::results_to_json(parameters, results, cost);
    if (args.is_set("series")) out["series"] = server::series_to_json(results.series);
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("granular simulate: %s\n", engine::to_string(results.status));
    print_table(server::scalar_fields(parameters, results, cost));
  }
  std::cout.flush();
  if (results.status == engine::RunStatus::unstable) {
    std::cerr << "granular simulate: unstable run: " << results.message << "\n";
    return 1;
  }
  if (results.status == engine::RunStatus::overlap_bound)
    std::cerr << "granular simulate: stopped at the overlap bound (statistics measured before it kept): "
              << results.message << "\n";
  return 0;
}

}  // namespace granular::commands
