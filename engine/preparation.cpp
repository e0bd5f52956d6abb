#include "engine/preparation.hpp"

#include <string_view>

#include "engine/simulation.hpp"

namespace granular::engine {
namespace {

// The next "key=value;" entry of a preparation text, advancing `text` past it.
std::string_view next_entry(std::string_view& text) {
  const auto end = text.find(';');
  const std::string_view entry = text.substr(0, end);
  text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
  return entry;
}

}  // namespace

void check_same_preparation(const RunParameters& made_for, const RunParameters& run) {
  const std::string was_text = preparation_text(made_for), is_text = preparation_text(run);
  std::string_view was = was_text, is = is_text;
  // Both texts list the same keys in the same order (the same function wrote them).
  while (!was.empty() || !is.empty()) {
    const std::string_view was_entry = next_entry(was), is_entry = next_entry(is);
    if (was_entry == is_entry) continue;
    // The first entry is the engine version, the others are key=value.
    const auto equals = is_entry.find('=');
    const bool version = equals == std::string_view::npos;
    const std::string_view field = version ? std::string_view("engine version") : is_entry.substr(0, equals);
    const std::string_view was_value = version ? was_entry : was_entry.substr(was_entry.find('=') + 1);
    const std::string_view is_value = version ? is_entry : is_entry.substr(equals + 1);
    throw CheckpointError("prepared packing: made with " + std::string(field) + " = " + std::string(was_value) +
                          ", this run has " + std::string(is_value));
  }
}

}  // namespace granular::engine
