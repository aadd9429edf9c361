#pragma once
// A small thread-safe least-recently-used map bounded twice: by a number of entries and by
// the bytes its values hold (as `size_of` measures them), so a cache of answers whose size
// varies a thousandfold (a predict reply without states is a few KB, one with every state
// several MB) holds a declared amount of memory, not a declared number of answers. Values
// are shared pointers: a reader keeps its entry alive after it has been evicted.
#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

namespace prime::web {

template <typename Value>
class LruCache {
 public:
  using SizeOf = std::size_t (*)(const Value&);

  LruCache(std::size_t max_entries, std::size_t max_bytes, SizeOf size_of)
      : max_entries_(max_entries), max_bytes_(max_bytes), size_of_(size_of) {}

  std::shared_ptr<const Value> find(const std::string& key) {
    std::lock_guard lock(mutex_);
    const auto it = entries_.find(key);
    if (it == entries_.end()) return nullptr;
    order_.splice(order_.begin(), order_, it->second.position);
    return it->second.value;
  }

  // A value larger than the whole byte budget is not kept (it would evict everything and
  // then itself); an existing entry of that key is dropped, since it is stale.
  void insert(const std::string& key, std::shared_ptr<const Value> value) {
    const std::size_t bytes = value ? size_of_(*value) + key.size() : 0;
    std::lock_guard lock(mutex_);
    if (const auto it = entries_.find(key); it != entries_.end()) erase(it);
    if (max_entries_ == 0 || !value || bytes > max_bytes_) return;
    order_.push_front(key);
    entries_.emplace(key, Entry{std::move(value), order_.begin(), bytes});
    bytes_ += bytes;
    while (entries_.size() > max_entries_ || bytes_ > max_bytes_) erase(entries_.find(order_.back()));
  }

  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return entries_.size();
  }
  // The bytes the kept values hold, as size_of measures them (keys included).
  std::size_t bytes() const {
    std::lock_guard lock(mutex_);
    return bytes_;
  }
  std::size_t max_entries() const { return max_entries_; }
  std::size_t max_bytes() const { return max_bytes_; }

 private:
  struct Entry {
    std::shared_ptr<const Value> value;
    std::list<std::string>::iterator position;
    std::size_t bytes;
  };
  using Entries = std::unordered_map<std::string, Entry>;

  void erase(typename Entries::iterator it) {
    bytes_ -= it->second.bytes;
    order_.erase(it->second.position);
    entries_.erase(it);
  }

  std::size_t max_entries_;
  std::size_t max_bytes_;
  SizeOf size_of_;
  mutable std::mutex mutex_;
  std::list<std::string> order_;  // most recent first
  Entries entries_;
  std::size_t bytes_ = 0;
};

}  // namespace prime::web
