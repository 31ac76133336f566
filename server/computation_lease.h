#pragma once
/// One computation at a time on a session, as a lease rather than a mutex: it is taken where
/// the caller waits (the RPC thread of a stream, so a waiting call holds no worker), the
/// wait gives up when the caller cancels or its deadline passes, and the lease is handed to
/// the worker task and released from there (by the last holder) on every exit path.
/// It is also Lockable (lock, try_lock, unlock), for code that holds it in one scope.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>

#include "core/common/status.h"

namespace modalfold::server {

class ComputationLease {
 public:
  /// Held while this lives.
  class Held {
   public:
    explicit Held(ComputationLease& lease) : lease_(lease) {}
    ~Held() { lease_.release(); }
    Held(const Held&) = delete;
    Held& operator=(const Held&) = delete;

   private:
    ComputationLease& lease_;
  };
  using HeldPtr = std::shared_ptr<const Held>;

  /// Waits for the lease; CANCELLED as soon as `give_up()` holds (polled every 50 ms).
  StatusOr<HeldPtr> acquire(const std::function<bool()>& give_up) {
    std::unique_lock lock(mutex_);
    while (busy_) {
      if (give_up && give_up()) {
        return cancelled("cancelled while waiting for another computation on the session");
      }
      freed_.wait_for(lock, kGiveUpPollInterval);
    }
    busy_ = true;
    return std::make_shared<const Held>(*this);
  }

  void lock() {
    std::unique_lock lock(mutex_);
    freed_.wait(lock, [this] { return !busy_; });
    busy_ = true;
  }
  bool try_lock() {
    std::lock_guard lock(mutex_);
    if (busy_) return false;
    busy_ = true;
    return true;
  }
  void unlock() { release(); }

 private:
  static constexpr std::chrono::milliseconds kGiveUpPollInterval{50};
  void release() {
    {
      std::lock_guard lock(mutex_);
      busy_ = false;
    }
    freed_.notify_one();
  }

  std::mutex mutex_;
  std::condition_variable freed_;
  bool busy_ = false;
};

}  // namespace modalfold::server
