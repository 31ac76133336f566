#pragma once
/// The server's memory budget (--max-memory) and the reservations of the computations in
/// flight against it. A computation reserves its estimate (admission.h) before anything is
/// allocated and holds the reservation for its whole life; the last holder's release (the
/// task finishing, failing, being cancelled or never starting) gives the bytes back and wakes
/// the requests waiting for room. A request larger than the whole budget is refused at once.
/// A running computation that outgrows its estimate grows its reservation (MemoryGrowth).
/// Per tenant (--tenant-memory-share, or a tenant's own memory-share in --auth-tokens): the
/// reservations of one tenant together stay within its share of the budget; a request over what its
/// tenant has left waits as for the budget (another tenant's request is granted meanwhile), and one
/// over the whole share is refused.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/common/byte_size.h"
#include "core/common/status.h"

namespace modalfold::server {

class MemoryBudget;

/// Bytes held against a budget while this object lives (shared by whoever needs the
/// computation alive: the queued task, then the running one).
class MemoryReservation {
 public:
  MemoryReservation(MemoryBudget& budget, std::int64_t bytes, std::string tenant)
      : budget_(budget), bytes_(bytes), tenant_(std::move(tenant)) {}
  ~MemoryReservation();
  MemoryReservation(const MemoryReservation&) = delete;
  MemoryReservation& operator=(const MemoryReservation&) = delete;
  std::int64_t bytes() const { return bytes_; }

 private:
  MemoryBudget& budget_;
  const std::int64_t bytes_;
  const std::string tenant_;
};
using MemoryReservationPtr = std::shared_ptr<const MemoryReservation>;

/// Who asks for memory: named in the messages, and counted against its tenant's share.
struct MemoryClaim {
  std::string what;    ///< the request, e.g. "ComputeModes"
  std::string tenant;  ///< "" = no tenant's share (only the budget)
};

/// What a running computation adds to its reservation when it needs more than its estimate,
/// which only its states decide (a fold's contact, NewtonOptions::memory_grant): granted at
/// once where the budget and the tenant's share have room now, never waited for (a running
/// computation holding memory must not wait on others that may wait on it), and given back
/// when this object goes, with the computation. It only grows: what a solve once allocated
/// its containers keep (their capacity) until the solve ends.
class MemoryGrowth {
 public:
  MemoryGrowth(MemoryBudget& budget, MemoryClaim claim)
      : budget_(budget), claim_(std::move(claim)) {}
  ~MemoryGrowth();
  MemoryGrowth(const MemoryGrowth&) = delete;
  MemoryGrowth& operator=(const MemoryGrowth&) = delete;

  /// Holds at least `bytes` beyond the reservation: OK, or RESOURCE_EXHAUSTED naming what the
  /// budget (or the tenant's share) holds, this holding what it held.
  Status grow_to(std::int64_t bytes);
  std::int64_t bytes() const;

 private:
  friend class MemoryBudget;
  MemoryBudget& budget_;
  const MemoryClaim claim_;
  std::int64_t held_ = 0;  ///< guarded by the budget's mutex
};

class MemoryBudget {
 public:
  /// `tenant_share_bytes`: what one tenant's reservations may hold together; 0 = the budget.
  /// `own_shares`: the tenants whose share is their own (> 0), in place of that one.
  explicit MemoryBudget(std::int64_t total_bytes, std::int64_t tenant_share_bytes = 0,
                        std::map<std::string, std::int64_t> own_shares = {})
      : total_(total_bytes),
        tenant_share_(tenant_share_bytes),
        own_shares_(std::move(own_shares)) {}
  MemoryBudget(const MemoryBudget&) = delete;
  MemoryBudget& operator=(const MemoryBudget&) = delete;

  /// Reserves `bytes`, waiting while the computations in flight (or the tenant's own) leave
  /// too little room. RESOURCE_EXHAUSTED at once when `bytes` exceeds the whole budget or
  /// the tenant's share, or when no room was made by `wait_until`; CANCELLED as soon as
  /// `give_up()` holds (polled while waiting).
  StatusOr<MemoryReservationPtr> reserve(std::int64_t bytes, const MemoryClaim& claim,
                                         std::chrono::steady_clock::time_point wait_until,
                                         const std::function<bool()>& give_up = {});
  /// As reserve(), for a claim of several parts granted together, each released by its
  /// own holder (a computation's and its stream buffer's).
  StatusOr<std::vector<MemoryReservationPtr>> reserve_parts(
      const std::vector<std::int64_t>& parts, const MemoryClaim& claim,
      std::chrono::steady_clock::time_point wait_until, const std::function<bool()>& give_up = {});
  /// A claim of no tenant, named `what` ("ComputeModes").
  StatusOr<MemoryReservationPtr> reserve(std::int64_t bytes, const std::string& what,
                                         std::chrono::steady_clock::time_point wait_until,
                                         const std::function<bool()>& give_up = {}) {
    return reserve(bytes, MemoryClaim{what, ""}, wait_until, give_up);
  }

