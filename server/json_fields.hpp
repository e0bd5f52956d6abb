#pragma once
// The keys of a JSON object a client sent (an HTTP body, a worker protocol message): a key that
// is not known is refused, with the closest known one (sweeps/spelling.hpp), so that a typo is
// not ignored (a misspelt max_strain would extend by the default). The server answers a
// FieldError with 400, its message and its JSON pointer.
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace granular::server {

class FieldError : public std::invalid_argument {
 public:
  FieldError(const std::string& message, std::string path)
      : std::invalid_argument(message), path_(std::move(path)) {}
  const std::string& path() const { return path_; }  // JSON pointer, "" for the whole object

 private:
  std::string path_;
};

// "\"x\" is not known (did you mean \"y\"?)": a value (a key, a query value) that is not one of
// `known`, with the closest known one, or else the list of them.
std::string unknown_value(const std::string& given, const std::vector<std::string>& known);

// Throws FieldError at "/key" for the first key of `object` that is not in `known`.
void require_keys(const nlohmann::json& object, const std::vector<std::string>& known);

}  // namespace granular::server
