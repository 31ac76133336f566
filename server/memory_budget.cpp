#include "server/memory_budget.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "server/tenant_quotas.h"

namespace modalfold::server {
namespace {

/// How often a waiting reservation polls give_up() (client cancel, deadline).
constexpr std::chrono::milliseconds kGiveUpPollInterval{50};
/// The default budget leaves this fraction of the memory to the rest of the process...
constexpr double kMarginFraction = 0.15;
/// ...and at least this much (sessions, gRPC's buffers and threads, the allocator's slack).
constexpr std::int64_t kMinMargin = std::int64_t{256} << 20;
/// Without any known limit (no cgroup, no sysconf): a budget a small machine can hold.
constexpr std::int64_t kFallbackMemory = std::int64_t{2} << 30;
/// cgroup v1 reports "no limit" as a number near 2^63 rounded to pages; anything above
/// this is no limit.
constexpr std::int64_t kUnlimited = std::int64_t{1} << 60;

std::optional<std::int64_t> read_limit(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string text;
  if (!(in >> text) || text == "max") return std::nullopt;
  try {
    const long long value = std::stoll(text);
    if (value <= 0 || value >= kUnlimited) return std::nullopt;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

MemoryReservation::~MemoryReservation() { budget_.release(bytes_, tenant_, 1); }

MemoryGrowth::~MemoryGrowth() {
  if (held_ > 0) {
    budget_.release(held_, budget_.shared(claim_.tenant) ? claim_.tenant : std::string(), 0);
  }
}

Status MemoryGrowth::grow_to(std::int64_t bytes) { return budget_.try_grow(*this, bytes); }

std::int64_t MemoryGrowth::bytes() const {
  std::lock_guard lock(budget_.mutex_);
  return held_;
}

StatusOr<MemoryReservationPtr> MemoryBudget::reserve(
    std::int64_t bytes, const MemoryClaim& claim, std::chrono::steady_clock::time_point wait_until,
    const std::function<bool()>& give_up) {
  auto parts = reserve_parts({bytes}, claim, wait_until, give_up);
  if (!parts.ok()) return parts.status();
  return parts->front();
}

StatusOr<std::vector<MemoryReservationPtr>> MemoryBudget::reserve_parts(
    const std::vector<std::int64_t>& parts, const MemoryClaim& claim,
    std::chrono::steady_clock::time_point wait_until, const std::function<bool()>& give_up) {
  std::int64_t bytes = 0;
  for (const std::int64_t part : parts) bytes += std::max<std::int64_t>(part, 0);
  MODALFOLD_RETURN_IF_ERROR(fits(bytes, claim));
  const bool counted = shared(claim.tenant);
  std::unique_lock lock(mutex_);
  if (Status waited = wait_for_room(lock, bytes, claim, wait_until, give_up); !waited.ok())
    return waited;
  add(bytes, claim);
  std::vector<MemoryReservationPtr> reservations;
  for (const std::int64_t part : parts) {
    ++count_;
    reservations.push_back(std::make_shared<const MemoryReservation>(
        *this, std::max<std::int64_t>(part, 0), counted ? claim.tenant : std::string()));
  }
  return reservations;
}

Status MemoryBudget::wait_for_room(std::unique_lock<std::mutex>& lock, std::int64_t bytes,
                                   const MemoryClaim& claim,
                                   std::chrono::steady_clock::time_point wait_until,
                                   const std::function<bool()>& give_up) {
  if (has_room(bytes, claim)) return {};
  ++waiting_;
  Status outcome;
  while (!has_room(bytes, claim)) {
    if (give_up && give_up()) {
      outcome = cancelled(fmt::format("{}: cancelled while waiting for memory", claim.what));
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= wait_until) {
      outcome = Status(StatusCode::kResourceExhausted,
                       fmt::format("{} needs an estimated {} of memory and {}; retry later",
                                   claim.what, format_bytes(bytes), held_against(bytes, claim)));
      break;
    }
    released_.wait_for(
        lock, std::min<std::chrono::steady_clock::duration>(kGiveUpPollInterval, wait_until - now));
  }
  --waiting_;
  return outcome;
}

Status MemoryBudget::try_grow(MemoryGrowth& growth, std::int64_t bytes) {
  const MemoryClaim& claim = growth.claim_;
  std::lock_guard lock(mutex_);
  const std::int64_t more = bytes - growth.held_;
  if (more <= 0) return {};
  if (!has_room(more, claim)) {
    return {StatusCode::kResourceExhausted,
            fmt::format("{}'s memory reservation could not grow by {} ({} grown so far): {}",
                        claim.what, format_bytes(more), format_bytes(growth.held_),
                        held_against(more, claim))};
  }
  add(more, claim);
  growth.held_ = bytes;
  return {};
}

bool MemoryBudget::has_room(std::int64_t bytes, const MemoryClaim& claim) const {
  const bool over_share =
      shared(claim.tenant) && held_by(claim.tenant) + bytes > share_of(claim.tenant);
  return reserved_ + bytes <= total_ && !over_share;
}

void MemoryBudget::add(std::int64_t bytes, const MemoryClaim& claim) {
  reserved_ += bytes;
  peak_reserved_ = std::max(peak_reserved_, reserved_);
  if (shared(claim.tenant)) reserved_by_tenant_[claim.tenant] += bytes;
}

std::string MemoryBudget::held_against(std::int64_t bytes, const MemoryClaim& claim) const {
  if (shared(claim.tenant) && held_by(claim.tenant) + bytes > share_of(claim.tenant)) {
    return fmt::format(
        "tenant {}'s computations in flight hold {} of its share of {} ({}) of the server's {}",
        claim.tenant, format_bytes(held_by(claim.tenant)), format_bytes(share_of(claim.tenant)),
        share_source(claim.tenant), format_bytes(total_));
  }
  return fmt::format("the computations in flight hold {} of the server's {} (--max-memory)",
                     format_bytes(reserved_), format_bytes(total_));
}

std::int64_t MemoryBudget::held_by(const std::string& tenant) const {
  const auto it = reserved_by_tenant_.find(tenant);
  return it == reserved_by_tenant_.end() ? std::int64_t{0} : it->second;
}

Status MemoryBudget::fits(std::int64_t bytes, const MemoryClaim& claim) const {
  if (bytes > total_) {
    return {StatusCode::kResourceExhausted,
            fmt::format("{} needs an estimated {} of memory; the server's budget is {} "
                        "(--max-memory): make the request smaller (fewer modes, threads, kept "
                        "positions, Krylov vectors or vertices)",
                        claim.what, format_bytes(bytes), format_bytes(total_))};
  }
  if (shared(claim.tenant) && bytes > share_of(claim.tenant)) {
    return {StatusCode::kResourceExhausted,
            fmt::format("{} needs an estimated {} of memory; tenant {}'s share is {} ({}) of the "
                        "server's budget of {}: make the request smaller (fewer modes, threads, "
                        "kept positions, Krylov vectors or vertices)",
                        claim.what, format_bytes(bytes), claim.tenant,
                        format_bytes(share_of(claim.tenant)), share_source(claim.tenant),
                        format_bytes(total_))};
  }
  return {};
}

std::int64_t MemoryBudget::share_of(const std::string& tenant) const {
  const std::int64_t share = quota_of(own_shares_, tenant, tenant_share_);
  return share > 0 ? std::min(share, total_) : total_;
}

const char* MemoryBudget::share_source(const std::string& tenant) const {
  return own_shares_.contains(tenant) ? "its memory-share in --auth-tokens"
                                      : "--tenant-memory-share";
}

void MemoryBudget::release(std::int64_t bytes, const std::string& tenant, int reservations) {
  {
    std::lock_guard lock(mutex_);
    reserved_ -= bytes;
    count_ -= reservations;
    if (!tenant.empty()) {
      const auto it = reserved_by_tenant_.find(tenant);
      if (it != reserved_by_tenant_.end() && (it->second -= bytes) <= 0)
        reserved_by_tenant_.erase(it);
    }
  }
  released_.notify_all();
}

std::int64_t MemoryBudget::reserved() const {
  std::lock_guard lock(mutex_);
  return reserved_;
}

std::int64_t MemoryBudget::peak_reserved() const {
  std::lock_guard lock(mutex_);
  return peak_reserved_;
}

std::int64_t MemoryBudget::reserved_by(const std::string& tenant) const {
  std::lock_guard lock(mutex_);
  return held_by(tenant);
}

int MemoryBudget::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

int MemoryBudget::reservations() const {
  std::lock_guard lock(mutex_);
  return count_;
}

std::optional<std::int64_t> cgroup_memory_limit(const std::filesystem::path& cgroup_root) {
  if (auto v2 = read_limit(cgroup_root / "memory.max")) return v2;
  return read_limit(cgroup_root / "memory" / "memory.limit_in_bytes");
}

std::optional<std::int64_t> physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page_size <= 0) return std::nullopt;
  return std::int64_t{pages} * page_size;
}

std::optional<std::int64_t> address_space_limit() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY ||
      limit.rlim_cur >= static_cast<rlim_t>(kUnlimited)) {
    return std::nullopt;
  }
  return static_cast<std::int64_t>(limit.rlim_cur);
}

std::int64_t default_memory_budget(std::optional<std::int64_t> physical,
                                   std::optional<std::int64_t> cgroup,
                                   std::optional<std::int64_t> address_space) {
  std::int64_t memory = physical.value_or(kFallbackMemory);
  for (const auto& limit : {cgroup, address_space}) {
    if (limit && *limit > 0) memory = std::min(memory, *limit);
  }
  const auto margin = std::max(
      kMinMargin, static_cast<std::int64_t>(kMarginFraction * static_cast<double>(memory)));
  return std::max(memory - margin, memory / 2);
}

std::int64_t default_memory_budget() {
  return default_memory_budget(physical_memory(), cgroup_memory_limit(), address_space_limit());
}

}  // namespace modalfold::server
