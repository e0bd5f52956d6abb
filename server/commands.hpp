#pragma once
// The `granular` subcommands. Each takes the arguments after its name and returns the exit
// code: 0 ok, 1 a run or the service failed, 2 bad input.
namespace granular::commands {
int simulate(int argc, char** argv);   // server/commands/simulate.cpp
int run(int argc, char** argv);        // server/commands/run.cpp
int plan(int argc, char** argv);       // server/commands/plan.cpp
int campaigns(int argc, char** argv);  // server/commands/campaigns.cpp
int export_(int argc, char** argv);    // server/commands/export.cpp
int serve(int argc, char** argv);      // server/commands/serve.cpp
int worker(int argc, char** argv);     // server/commands/worker.cpp
int slurm(int argc, char** argv);      // server/commands/slurm.cpp
int schema(int argc, char** argv);     // server/commands/schema.cpp
}  // namespace granular::commands
