#include "sweeps/sweep_values.hpp"

#include <algorithm>
#include <cmath>

#include "sweeps/spelling.hpp"

namespace granular::sweeps::detail {

using nlohmann::json;

// A value as the user wrote it, short enough for one line of error message.
std::string shown(const json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

// RFC 6901: '~' and '/' inside a key are escaped.
std::string child(const std::string& path, const std::string& key) {
  std::string escaped;
  for (char c : key) {
    if (c == '~') escaped += "~0";
    else if (c == '/') escaped += "~1";
    else escaped += c;
  }
  return path + "/" + escaped;
}
std::string child(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

namespace {

const char* type_name(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "a list";
    case json::value_t::object: return "an object";
    default: return "a number";
  }
}

}  // namespace

[[noreturn]] void wrong_type(const std::string& path, const json& value, const std::string& wanted) {
  throw SweepError(path, shown(value), "must be " + wanted + ", not " + type_name(value));
}

// Checks that `object` is an object whose keys are all in `allowed`.
void require_object(const std::string& path, const json& object,
                    const std::vector<std::string>& allowed) {
  if (!object.is_object()) wrong_type(path, object, "an object");
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string hint = closest_name(key, allowed);
    std::string known;
    for (const auto& name : allowed) known += (known.empty() ? "" : ", ") + name;
    throw SweepError(child(path, key), "",
                     "unknown key" + (hint.empty() ? " (known keys: " + known + ")"
                                                   : " (did you mean \"" + hint + "\"?)"));
  }
}

double number(const std::string& path, const json& value) {
  if (!value.is_number()) wrong_type(path, value, "a number");
  double x = value.get<double>();
  if (!std::isfinite(x)) throw SweepError(path, shown(value), "must be finite");
  return x;
}

// Integers may be written 500 or 500.0; 2.5 is refused.
std::int64_t integer(const std::string& path, const json& value, std::int64_t minimum,
                     std::int64_t maximum) {
  if (value.is_number_unsigned()) {
    auto x = value.get<std::uint64_t>();
    if (minimum > 0 && x < static_cast<std::uint64_t>(minimum))
      throw SweepError(path, shown(value), "must be >= " + std::to_string(minimum));
    if (x > static_cast<std::uint64_t>(maximum))
      throw SweepError(path, shown(value), "must be <= " + std::to_string(maximum));
    return static_cast<std::int64_t>(x);
  }
  if (value.is_number_integer()) {
    auto x = value.get<std::int64_t>();
    if (x < minimum) throw SweepError(path, shown(value), "must be >= " + std::to_string(minimum));
    if (x > maximum) throw SweepError(path, shown(value), "must be <= " + std::to_string(maximum));
    return x;
  }
  double x = number(path, value);
  if (x != std::floor(x)) throw SweepError(path, shown(value), "must be an integer");
  if (x < static_cast<double>(minimum))
    throw SweepError(path, shown(value), "must be >= " + std::to_string(minimum));
  // 9e18: below 2^63, so the conversion below is defined.
  if (x > static_cast<double>(maximum) || x >= 9e18)
    throw SweepError(path, shown(value), "must be <= " + std::to_string(maximum));
  return static_cast<std::int64_t>(x);
}

bool boolean(const std::string& path, const json& value) {
  if (!value.is_boolean()) wrong_type(path, value, "true or false");
  return value.get<bool>();
}

}  // namespace granular::sweeps::detail
