// `granular`: one executable, a table of subcommands.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "store/build_info.hpp"

namespace {
struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};
constexpr Command kCommands[] = {
    {"simulate", granular::commands::simulate, "run one state point and print its statistics"},
    {"plan", granular::commands::plan, "estimate a sweep's cost (core-hours, wall time) before running it"},
    {"run", granular::commands::run, "run or resume a campaign from a sweep file"},
    {"campaigns", granular::commands::campaigns, "list campaigns with progress"},
    {"export", granular::commands::export_, "export a campaign's per-run statistics (csv|json)"},
    {"analyse", granular::commands::analyse, "print a campaign's fits and crossovers (JSON), without a server"},
    {"serve", granular::commands::serve, "HTTP API, dashboard and local workers"},
    {"worker", granular::commands::worker, "pull runs from a server and simulate them"},
    {"slurm", granular::commands::slurm, "submit workers to Slurm"},
    {"schema", granular::commands::schema, "print the parameter, statistic and status tables (--json: GET /api/schema)"},
    {"archive", granular::commands::archive, "copy a store without end states and packings, for reading and serving"},
};

void print_usage(std::ostream& out) {
  out << "usage: granular <command> [options]   (granular <command> --help for each)\n\n"
         "2D DEM plane-shear campaigns over (S, I, mu_p), version "
      << granular::store::code_version() << "\n\ncommands:\n";
  for (const auto& c : kCommands) out << "  " << c.name << std::string(12 - std::strlen(c.name), ' ') << c.summary << "\n";
}

// The engine of a Release build is compiled for GRANULAR_ENGINE_MARCH (engine/CMakeLists.txt);
// on a CPU without AVX2/FMA it would die of SIGILL mid-run, so say it plainly up front.
bool cpu_runs_the_engine() {
#if defined(GRANULAR_ENGINE_MARCH) && defined(__x86_64__)
  if (std::strcmp(GRANULAR_ENGINE_MARCH, "x86-64-v3") == 0 &&
      !(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))) {
    std::cerr << "granular: this build's engine needs AVX2 and FMA (-march=x86-64-v3), which this CPU lacks; "
                 "rebuild with: cmake -DGRANULAR_MARCH=x86-64-v2 ...\n";
    return false;
  }
#endif
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  if (!cpu_runs_the_engine()) return 2;
  if (argc < 2) {
    print_usage(std::cerr);
    return 2;
  }
  std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << granular::store::code_version() << "\n";
    return 0;
  }
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(argc - 2, argv + 2);
    } catch (const granular::cli::UsageError& e) {
      std::cerr << "granular " << name << ": " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "granular " << name << ": " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "granular: unknown command '" << name << "'\n";
  print_usage(std::cerr);
  return 2;
}
