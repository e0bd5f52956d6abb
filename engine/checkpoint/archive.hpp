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
template <class T>
inline constexpr bool kVector = false;
template <class T>
inline constexpr bool kVector<std::vector<T>> = true;

class Writer {
 public:
  // Numbers, enums, strings and vectors of them may be const. A struct is written by the same
  // serialize_value the Reader fills it with, which takes it by non-const reference: a const
  // struct does not compile here (copy it first) rather than being cast.
  template <class T>
  void operator()(T&& value) {
    using Value = std::remove_cvref_t<T>;
    if constexpr (kRaw<Value>) {
      put(&value, sizeof(Value));
    } else if constexpr (std::is_same_v<Value, std::string>) {
      (*this)(static_cast<std::uint64_t>(value.size()));
      put(value.data(), value.size());
    } else if constexpr (kVector<Value>) {
      using Element = typename Value::value_type;
      (*this)(static_cast<std::uint64_t>(value.size()));
      if constexpr (std::is_same_v<Element, bool>) {
        for (const bool v : value) (*this)(v);
      } else if constexpr (kRaw<Element>) {
        put(value.data(), sizeof(Element) * value.size());
      } else {
        for (auto& v : value) (*this)(v);
      }
    } else {
      static_assert(!std::is_const_v<std::remove_reference_t<T>>,
                    "serialize_value takes the struct by non-const reference: write a copy of a const one");
      serialize_value(*this, value);
    }
  }
  static constexpr bool reading = false;

  // The framed blob: header + payload.
  std::vector<std::byte> finish(Kind kind) const;

 private:
  void put(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::byte*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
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
