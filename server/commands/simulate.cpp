// Placeholder until its issue lands; replaced by the real command.
#include <iostream>

#include "server/commands.hpp"

namespace granular::commands {
int simulate(int, char**) {
  std::cerr << "granular simulate: not built yet\n";
  return 1;
}
}  // namespace granular::commands
