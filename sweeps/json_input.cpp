#include "sweeps/json_input.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>
#include <vector>

namespace granular::sweeps {

using nlohmann::json;

namespace {

std::string format_message(const std::string& path, const std::string& rule) {
  return (path.empty() ? std::string("/") : path) + ": " + rule;
}

// RFC 6901: '~' and '/' inside a key are escaped.
std::string escaped(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

// The depth of the deepest container, scanned without parsing (strings skipped, escapes
// included), so that a text too deep for the recursive parser never reaches it.
void check_depth(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t at = 0; at < text.size(); ++at) {
    const char c = text[at];
    if (in_string) {
      if (c == '\\')
        ++at;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > max_depth)
        throw JsonInputError(JsonInputError::Kind::too_deep, "",
                             "nested deeper than " + std::to_string(max_depth) +
                                 " levels (at byte " + std::to_string(at) + ")");
    } else if ((c == '}' || c == ']') && depth > 0) {
      --depth;
    }
  }
}

// Where the parser is: one frame per open container, each with the element being read.
struct Frame {
  bool object = false;
  std::set<std::string> keys;
  std::string key;
  std::size_t index = 0;
};

std::string path_of(const std::vector<Frame>& frames) {
  std::string path;
  for (const Frame& frame : frames)
    path += "/" + (frame.object ? escaped(frame.key) : std::to_string(frame.index));
  return path;
}

// The parser's message without its "[json.exception.parse_error.101] " prefix; what is not
// valid UTF-8 in the bytes it quotes becomes U+FFFD, so that the message can be sent as JSON.
std::string parser_message(const json::exception& error) {
  std::string what = error.what();
  if (auto at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
  return json::parse(json(what).dump(-1, ' ', false, json::error_handler_t::replace))
      .get<std::string>();
}

}  // namespace

JsonInputError::JsonInputError(Kind kind, std::string path, const std::string& message)
    : std::invalid_argument(format_message(path, message)),
      kind_(kind),
      path_(std::move(path)),
      rule_(message) {}

json parse_json(std::string_view text, const JsonLimits& limits) {
  if (text.size() > limits.max_bytes)
    throw JsonInputError(JsonInputError::Kind::too_large, "",
                         "is " + std::to_string(text.size()) + " bytes, more than the limit of " +
                             std::to_string(limits.max_bytes));
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
    throw JsonInputError(JsonInputError::Kind::empty, "", "is empty: expected a JSON value");
  check_depth(text, limits.max_depth);

  std::vector<Frame> frames;
  // After a value (a scalar or a closed container) inside a list, the list's next index.
  const auto next_element = [&frames] {
    if (!frames.empty() && !frames.back().object) ++frames.back().index;
  };
  const json::parser_callback_t refuse_duplicates = [&](int, json::parse_event_t event,
                                                        json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames.push_back({true, {}, {}, 0});
        break;
      case json::parse_event_t::array_start:
        frames.push_back({false, {}, {}, 0});
        break;
      case json::parse_event_t::key: {
        Frame& frame = frames.back();
        frame.key = parsed.get<std::string>();
        if (!frame.keys.insert(frame.key).second)
          throw JsonInputError(JsonInputError::Kind::duplicate_key, path_of(frames),
                               "duplicate key (a key may appear once in an object)");
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames.pop_back();
        next_element();
        break;
      case json::parse_event_t::value:
        next_element();
        break;
    }
    return true;
  };
  try {
    return json::parse(text, refuse_duplicates);
  } catch (const json::exception& error) {  // syntax errors, and numbers beyond double range
    throw JsonInputError(JsonInputError::Kind::syntax, "",
                         "not valid JSON: " + parser_message(error));
  }
}

std::string read_json_file(const std::string& file_path, std::size_t max_bytes) {
  const auto refuse = [&](JsonInputError::Kind kind, const std::string& why) {
    throw JsonInputError(kind, "", file_path + ": " + why);
  };
  const int fd = ::open(file_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    refuse(JsonInputError::Kind::unreadable, std::string("cannot read: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0)
    refuse(JsonInputError::Kind::unreadable, std::string("cannot read: ") + std::strerror(errno));
  if (S_ISDIR(info.st_mode))
    refuse(JsonInputError::Kind::unreadable, "is a directory, not a JSON file");
  if (!S_ISREG(info.st_mode) && !S_ISFIFO(info.st_mode))
    refuse(JsonInputError::Kind::unreadable,
           "is not a regular file (a device or a socket), not a JSON file");
  const std::string limit = "more than the limit of " + std::to_string(max_bytes) + " bytes";
  if (S_ISREG(info.st_mode) && static_cast<std::size_t>(info.st_size) > max_bytes)
    refuse(JsonInputError::Kind::too_large,
           "is " + std::to_string(info.st_size) + " bytes, " + limit);
  // At most max_bytes + 1: a file that grows, or a pipe, is refused once it passes the limit.
  std::string text;
  char buffer[65536];
  while (true) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      refuse(JsonInputError::Kind::unreadable, std::string("cannot read: ") + std::strerror(errno));
    if (got == 0) break;
    text.append(buffer, static_cast<std::size_t>(got));
    if (text.size() > max_bytes) refuse(JsonInputError::Kind::too_large, "has " + limit);
  }
  return text;
}

}  // namespace granular::sweeps
