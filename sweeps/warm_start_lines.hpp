#pragma once
// Warm start along I (README, "Warm start"): the lines of a sweep and the order along each one.
// A line is the runs that differ only in I (same S, μp and every other parameter of the run's
// identity); along it, each run starts from the sheared end state of its neighbour in I.
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "engine/parameters.hpp"

namespace granular::sweeps {

enum class WarmStart {
  none,         // every run starts cold from its packing (the default)
  from_high_I,  // the highest I of a line starts cold, each lower I from the next higher one
  from_low_I,   // the lowest I starts cold, each higher I from the next lower one
};
std::string_view to_string(WarmStart warm_start);
std::optional<WarmStart> warm_start_from_string(std::string_view text);

// One entry per run: the index of the run it starts from, or none (a cold start). Runs with the
// same parameters (the same run) get the same source; a line's first run in the order has none.
std::vector<std::optional<std::size_t>> warm_start_sources(
    std::span<const engine::RunParameters> runs, WarmStart warm_start);

}  // namespace granular::sweeps
