#include "server/json_fields.hpp"

#include <algorithm>

#include "sweeps/spelling.hpp"

namespace granular::server {

std::string unknown_value(const std::string& given, const std::vector<std::string>& known) {
  const std::string hint = sweeps::closest_name(given, known);
  if (!hint.empty()) return "\"" + given + "\" is not known (did you mean \"" + hint + "\"?)";
  std::string list;
  for (const std::string& name : known) list.append(list.empty() ? "" : ", ").append(name);
  return "\"" + given + "\" is not known (known: " + list + ")";
}

void require_keys(const nlohmann::json& object, const std::vector<std::string>& known) {
  for (const auto& [key, value] : object.items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw FieldError("/" + key + ": " + unknown_value(key, known), "/" + key);
}

}  // namespace granular::server