  /// RESOURCE_EXHAUSTED, naming the estimate, the tenant's share and the budget, when `bytes`
  /// exceeds the whole budget or the tenant's share: such a request could never run.
  Status fits(std::int64_t bytes, const MemoryClaim& claim) const;
  Status fits(std::int64_t bytes, const std::string& what) const {
    return fits(bytes, MemoryClaim{what, ""});
  }

  std::int64_t total() const { return total_; }
  /// One tenant's share of the budget (the budget when no share is set).
  std::int64_t tenant_share() const {
    return tenant_share_ > 0 ? std::min(tenant_share_, total_) : total_;
  }
  /// `tenant`'s share: its own if it has one, else tenant_share().
  std::int64_t share_of(const std::string& tenant) const;
  std::int64_t reserved() const;
  /// The most reserved() has been (reservations and growth together).
  std::int64_t peak_reserved() const;
  std::int64_t reserved_by(const std::string& tenant) const;
  int reservations() const;
  /// Requests waiting for room (reserve()).
  int waiting() const;

 private:
  friend class MemoryReservation;
  friend class MemoryGrowth;
  /// Gives back `bytes` of `tenant`'s, held by `reservations` reservations (0: a growth).
  void release(std::int64_t bytes, const std::string& tenant, int reservations);
  /// Takes `growth`'s held bytes to `bytes` if more, without waiting (MemoryGrowth::grow_to).
  Status try_grow(MemoryGrowth& growth, std::int64_t bytes);
  // The caller holds mutex_ (`lock`):
  /// Waits while `bytes` do not fit, as reserve() says.
  Status wait_for_room(std::unique_lock<std::mutex>& lock, std::int64_t bytes,
                       const MemoryClaim& claim, std::chrono::steady_clock::time_point wait_until,
                       const std::function<bool()>& give_up);
  /// What `tenant`'s reservations hold.
  std::int64_t held_by(const std::string& tenant) const;
  /// Whether `bytes` more fit the budget and the claim's tenant's share now.
  bool has_room(std::int64_t bytes, const MemoryClaim& claim) const;
  /// Counts `bytes` more as reserved by the claim.
  void add(std::int64_t bytes, const MemoryClaim& claim);
  /// What holds the memory `bytes` more would need: the tenant's share or the budget.
  std::string held_against(std::int64_t bytes, const MemoryClaim& claim) const;
  bool shared(const std::string& tenant) const {
    return !tenant.empty() && (tenant_share_ > 0 || own_shares_.contains(tenant));
  }
  /// Where `tenant`'s share is set, for messages.
  const char* share_source(const std::string& tenant) const;

  const std::int64_t total_;
  const std::int64_t tenant_share_;
  const std::map<std::string, std::int64_t> own_shares_;
  mutable std::mutex mutex_;
  std::condition_variable released_;
  std::int64_t reserved_ = 0;
  std::int64_t peak_reserved_ = 0;
  std::map<std::string, std::int64_t> reserved_by_tenant_;
  int count_ = 0;
  int waiting_ = 0;
};

/// The memory limit of the cgroup the process runs in (v2 memory.max, else v1
/// memory/memory.limit_in_bytes, under `cgroup_root`); none when unlimited or unreadable.
std::optional<std::int64_t> cgroup_memory_limit(
    const std::filesystem::path& cgroup_root = "/sys/fs/cgroup");
/// Physical memory of the machine, or none if unknown.
std::optional<std::int64_t> physical_memory();
/// The process's address-space limit (the soft RLIMIT_AS), or none when unlimited.
std::optional<std::int64_t> address_space_limit();
/// --max-memory's default from what limits the process: the smallest of physical memory (a
/// small fallback when unknown), the cgroup limit and the address-space limit, each where
/// known, less a margin for what is not a computation (sessions, gRPC buffers, the
/// allocator's slack; under RLIMIT_AS also the code, thread stacks and heap arenas mapped).
std::int64_t default_memory_budget(std::optional<std::int64_t> physical,
                                   std::optional<std::int64_t> cgroup,
                                   std::optional<std::int64_t> address_space);
/// The default for this process: physical_memory(), cgroup_memory_limit(),
/// address_space_limit().
std::int64_t default_memory_budget();

}  // namespace modalfold::server
