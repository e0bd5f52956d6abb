#include "engine/checkpoint/archive.hpp"

#include <string>

#include "engine/hash.hpp"

namespace granular::engine::checkpoint {
namespace {
constexpr std::array<char, 8> kMagic{'G', 'R', 'N', 'L', 'S', 'T', 'A', 'T'};
constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8 + 8;

template <class T>
void append(std::vector<std::byte>& out, const T& value) {
  const auto* p = reinterpret_cast<const std::byte*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}
template <class T>
T read_at(std::span<const std::byte> blob, std::size_t offset) {
  T value;
  std::memcpy(&value, blob.data() + offset, sizeof(T));
  return value;
}
}  // namespace

std::vector<std::byte> Writer::finish(Kind kind) const {
  std::vector<std::byte> out;
  out.reserve(kHeaderSize + bytes_.size());
  for (char c : kMagic) out.push_back(static_cast<std::byte>(c));
  append(out, kFormatVersion);
  append(out, static_cast<std::uint32_t>(kind));
  append(out, static_cast<std::uint64_t>(bytes_.size()));
  append(out, fnv1a(bytes_));
  out.insert(out.end(), bytes_.begin(), bytes_.end());
  return out;
}

Reader::Reader(std::span<const std::byte> blob, Kind kind) {
  if (blob.size() < kHeaderSize) throw CheckpointError("checkpoint: too short to hold a header");
  for (std::size_t k = 0; k < kMagic.size(); ++k)
    if (blob[k] != static_cast<std::byte>(kMagic[k])) throw CheckpointError("checkpoint: not a granular state blob");
  const auto version = read_at<std::uint32_t>(blob, 8);
  if (version != kFormatVersion && version != kPositionalFormatVersion)
    throw CheckpointError("checkpoint: format version " + std::to_string(version) + ", this build reads " +
                          std::to_string(kPositionalFormatVersion) + " and " + std::to_string(kFormatVersion));
  version_ = version;
  const auto stored_kind = read_at<std::uint32_t>(blob, 12);
  if (stored_kind != static_cast<std::uint32_t>(kind))
    throw CheckpointError(kind == Kind::full_state ? "checkpoint: this is a prepared packing, not a checkpoint"
                                                   : "checkpoint: this is a checkpoint, not a prepared packing");
  const auto size = read_at<std::uint64_t>(blob, 16);
  if (size != blob.size() - kHeaderSize) throw CheckpointError("checkpoint: payload size does not match the blob");
  payload_ = blob.subspan(kHeaderSize);
  if (read_at<std::uint64_t>(blob, 24) != fnv1a(payload_)) throw CheckpointError("checkpoint: checksum mismatch (corrupted)");
}

void Reader::expect_end() const {
  if (remaining() != 0) throw CheckpointError("checkpoint: trailing bytes after the state");
}

KeyedReader::KeyedReader(Reader& body) {
  if (body.version() != kFormatVersion)
    throw CheckpointError("checkpoint: format version " + std::to_string(body.version()) + " is not keyed");
  while (!body.at_end()) {
    Entry entry;
    body(entry.name);
    std::uint64_t size = 0;
    body(size);
    entry.bytes = body.take_bytes(size);
    if (find(entry.name) != nullptr) throw CheckpointError("checkpoint: field '" + entry.name + "' twice");
    entries_.push_back(std::move(entry));
  }
}

KeyedReader::Entry* KeyedReader::find(std::string_view name) {
  for (Entry& entry : entries_)
    if (entry.name == name) return &entry;
  return nullptr;
}

void KeyedReader::expect_every_entry_read() const {
  for (const Entry& entry : entries_)
    if (!entry.read)
      throw CheckpointError("checkpoint: unknown field '" + entry.name + "' (written by a newer engine?)");
}

}  // namespace granular::engine::checkpoint
