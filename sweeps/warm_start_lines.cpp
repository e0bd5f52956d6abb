#include "sweeps/warm_start_lines.hpp"

#include <algorithm>
#include <map>

#include "engine/schema/parameter_fields.hpp"

namespace granular::sweeps {
namespace {

// Every identity parameter but I: runs with equal keys lie on one line in I.
std::vector<double> line_key(const engine::RunParameters& run) {
  std::vector<double> key;
  for (const auto& field : engine::schema::parameter_fields())
    if (field.identity && field.name != "I") key.push_back(engine::schema::value_of(field, run));
  return key;
}

}  // namespace

std::string_view to_string(WarmStart warm_start) {
  switch (warm_start) {
    case WarmStart::none:
      return "none";
    case WarmStart::from_high_I:
      return "from_high_I";
    case WarmStart::from_low_I:
      return "from_low_I";
  }
  return "none";
}

std::optional<WarmStart> warm_start_from_string(std::string_view text) {
  for (WarmStart w : {WarmStart::none, WarmStart::from_high_I, WarmStart::from_low_I})
    if (to_string(w) == text) return w;
  return std::nullopt;
}

std::vector<std::optional<std::size_t>> warm_start_sources(
    std::span<const engine::RunParameters> runs, WarmStart warm_start) {
  std::vector<std::optional<std::size_t>> sources(runs.size());
  if (warm_start == WarmStart::none) return sources;
  // Per line: I -> the first run with that I (a run listed twice is one run).
  std::map<std::vector<double>, std::map<double, std::size_t>> lines;
  for (std::size_t k = 0; k < runs.size(); ++k)
    lines[line_key(runs[k])].emplace(runs[k].point.inertial_number, k);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& line = lines[line_key(runs[k])];
    const auto here = line.find(runs[k].point.inertial_number);
    if (warm_start == WarmStart::from_high_I) {
      // The next higher I, if any.
      if (const auto higher = std::next(here); higher != line.end()) sources[k] = higher->second;
    } else if (here != line.begin()) {
      sources[k] = std::prev(here)->second;
    }
  }
  return sources;
}

}  // namespace granular::sweeps
