// Thousands of mutated request bodies against the real HTTP API and store on loopback: every
// answer is a client error or a success, never a 5xx, and every error body is JSON.
#include <random>
#include <string>
#include <vector>

#include "api_server.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// Byte-level mutations: the JSON parser, the sweep parser and the routes' own checks all see
// broken input, including cut and stray UTF-8 sequences.
class ByteMutator {
 public:
  explicit ByteMutator(std::uint32_t seed) : random_(seed) {}

  std::string mutate(std::string text) {
    for (int m = 0, n = 1 + pick(3); m < n; ++m) {
      const std::size_t at = text.empty() ? 0 : pick(text.size());
      switch (pick(6)) {
        case 0: if (!text.empty()) text.erase(at, 1 + pick(4)); break;
        case 1: text.insert(at, 1, kInteresting[pick(std::size(kInteresting))]); break;
        case 2: text.insert(at, kFragments[pick(std::size(kFragments))]); break;
        case 3: if (!text.empty()) text[at] = static_cast<char>(pick(256)); break;
        case 4: text = text.substr(0, at); break;
        default: if (!text.empty()) text.insert(at, text.substr(at, 1 + pick(8))); break;
      }
    }
    return text;
  }

 private:
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(random_); }

  static constexpr char kInteresting[] = {'{', '}', '[', ']', '"', ',', ':', '\\', '\0', '\xc3', '\xa9', '\xff', '\x80', '-', 'e', '0'};
  static inline const std::string kFragments[] = {"\xc3\xa9", "\"\xc3\xa9\"", "1e400", "-0", "null", "true", "[]", "{}",
                                                  "\"\\u00", "\"\\ud800\"", "\xe2\x82", "\xf0\x9f\x98\x80", "NaN"};
  std::mt19937 random_;
};

class HttpFuzz : public testing::ApiTest {};

TEST_F(HttpFuzz, MutatedBodiesNeverGetA5xx) {
  // A campaign, so that the routes naming it reach their body checks.
  post("/api/campaigns", testing::kSweep, 201);
  struct Route {
    std::string path, body;
  };
  const std::vector<Route> routes = {
      {"/api/campaigns", testing::kSweep},
      {"/api/campaigns", R"({"name": "é", "grid": {"S": [100], "I": [0.1], "mu_p": [0]}})"},
      {"/api/campaigns/tiny/extend", R"({"max_strain": 100})"},
      {"/api/campaigns/1/retry", "{}"},
      {"/api/work/lease", R"({"worker": "fuzz"})"},
      {"/api/slurm/jobs", R"({"job_id": "123", "workers": 2, "detail": "partition é"})"},
      {"/api/work/0123456789abcdef/fail?lease=1", R"({"message": "é"})"},
      {"/api/work/0123456789abcdef/heartbeat?lease=1", R"({"strain": 0.5, "mu": 0.31, "mu_err": null})"},
      {"/api/work/0123456789abcdef/checkpoint?lease=1&strain=0.5", "GRANULAR checkpoint"},
      {"/api/work/0123456789abcdef/provenance?lease=1",
       R"({"note": "started", "host": "é", "code_version": "v1", "compiler_flags": "-O3", "seed": 1})"},
  };
  ByteMutator mutator(20261216);
  int answered = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Route& route = routes[static_cast<std::size_t>(trial) % routes.size()];
    const std::string body = trial < static_cast<int>(routes.size()) ? route.body : mutator.mutate(route.body);
    auto result = client_->Post(route.path.c_str(), headers_, body, "application/json");
    ASSERT_TRUE(result) << route.path << " " << json(body).dump(-1, ' ', true, json::error_handler_t::replace);
    ++answered;
    ASSERT_LT(result->status, 500) << route.path << " answered " << result->status << ": " << result->body
                                   << "\nbody: " << json(body).dump(-1, ' ', true, json::error_handler_t::replace);
    if (result->status >= 400) {
      ASSERT_FALSE(json::parse(result->body, nullptr, false).is_discarded()) << result->body;
    }
  }
  EXPECT_EQ(answered, 3000);
}

TEST_F(HttpFuzz, ASyntaxErrorNextToANonAsciiCharacterIs400WithThePosition) {
  json error = post("/api/campaigns", "{\"name\": \"\xc3\xa9\"\xc3\xa9}", 400);
  EXPECT_NE(error["error"].get<std::string>().find("line 1, column"), std::string::npos) << error.dump();
}

}  // namespace
}  // namespace granular::server
