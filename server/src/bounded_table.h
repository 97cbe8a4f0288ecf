// Per-client state keyed by a string the network chose (a client id): at
// most `capacity` entries; a new key when full evicts the entry seen least
// recently, so a flood of new keys costs a bounded amount of memory and
// pushes out only entries quieter than itself.
//
// Contract: not thread-safe (its owner locks). Keys are copied; find_or_add
// may evict, which invalidates references returned earlier.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <map>

namespace lungstream::server {

template <typename Value>
class BoundedTable {
 public:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    Value value;
    Clock::time_point last_seen;
  };

  explicit BoundedTable(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

  // The entry of key, created from make() if absent; marks it seen at now.
  template <typename Make>
  Entry& find_or_add(std::string_view key, Clock::time_point now, Make make) {
    auto it = entries_.find(key);
    if (it == entries_.end()) {
      if (entries_.size() >= capacity_) evict_oldest();
      it = entries_.emplace(std::string(key), Entry{make(), now}).first;
    }
    it->second.last_seen = now;
    return it->second;
  }

  const std::map<std::string, Entry, std::less<>>& entries() const { return entries_; }
  std::size_t size() const { return entries_.size(); }
  std::uint64_t evicted() const { return evicted_; }

 private:
  void evict_oldest() {
    auto oldest = entries_.begin();
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->second.last_seen < oldest->second.last_seen) oldest = it;
    entries_.erase(oldest);
    ++evicted_;
  }

  std::size_t capacity_;
  std::map<std::string, Entry, std::less<>> entries_;
  std::uint64_t evicted_ = 0;
};

}  // namespace lungstream::server
