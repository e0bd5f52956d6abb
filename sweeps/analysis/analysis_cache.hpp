#pragma once
// Values computed per campaign at a version of it (a change counter such as the store's
// results_revision), kept until the campaign changes.
//
// - One computation in flight per campaign: concurrent requests for the same campaign at a
//   version not yet computed wait for that one computation instead of repeating it.
// - No global lock around a computation: other campaigns are answered (and computed) meanwhile,
//   and a request a cached entry already satisfies never waits, even while a newer version of
//   the same campaign is being computed.
// A failed computation (exception) leaves the previous entry and is retried by the next request.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

namespace granular::analysis {

template <class Value>
class VersionedCache {
 public:
  struct Entry {
    std::int64_t version = -1;  // the version the value was computed at
    std::shared_ptr<const Value> value;
  };

  // The value of `key` at `version` or newer. `compute()` returns an Entry computed from the
  // current state; its version may be newer than asked (the campaign changed meanwhile), never
  // older.
  template <class Compute>
  Entry get(std::int64_t key, std::int64_t version, Compute&& compute) {
    std::shared_ptr<Slot> slot = slot_of(key);
    if (Entry cached = slot->read(); cached.value && cached.version >= version) return cached;
    std::lock_guard<std::mutex> in_flight(slot->compute_mutex);
    // Another request may have computed it while this one waited.
    if (Entry cached = slot->read(); cached.value && cached.version >= version) return cached;
    Entry fresh = std::forward<Compute>(compute)();
    std::lock_guard<std::mutex> lock(slot->entry_mutex);
    if (!slot->entry.value || fresh.version >= slot->entry.version) slot->entry = fresh;
    return fresh;
  }

 private:
  struct Slot {
    std::mutex compute_mutex;  // held while this key's value is computed
    mutable std::mutex entry_mutex;
    Entry entry;
    Entry read() const {
      std::lock_guard<std::mutex> lock(entry_mutex);
      return entry;
    }
  };

  std::shared_ptr<Slot> slot_of(std::int64_t key) {
    std::lock_guard<std::mutex> lock(slots_mutex_);
    std::shared_ptr<Slot>& slot = slots_[key];
    if (!slot) slot = std::make_shared<Slot>();
    return slot;
  }

  std::mutex slots_mutex_;  // only for finding a slot, never held while computing
  std::map<std::int64_t, std::shared_ptr<Slot>> slots_;
};

}  // namespace granular::analysis
