#pragma once
// FNV-1a 64 (Fowler–Noll–Vo), the project's one hash: it names runs (engine/identity.hpp),
// checks checkpoint payloads (engine/checkpoint/archive.hpp) and may tag HTTP answers. A change
// here changes every run id and refuses every stored checkpoint.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace granular::engine {

// h = (h XOR byte) × 1099511628211 for every byte, from the offset basis 14695981039346656037.
// Parts added one after the other hash as their concatenation.
class Fnv1a {
 public:
  constexpr Fnv1a& add(std::string_view text) {
    for (const char c : text) mix(static_cast<unsigned char>(c));
    return *this;
  }
  constexpr Fnv1a& add(std::span<const std::byte> bytes) {
    for (const std::byte b : bytes) mix(static_cast<unsigned char>(b));
    return *this;
  }
  constexpr std::uint64_t value() const { return hash_; }

 private:
  constexpr void mix(unsigned char byte) { hash_ = (hash_ ^ byte) * 1099511628211ull; }
  std::uint64_t hash_ = 14695981039346656037ull;
};

constexpr std::uint64_t fnv1a(std::string_view text) { return Fnv1a().add(text).value(); }
constexpr std::uint64_t fnv1a(std::span<const std::byte> bytes) { return Fnv1a().add(bytes).value(); }

// 16 lower-case hex digits, the most significant first (run ids are these of fnv1a).
inline std::string hex16(std::uint64_t value) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text(16, '0');
  for (int i = 15; i >= 0; --i, value >>= 4) text[static_cast<std::size_t>(i)] = kHex[value & 0xf];
  return text;
}

}  // namespace granular::engine
