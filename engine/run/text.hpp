#pragma once
// Numbers in the run's messages.
#include <sstream>
#include <string>

namespace granular::engine::run {

// Shortest round-trip text of a number, for messages.
inline std::string shortest(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace granular::engine::run
