#pragma once
/// The server's memory budget (--max-memory) and the reservations of the computations in
/// flight against it. A computation reserves its estimate (admission.h) before anything is
/// allocated and holds the reservation for its whole life; the last holder's release (the
/// task finishing, failing, being cancelled or never starting) gives the bytes back and wakes
/// the requests waiting for room. A request larger than the whole budget is refused at once.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "core/common/status.h"

namespace modalfold::server {

class MemoryBudget;

/// Bytes held against a budget while this object lives (shared by whoever needs the
/// computation alive: the queued task, then the running one).
class MemoryReservation {
 public:
  MemoryReservation(MemoryBudget& budget, std::int64_t bytes) : budget_(budget), bytes_(bytes) {}
  ~MemoryReservation();
  MemoryReservation(const MemoryReservation&) = delete;
  MemoryReservation& operator=(const MemoryReservation&) = delete;
  std::int64_t bytes() const { return bytes_; }

 private:
  MemoryBudget& budget_;
  const std::int64_t bytes_;
};
using MemoryReservationPtr = std::shared_ptr<const MemoryReservation>;

class MemoryBudget {
 public:
  explicit MemoryBudget(std::int64_t total_bytes) : total_(total_bytes) {}
  MemoryBudget(const MemoryBudget&) = delete;
  MemoryBudget& operator=(const MemoryBudget&) = delete;

  /// Reserves `bytes`, waiting while the computations in flight leave too little room.
  /// RESOURCE_EXHAUSTED at once when `bytes` exceeds the whole budget, or when no room
  /// was made by `wait_until`; CANCELLED as soon as `give_up()` holds (polled while waiting).
  /// `what` names the request in the messages ("ComputeModes").
  StatusOr<MemoryReservationPtr> reserve(std::int64_t bytes, const std::string& what,
                                         std::chrono::steady_clock::time_point wait_until,
                                         const std::function<bool()>& give_up = {});

  /// RESOURCE_EXHAUSTED, naming the estimate and the budget, when `bytes` exceeds the whole
  /// budget: such a request could never run.
  Status fits(std::int64_t bytes, const std::string& what) const;

  std::int64_t total() const { return total_; }
  std::int64_t reserved() const;
  int reservations() const;

 private:
  friend class MemoryReservation;
  void release(std::int64_t bytes);

  const std::int64_t total_;
  mutable std::mutex mutex_;
  std::condition_variable released_;
  std::int64_t reserved_ = 0;
  int count_ = 0;
};

/// The memory limit of the cgroup the process runs in (v2 memory.max, else v1
/// memory/memory.limit_in_bytes, under `cgroup_root`); none when unlimited or unreadable.
std::optional<std::int64_t> cgroup_memory_limit(
    const std::filesystem::path& cgroup_root = "/sys/fs/cgroup");
/// Physical memory of the machine, or none if unknown.
std::optional<std::int64_t> physical_memory();
/// --max-memory's default: the smaller of the cgroup limit and physical memory, less a
/// margin for what is not a computation (sessions, gRPC buffers, the allocator's slack).
std::int64_t default_memory_budget();
/// "1.5 GiB", "320 MiB", "12 KiB", "100 B": sizes in messages and logs.
std::string format_bytes(std::int64_t bytes);

}  // namespace modalfold::server
