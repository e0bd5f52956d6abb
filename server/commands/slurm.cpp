// Placeholder until its issue lands; replaced by the real command.
#include <iostream>

#include "server/commands.hpp"

namespace granular::commands {
int slurm(int, char**) {
  std::cerr << "granular slurm: not built yet\n";
  return 1;
}
}  // namespace granular::commands
