#pragma once
// Detection of a run that went wrong, with a message saying what happened and what to change.
#include <optional>
#include <string>

#include "engine/system.hpp"

namespace granular::engine {

struct StabilityContext {
  double stiffness;     // S, for the advice
  double strain;        // where it happened
  double built_height;  // H when the cell was built
};

// Non-finite positions or velocities, a grain outside the cell, or the top wall running away
// (H beyond twice or below a third of the height the cell was built with).
std::optional<std::string> find_instability(const System& system, const StabilityContext& context);

// The message for a contact deeper than overlap_limit × the smaller radius (names the worst one).
std::string overlap_message(const System& system, const StabilityContext& context);

}  // namespace granular::engine
