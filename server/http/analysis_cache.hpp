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
// PerRunMemo below keeps what depends on one run only, across the campaign's versions.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

namespace granular::server {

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

// One value per run, computed from an input of that run alone (its Γ̇ histogram -> its p.d.f.
// fit), kept while the input stays the same: a campaign's new state recomputes only the runs
// whose input changed, not all of them. The input is compared exactly (a run extended to a
// longer strain has a new histogram). Computations run outside the lock; two requests may
// compute the same run at once, and either result is kept (they are equal).
template <class Input, class Value>
class PerRunMemo {
 public:
  template <class Compute>
  std::shared_ptr<const Value> get(const std::string& run_id, const Input& input,
                                   Compute&& compute) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (auto it = entries_.find(run_id); it != entries_.end() && it->second.first == input)
        return it->second.second;
    }
    auto value = std::make_shared<const Value>(std::forward<Compute>(compute)());
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.insert_or_assign(run_id, std::pair{input, value});
    return value;
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::pair<Input, std::shared_ptr<const Value>>> entries_;
};

}  // namespace granular::server
