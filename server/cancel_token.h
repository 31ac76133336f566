#pragma once
/// A cancellation flag shared between whoever may cancel (an RPC handler seeing its client
/// go away, CancelJob, shutdown) and the computation polling it from core's callbacks, with
/// an optional time limit (--max-job-seconds): past it the token reads cancelled too, and
/// deadline_passed() tells the two apart so the computation ends DEADLINE_EXCEEDED.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

namespace modalfold::server {

class CancelToken {
 public:
  void cancel() { cancelled_.store(true, std::memory_order_release); }
  bool cancelled() const { return cancelled_.load(std::memory_order_acquire) || deadline_passed(); }
  /// From now on, cancelled() also holds once `limit` has passed (0 = no limit).
  void set_time_limit(std::chrono::milliseconds limit) {
    if (limit.count() <= 0) return;
    deadline_ns_.store(
        now_ns() + std::chrono::duration_cast<std::chrono::nanoseconds>(limit).count(),
        std::memory_order_release);
  }
  bool deadline_passed() const {
    const std::int64_t deadline = deadline_ns_.load(std::memory_order_acquire);
    return deadline != kNoDeadline && now_ns() >= deadline;
  }

 private:
  static constexpr std::int64_t kNoDeadline = 0;
  static std::int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  std::atomic<bool> cancelled_{false};
  std::atomic<std::int64_t> deadline_ns_{kNoDeadline};
};

using CancelTokenPtr = std::shared_ptr<CancelToken>;

inline CancelTokenPtr make_cancel_token() { return std::make_shared<CancelToken>(); }

}  // namespace modalfold::server
