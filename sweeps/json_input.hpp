#pragma once
// The one door through which the product reads JSON: sweep files, HTTP bodies, worker protocol
// messages (both ways). nlohmann's parser accepts any size and nesting and keeps the last of two
// equal keys; here a text is refused, before it is parsed, when it is larger than max_bytes or
// nested deeper than max_depth (nlohmann recurses per level: ~70 000 levels overflow the stack),
// and while it is parsed when an object repeats a key. Errors name the JSON path and the limit.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace granular::sweeps {

// 4 MiB: the largest sweep a user writes by hand is a few kB; a 100 000-point list is ~4 MB.
inline constexpr std::size_t kMaxJsonBytes = 4u << 20;
// 64: a sweep file is nested 5 levels deep (overrides/0/where/S/min); a worker message 3.
inline constexpr int kMaxJsonDepth = 64;

struct JsonLimits {
  std::size_t max_bytes = kMaxJsonBytes;
  int max_depth = kMaxJsonDepth;
};

class JsonInputError : public std::invalid_argument {
 public:
  enum class Kind { empty, too_large, too_deep, duplicate_key, syntax, unreadable };
  JsonInputError(Kind kind, std::string path, const std::string& message);
  Kind kind() const { return kind_; }
  const std::string& path() const { return path_; }  // JSON pointer, "" for the whole text
  // The message without the path ("nested deeper than 64 levels ...").
  const std::string& rule() const { return rule_; }

 private:
  Kind kind_;
  std::string path_, rule_;
};

// Parses `text` within `limits`; throws JsonInputError.
nlohmann::json parse_json(std::string_view text, const JsonLimits& limits = {});

// The text of a file of at most `max_bytes`, read without reading further: a regular file or a
// pipe (e.g. `plan <(cat sweep.json)`); a device (/dev/zero), a directory or a larger file is
// refused naming the path. Throws JsonInputError (kind unreadable or too_large).
std::string read_json_file(const std::string& file_path, std::size_t max_bytes = kMaxJsonBytes);

}  // namespace granular::sweeps
