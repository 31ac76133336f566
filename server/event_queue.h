#pragma once
/// The hand-off between a computation on a worker (producer) and the RPC handler thread
/// that writes its events to the stream (consumer). The producer never waits on the
/// consumer, so a slow or stalled reader never holds a worker:
///   * progress (Delivery::kLatest) is coalesced: the newest replaces a progress event still
///     waiting at the back, so a slow reader sees the latest state, never a backlog;
///   * records (Delivery::kEvery: steps, results) are all delivered, in order. The producer's
///     own bounds (steps ≤ --max-steps, a few phases) bound their number. Their bulky part
///     (a payload: a step's positions) is bounded too: at most `max_payloads` wait at once,
///     and one more sheds the payload of the oldest one waiting (PayloadShedding::shed, which
///     marks the event so its reader knows). The newest record keeps its payload, so the
///     last step's positions and the final result always arrive. Only a reader that asked
///     for every payload (PayloadShedding::wait_for_room) makes the producer wait instead.
/// (A reader that stalls altogether is cancelled by the StreamWatchdog.)
/// Either side can leave: the producer finish()es with a status; the consumer abandon()s
/// (client gone), after which push() returns false so the producer stops.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>

#include "core/common/status.h"

namespace modalfold::server {

/// How an event reaches a slow reader.
enum class Delivery {
  kLatest,  ///< coalesced: only the newest of a run of such events is kept
  kEvery,   ///< always delivered, in order (its payload may be shed, see EventQueue)
};

/// Which events carry a payload, and how to shed one (none: no event has a payload).
template <class Event>
struct PayloadShedding {
  std::function<bool(const Event&)> has;
  std::function<void(Event&)> shed;  ///< drops the payload and marks the event as shed
  /// The reader asked for every payload: a full buffer makes the producer wait for room
  /// (back-pressure, until the reader takes one or leaves) instead of shedding.
  bool wait_for_room = false;
};

template <class Event>
class EventQueue {
 public:
  explicit EventQueue(std::size_t max_payloads, PayloadShedding<Event> shedding = {})
      : max_payloads_(max_payloads), shedding_(std::move(shedding)) {}

  // ---- producer ----

  /// False if the task should not run because the consumer already left; marks it started.
  bool mark_started() {
    std::lock_guard lock(mutex_);
    if (abandoned_) return false;
    started_ = true;
    return true;
  }
  /// Queues an event; never blocks unless the reader asked for every payload. Returns false
  /// once the consumer has left: the producer should stop.
  bool push(Event event, Delivery delivery = Delivery::kEvery) {
    std::unique_lock lock(mutex_);
    if (abandoned_) return false;
    if (delivery == Delivery::kLatest && !queue_.empty() &&
        queue_.back().delivery == Delivery::kLatest) {
      queue_.back().event = std::move(event);
    } else {
      const bool payload = shedding_.has && shedding_.has(event);
      if (payload && shedding_.wait_for_room) {
        room_.wait(lock, [&] {
          return abandoned_ || payloads_ < std::max<std::size_t>(max_payloads_, 1);
        });
        if (abandoned_) return false;
      } else if (payload && payloads_ >= max_payloads_) {
        shed_oldest_payload();
      }
      queue_.push_back({std::move(event), delivery, payload});
      if (payload) ++payloads_;
    }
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
      if (queue_.front().payload) {
        --payloads_;
        room_.notify_one();
      }
      out = std::move(queue_.front().event);
      queue_.pop_front();
      return Next::kEvent;
    }
    return finished_ ? Next::kFinished : Next::kTimeout;
  }
  /// The consumer leaves; returns whether the producer had started (then wait_finished()).
  bool abandon() {
    std::lock_guard lock(mutex_);
    abandoned_ = true;
    queue_.clear();
    payloads_ = 0;
    room_.notify_all();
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
  /// How many payloads were shed so far (a slow reader's loss, for the log).
  std::size_t shed_count() const {
    std::lock_guard lock(mutex_);
    return shed_count_;
  }

 private:
  struct Entry {
    Event event;
    Delivery delivery = Delivery::kEvery;
    bool payload = false;
  };
  void shed_oldest_payload() {
    for (Entry& entry : queue_) {
      if (!entry.payload) continue;
      shedding_.shed(entry.event);
      entry.payload = false;
      --payloads_;
      ++shed_count_;
      return;
    }
  }

  const std::size_t max_payloads_;
  const PayloadShedding<Event> shedding_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;  ///< consumer waits: an event or the end
  std::condition_variable room_;   ///< a producer waiting for payload room (wait_for_room)
  std::deque<Entry> queue_;
  std::size_t payloads_ = 0;  ///< entries in queue_ holding a payload
  std::size_t shed_count_ = 0;
  bool started_ = false;
  bool finished_ = false;
  bool abandoned_ = false;
  Status status_;
};

}  // namespace modalfold::server
