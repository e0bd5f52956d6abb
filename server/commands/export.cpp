// Placeholder until its issue lands; replaced by the real command.
#include <iostream>

#include "server/commands.hpp"

namespace granular::commands {
int export_(int, char**) {
  std::cerr << "granular export: not built yet\n";
  return 1;
}
}  // namespace granular::commands
