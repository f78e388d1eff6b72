// A queue bounded in bytes, not in items: a producer thread pushes what it has sized, a consumer
// thread takes it; an item that would take the queue over its budget is dropped (and counted),
// so a flood of large messages costs at most the budget in memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <utility>

namespace e2dc {

template <class T>
class ByteBoundedQueue {
 public:
  explicit ByteBoundedQueue(size_t maxBytes) : max_(maxBytes) {}

  // False (the item dropped) when it would take the queue past its budget.
  bool push(T item, size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (bytes > max_ - bytes_) {
      ++dropped_;
      return false;
    }
    bytes_ += bytes;
    items_.emplace_back(std::move(item), bytes);
    return true;
  }

  // The oldest item, if any.
  bool pop(T* out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (items_.empty()) return false;
    *out = std::move(items_.front().first);
    bytes_ -= items_.front().second;
    items_.pop_front();
    return true;
  }

  size_t bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bytes_;
  }
  uint64_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  mutable std::mutex mutex_;
  std::deque<std::pair<T, size_t>> items_;
  size_t max_, bytes_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace e2dc
