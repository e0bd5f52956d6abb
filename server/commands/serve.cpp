// Placeholder until its issue lands; replaced by the real command.
#include <iostream>

#include "server/commands.hpp"

namespace granular::commands {
int serve(int, char**) {
  std::cerr << "granular serve: not built yet\n";
  return 1;
}
}  // namespace granular::commands
