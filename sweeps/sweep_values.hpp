#pragma once
// Reading one value of a sweep file: its JSON type and its rule, a broken one reported as a
// SweepError at the value's JSON pointer ("/grid/S/1: -5 must be > 0"). The parser's parts
// (sweep_file.cpp, sweep_grid.cpp) share them; nothing else needs them.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sweeps/sweep_file.hpp"

namespace granular::sweeps::detail {

// A value as the user wrote it, short enough for one line of error message.
std::string shown(const nlohmann::json& value);
// The JSON pointer of a key (RFC 6901 escapes) or an index under `path`.
std::string child(const std::string& path, const std::string& key);
std::string child(const std::string& path, std::size_t index);
// Throws "<path>: <value> must be <wanted>, not <its type>".
[[noreturn]] void wrong_type(const std::string& path, const nlohmann::json& value,
                             const std::string& wanted);
// Checks that `object` is an object whose keys are all in `allowed` (an unknown one is refused
// with the closest known key).
void require_object(const std::string& path, const nlohmann::json& object,
                    const std::vector<std::string>& allowed);
// A finite number.
double number(const std::string& path, const nlohmann::json& value);
// An integer in [minimum, maximum], written 500 or 500.0 (2.5 is refused).
std::int64_t integer(const std::string& path, const nlohmann::json& value, std::int64_t minimum,
                     std::int64_t maximum);
bool boolean(const std::string& path, const nlohmann::json& value);

}  // namespace granular::sweeps::detail
