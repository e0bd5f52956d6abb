#pragma once
// Byte archives for checkpoints: one field list drives both directions, so writing and reading
// cannot drift apart. The blob is
//   magic "GRNLSTAT" | format version u32 | kind u32 | payload size u64 | FNV-1a 64 of payload | payload
// with raw little-endian values (bit-exact doubles, so a restored run continues bit-identically)
// and the hash of engine/hash.hpp.
//
// Format 10 is keyed: the payload is a list of entries, name (string) | value (u64 size + bytes),
// each value encoded positionally by Writer (a struct through its serialize_value). KeyedWriter
// writes it, KeyedReader reads it:
// - an entry the reader asks for and the blob lacks (a field added after the blob was written)
//   keeps the default the reading code gave it: a run parameter its RunParameters default, a
//   state field its member initializer, a record column NaN over the record's length (see
//   engine/run/state_fields.hpp), which its finite-only reducer leaves out;
// - an entry the reader does not ask for (a field it does not know: written by a newer engine,
//   or a misspelling) is an error, CheckpointError naming it: a field is never dropped unseen;
// - a value that does not decode to its field's size is an error naming the field.
// Format 9 (positional, the field list of engine/run/state_fields.hpp's read_format9) is still
// read, so that the end states stored before format 10 extend and warm start.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/simulation.hpp"

namespace granular::engine::checkpoint {

// 2: mean velocity profile and non-rattler fractions in the state; 3: skin displacement bound,
// non-stored work; 4: bulk Maxwell counts; 5: the transient's steady-state series,
// max_transient_strain, measuring start; 6: stopping_statistics; 7: the transient's overlap-bound
// crossings; 8: the rate hold's work, I and V in the series; 9: the whole record, its ledger and
// the steady start in place of the transient's series; 10: keyed entries (name -> value) in
// place of positions, so that adding a field needs no new format.
inline constexpr std::uint32_t kFormatVersion = 10;
inline constexpr std::uint32_t kPositionalFormatVersion = 9;  // the last positional format, still read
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
  // The payload alone (an entry of a keyed archive).
  const std::vector<std::byte>& bytes() const { return bytes_; }

 private:
  void put(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::byte*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  std::vector<std::byte> bytes_;
};

class Reader {
 public:
  // Checks magic, version (9 or 10), kind, size and checksum; throws CheckpointError naming the
  // defect.
  Reader(std::span<const std::byte> blob, Kind kind);
  // Reads a bare payload (a keyed archive's entry).
  explicit Reader(std::span<const std::byte> payload) : payload_(payload) {}

  std::uint32_t version() const { return version_; }
  std::size_t remaining() const { return payload_.size() - position_; }
  bool at_end() const { return remaining() == 0; }
  // The next `size` bytes as they are.
  std::span<const std::byte> take_bytes(std::size_t size) {
    if (size > remaining()) throw CheckpointError("checkpoint: truncated payload");
    const std::span<const std::byte> bytes = payload_.subspan(position_, size);
    position_ += size;
    return bytes;
  }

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
  void take(void* out, std::size_t size) {
    if (size > remaining()) throw CheckpointError("checkpoint: truncated payload");
    if (size) std::memcpy(out, payload_.data() + position_, size);
    position_ += size;
  }
  std::span<const std::byte> payload_;
  std::size_t position_ = 0;
  std::uint32_t version_ = kFormatVersion;
};

// Format 10's writer: every field under its name.
class KeyedWriter {
 public:
  // Returns true (the field is written), as KeyedReader returns whether it was there.
  template <class T>
  bool operator()(std::string_view name, T&& value) {
    Writer entry;
    entry(std::forward<T>(value));
    body_(std::string(name));
    body_(entry.bytes());
    return true;
  }
  static constexpr bool reading = false;
  std::vector<std::byte> finish(Kind kind) const { return body_.finish(kind); }

 private:
  Writer body_;
};

// Format 10's reader (the rules in the comment at the top). operator() says whether the blob held
// the field; expect_every_entry_read names the first entry nothing asked for.
class KeyedReader {
 public:
  // The entries of a format-10 blob whose header `body` has checked.
  explicit KeyedReader(Reader& body);

  template <class T>
  bool operator()(std::string_view name, T& value) {
    Entry* entry = find(name);
    if (entry == nullptr) return false;
    entry->read = true;
    try {
      Reader decoder(entry->bytes);
      decoder(value);
      decoder.expect_end();
    } catch (const CheckpointError& error) {
      throw CheckpointError("checkpoint field '" + entry->name + "': " + error.what());
    }
    return true;
  }
  static constexpr bool reading = true;
  void expect_every_entry_read() const;

 private:
  struct Entry {
    std::string name;
    std::span<const std::byte> bytes;
    bool read = false;
  };
  Entry* find(std::string_view name);
  std::vector<Entry> entries_;
};

}  // namespace granular::engine::checkpoint
