#pragma once
/// The hand-off between a computation on a worker (producer) and the RPC handler thread
/// that writes its events to the stream (consumer). Bounded: a full queue blocks the
/// producer (back-pressure from a slow client), except for droppable events (progress),
/// which never block: they are coalesced, the newest replacing a droppable one still
/// waiting at the back, so a slow reader sees the latest state. (A reader that stalls is
/// cancelled by the StreamWatchdog, which abandons the queue and so frees the producer.)
/// Either side can leave: the producer finish()es with a status; the consumer abandon()s
/// (client gone), which wakes a blocked producer.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>

#include "core/common/status.h"

namespace modalfold::server {

template <class Event>
class EventQueue {
 public:
  explicit EventQueue(std::size_t capacity) : capacity_(capacity) {}

  // ---- producer ----

  /// False if the task should not run because the consumer already left; marks it started.
  bool mark_started() {
    std::lock_guard lock(mutex_);
    if (abandoned_) return false;
    started_ = true;
    return true;
  }
  /// Queues an event. Blocks while full (droppable events are dropped instead). Returns
  /// false once the consumer has left: the producer should stop.
  bool push(Event event, bool droppable = false) {
    std::unique_lock lock(mutex_);
    if (abandoned_) return false;
    if (droppable) {
      // At most one droppable event beyond the capacity, so progress never blocks.
      if (!queue_.empty() && queue_.back().droppable) {
        queue_.back().event = std::move(event);
      } else {
        queue_.push_back({std::move(event), true});
      }
      ready_.notify_one();
      return true;
    }
    space_.wait(lock, [&] { return abandoned_ || queue_.size() < capacity_; });
    if (abandoned_) return false;
    queue_.push_back({std::move(event), false});
    ready_.notify_one();
    return true;
  }
  /// No more events; `status` says how the computation ended.
  void finish(Status status) {
    std::lock_guard lock(mutex_);
    finished_ = true;
    status_ = std::move(status);
    ready_.notify_all();
  }

  // ---- consumer ----

  enum class Next { kEvent, kFinished, kTimeout };
  /// The next event (kEvent), the end once every event was taken (kFinished), or kTimeout.
  Next next(Event& out, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    ready_.wait_for(lock, timeout, [&] { return finished_ || !queue_.empty(); });
    if (!queue_.empty()) {
      out = std::move(queue_.front().event);
      queue_.pop_front();
      space_.notify_one();
      return Next::kEvent;
    }
    return finished_ ? Next::kFinished : Next::kTimeout;
  }
  /// The consumer leaves; returns whether the producer had started (then wait_finished()).
  bool abandon() {
    std::lock_guard lock(mutex_);
    abandoned_ = true;
    queue_.clear();
    space_.notify_all();
    return started_;
  }
  void wait_finished() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return finished_; });
  }
  Status status() const {
    std::lock_guard lock(mutex_);
    return status_;
  }

 private:
  struct Entry {
    Event event;
    bool droppable = false;
  };
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;  ///< consumer waits: an event or the end
  std::condition_variable space_;  ///< producer waits: room in the queue or the consumer gone
  std::deque<Entry> queue_;
  bool started_ = false;
  bool finished_ = false;
  bool abandoned_ = false;
  Status status_;
};

}  // namespace modalfold::server
