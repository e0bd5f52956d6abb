#pragma once
// Byte archives for checkpoints: one field list (a `serialize(Archive&)` function) drives both
// directions, so writing and reading cannot drift apart. The blob is
//   magic "GRNLSTAT" | format version u32 | kind u32 | payload size u64 | FNV-1a 64 of payload | payload
// with raw little-endian values (bit-exact doubles, so a restored run continues bit-identically)
// and the hash of engine/hash.hpp.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/simulation.hpp"

namespace granular::engine::checkpoint {

inline constexpr std::uint32_t kFormatVersion = 9;  // 2: mean velocity profile and non-rattler fractions in the state; 3: skin displacement bound, non-stored work; 4: bulk Maxwell counts; 5: the transient's steady-state series, max_transient_strain, measuring start; 6: stopping_statistics; 7: the transient's overlap-bound crossings; 8: the rate hold's work, I and V in the series; 9: the whole record, its ledger and the steady start in place of the transient's series
enum class Kind : std::uint32_t { full_state = 1, prepared_packing = 2 };

// Numbers and enums are copied as raw bytes; structs go through their serialize_value (found by
// argument-dependent lookup), field by field, so padding never enters the blob.
template <class T>
inline constexpr bool kRaw = std::is_arithmetic_v<T> || std::is_enum_v<T>;

class Writer {
 public:
  template <class T>
  void operator()(const T& value) {
    if constexpr (kRaw<T>) {
      const auto* p = reinterpret_cast<const std::byte*>(&value);
      bytes_.insert(bytes_.end(), p, p + sizeof(T));
    } else {
      serialize_value(*this, const_cast<T&>(value));
    }
  }
  template <class T>
  void operator()(const std::vector<T>& values) {
    (*this)(static_cast<std::uint64_t>(values.size()));
    if constexpr (kRaw<T> && !std::is_same_v<T, bool>) {
      const auto* p = reinterpret_cast<const std::byte*>(values.data());
      bytes_.insert(bytes_.end(), p, p + sizeof(T) * values.size());
    } else {
      for (const auto& v : values) (*this)(v);
    }
  }
  void operator()(const std::string& text) {
    (*this)(static_cast<std::uint64_t>(text.size()));
    const auto* p = reinterpret_cast<const std::byte*>(text.data());
    bytes_.insert(bytes_.end(), p, p + text.size());
  }
  static constexpr bool reading = false;

  // The framed blob: header + payload.
  std::vector<std::byte> finish(Kind kind) const;

 private:
  std::vector<std::byte> bytes_;
};

class Reader {
 public:
  // Checks magic, version, kind, size and checksum; throws CheckpointError naming the defect.
  Reader(std::span<const std::byte> blob, Kind kind);

  template <class T>
  void operator()(T& value) {
    if constexpr (kRaw<T>) {
      take(&value, sizeof(T));
    } else {
      serialize_value(*this, value);
    }
  }
  template <class T>
  void operator()(std::vector<T>& values) {
    std::uint64_t size = 0;
    (*this)(size);
    if (size > remaining()) throw CheckpointError("checkpoint: vector length beyond the blob");
    values.resize(size);
    if constexpr (kRaw<T> && !std::is_same_v<T, bool>) {
      take(values.data(), sizeof(T) * size);
    } else {
      for (auto& v : values) (*this)(v);
    }
  }
  void operator()(std::string& text) {
    std::uint64_t size = 0;
    (*this)(size);
    if (size > remaining()) throw CheckpointError("checkpoint: string length beyond the blob");
    text.resize(size);
    take(text.data(), size);
  }
  static constexpr bool reading = true;

  // Throws unless every payload byte was read.
  void expect_end() const;

 private:
  std::size_t remaining() const { return payload_.size() - position_; }
  void take(void* out, std::size_t size) {
    if (size > remaining()) throw CheckpointError("checkpoint: truncated payload");
    if (size) std::memcpy(out, payload_.data() + position_, size);
    position_ += size;
  }
  std::span<const std::byte> payload_;
  std::size_t position_ = 0;
};

}  // namespace granular::engine::checkpoint
