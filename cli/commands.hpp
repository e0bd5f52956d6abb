#pragma once
// The `granular` subcommands. Each takes the arguments after its name and returns the exit
// code: 0 ok, 1 a run or the service failed, 2 bad input.
namespace granular::commands {
int simulate(int argc, char** argv);   // cli/commands/simulate.cpp
int run(int argc, char** argv);        // cli/commands/run.cpp
int plan(int argc, char** argv);       // cli/commands/plan.cpp
int campaigns(int argc, char** argv);  // cli/commands/campaigns.cpp
int export_(int argc, char** argv);    // cli/commands/export.cpp
int analyse(int argc, char** argv);    // cli/commands/analyse.cpp
int serve(int argc, char** argv);      // cli/commands/serve.cpp
int worker(int argc, char** argv);     // cli/commands/worker.cpp
int slurm(int argc, char** argv);      // cli/commands/slurm.cpp
int schema(int argc, char** argv);     // cli/commands/schema.cpp
int archive(int argc, char** argv);    // cli/commands/archive.cpp
}  // namespace granular::commands
