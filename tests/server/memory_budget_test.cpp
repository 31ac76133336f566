#include "server/memory_budget.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <future>
#include <memory>
#include <stdexcept>
#include <thread>

#include "server/cancel_token.h"
#include "server/computation_lease.h"
#include "server/worker_pool.h"
#include "test_support.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr std::int64_t kMiB = std::int64_t{1} << 20;

TEST(MemoryBudget, ConcurrentReservationsAddUpAndRelease) {
  MemoryBudget budget(100 * kMiB);
  auto a = budget.reserve(40 * kMiB, "a", Clock::now());
  auto b = budget.reserve(50 * kMiB, "b", Clock::now());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(budget.reserved(), 90 * kMiB);
  EXPECT_EQ(budget.reservations(), 2);
  // 20 more would overcommit: not granted while a and b hold theirs.
  const auto c = budget.reserve(20 * kMiB, "c", Clock::now());
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(c.status().message().find("retry later"), std::string::npos) << c.status().message();
  a = Status(cancelled("dropped"));  // the last holder lets go
  EXPECT_EQ(budget.reserved(), 50 * kMiB);
  EXPECT_TRUE(budget.reserve(20 * kMiB, "c", Clock::now()).ok());  // released again at once
  EXPECT_EQ(budget.reserved(), 50 * kMiB);
}

TEST(MemoryBudget, RefusesWhatCanNeverFitNamingEstimateAndBudget) {
  MemoryBudget budget(64 * kMiB);
  const auto start = Clock::now();
  const auto too_big = budget.reserve(3 * (std::int64_t{1} << 30), "ComputeModes", start + 10s);
  ASSERT_FALSE(too_big.ok());
  EXPECT_LT(Clock::now() - start, 1s);  // no waiting for what cannot fit
  EXPECT_EQ(too_big.status().code(), StatusCode::kResourceExhausted);
  const std::string& message = too_big.status().message();
  EXPECT_NE(message.find("ComputeModes"), std::string::npos) << message;
  EXPECT_NE(message.find("3 GiB"), std::string::npos) << message;
  EXPECT_NE(message.find("64 MiB"), std::string::npos) << message;
  EXPECT_NE(message.find("--max-memory"), std::string::npos) << message;
  EXPECT_EQ(budget.reserved(), 0);
}

TEST(MemoryBudget, AWaitingReservationIsGrantedWhenRoomIsMade) {
  MemoryBudget budget(100 * kMiB);
  auto held = budget.reserve(80 * kMiB, "first", Clock::now());
  ASSERT_TRUE(held.ok());
  std::promise<void> waiting;
  auto second = std::async(std::launch::async, [&] {
    waiting.set_value();
    return budget.reserve(50 * kMiB, "second", Clock::now() + 10s);
  });
  waiting.get_future().wait();
  EXPECT_EQ(second.wait_for(100ms), std::future_status::timeout);  // still waiting
  held = Status(cancelled("done"));
  auto granted = second.get();
  ASSERT_TRUE(granted.ok()) << granted.status().message();
  EXPECT_EQ(budget.reserved(), 50 * kMiB);
}

TEST(MemoryBudget, WaitingGivesUpWhenCancelled) {
  MemoryBudget budget(10 * kMiB);
  auto held = budget.reserve(10 * kMiB, "first", Clock::now());
  ASSERT_TRUE(held.ok());
  std::atomic<bool> give_up{false};
  auto second = std::async(std::launch::async, [&] {
    return budget.reserve(kMiB, "second", Clock::now() + 30s, [&] { return give_up.load(); });
  });
  std::this_thread::sleep_for(50ms);
  give_up = true;
  ASSERT_EQ(second.wait_for(2s), std::future_status::ready);
  EXPECT_EQ(second.get().status().code(), StatusCode::kCancelled);
  EXPECT_EQ(budget.reserved(), 10 * kMiB);
}

TEST(MemoryBudget, ReleasedWhenTheTaskHoldingItThrowsOrNeverRuns) {
  MemoryBudget budget(10 * kMiB);
  {
    WorkerPool pool(1, 4);
    auto reservation = budget.reserve(6 * kMiB, "throws", Clock::now());
    ASSERT_TRUE(reservation.ok());
    ASSERT_TRUE(pool.submit([held = *reservation] { throw std::runtime_error("boom"); }).ok());
    reservation = Status(cancelled("handed over"));
    pool.stop();
  }
  EXPECT_EQ(budget.reserved(), 0);
  {
    WorkerPool pool(1, 1);
    std::promise<void> gate, started;
    std::shared_future<void> open = gate.get_future().share();
    ASSERT_TRUE(pool.submit([open, &started] {
                      started.set_value();
                      open.wait();
                    })
                    .ok());
    started.get_future().wait();
    ASSERT_TRUE(pool.submit([] {}).ok());  // the queue is full now
    auto reservation = budget.reserve(6 * kMiB, "refused", Clock::now());
    ASSERT_TRUE(reservation.ok());
    EXPECT_FALSE(pool.submit([held = *reservation] {}).ok());  // never queued
    reservation = Status(cancelled("refused"));
    EXPECT_EQ(budget.reserved(), 0);
    gate.set_value();
  }
}

TEST(MemoryBudget, ATenantOverItsShareWaitsWhileAnotherTenantIsGranted) {
  MemoryBudget budget(100 * kMiB, 40 * kMiB);
  EXPECT_EQ(budget.tenant_share(), 40 * kMiB);
  auto alice = budget.reserve(30 * kMiB, MemoryClaim{"a", "alice"}, Clock::now());
  ASSERT_TRUE(alice.ok());
  EXPECT_EQ(budget.reserved_by("alice"), 30 * kMiB);
  // The budget has room, alice's share has not: refused when her wait ends...
  const auto over = budget.reserve(20 * kMiB, MemoryClaim{"ComputeModes", "alice"}, Clock::now());
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.status().code(), StatusCode::kResourceExhausted);
  const std::string& message = over.status().message();
  for (const char* part :
       {"alice", "20 MiB", "30 MiB", "40 MiB", "100 MiB", "--tenant-memory-share", "retry later"}) {
    EXPECT_NE(message.find(part), std::string::npos) << part << ": " << message;
  }
  // ...while bob's share is his own.
  auto bob = budget.reserve(35 * kMiB, MemoryClaim{"b", "bob"}, Clock::now());
  ASSERT_TRUE(bob.ok());
  // A waiting request of alice's is granted once her own computation ends.
  auto waiting = std::async(std::launch::async, [&] {
    return budget.reserve(20 * kMiB, MemoryClaim{"c", "alice"}, Clock::now() + 10s).ok();
  });
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(waiting.wait_for(0s), std::future_status::timeout);
  alice = Status(cancelled("done"));
  EXPECT_TRUE(waiting.get());
  EXPECT_EQ(budget.reserved_by("alice"), 0);  // the waiter's reservation was dropped with it
  EXPECT_EQ(budget.reserved_by("bob"), 35 * kMiB);
}

TEST(MemoryBudget, RefusesAtOnceWhatExceedsATenantsWholeShare) {
  MemoryBudget budget(100 * kMiB, 40 * kMiB);
  const auto start = Clock::now();
  const auto too_big = budget.reserve(50 * kMiB, MemoryClaim{"Extrapolate", "alice"}, start + 10s);
  ASSERT_FALSE(too_big.ok());
  EXPECT_LT(Clock::now() - start, 1s);
  const std::string& message = too_big.status().message();
  for (const char* part : {"Extrapolate", "50 MiB", "alice", "40 MiB", "100 MiB"}) {
    EXPECT_NE(message.find(part), std::string::npos) << part << ": " << message;
  }
  // Without a tenant (or without a share) only the budget counts.
  EXPECT_TRUE(budget.reserve(50 * kMiB, "no tenant", Clock::now()).ok());
  MemoryBudget unshared(100 * kMiB);
  EXPECT_EQ(unshared.tenant_share(), 100 * kMiB);
  EXPECT_TRUE(unshared.reserve(90 * kMiB, MemoryClaim{"a", "alice"}, Clock::now()).ok());
}

TEST(MemoryBudget, PartsAreGrantedTogetherAndReleasedEachByItsHolder) {
  MemoryBudget budget(100 * kMiB, 60 * kMiB);
  auto parts = budget.reserve_parts({30 * kMiB, 20 * kMiB}, MemoryClaim{"Extrapolate", "alice"},
                                    Clock::now());
  ASSERT_TRUE(parts.ok());
  ASSERT_EQ(parts->size(), 2u);
  EXPECT_EQ(budget.reserved(), 50 * kMiB);
  EXPECT_EQ(budget.reservations(), 2);
  // Together over the share: neither part is granted.
  EXPECT_FALSE(
      budget.reserve_parts({5 * kMiB, 10 * kMiB}, MemoryClaim{"x", "alice"}, Clock::now()).ok());
  EXPECT_EQ(budget.reserved(), 50 * kMiB);
  (*parts)[0].reset();  // the computation ends; its stream's buffer is still held
  EXPECT_EQ(budget.reserved(), 20 * kMiB);
  EXPECT_EQ(budget.reserved_by("alice"), 20 * kMiB);
  parts->clear();
  EXPECT_EQ(budget.reserved(), 0);
  EXPECT_EQ(budget.reserved_by("alice"), 0);
}

TEST(MemoryBudget, AGrowthIsGrantedAtOnceWhereThereIsRoomAndReleasedAtTheEnd) {
  MemoryBudget budget(100 * kMiB, 60 * kMiB);  // each tenant's share: 60 MiB
  auto fold = budget.reserve(30 * kMiB, MemoryClaim{"Extrapolate", "a"}, Clock::now());
  ASSERT_TRUE(fold.ok());
  {
    MemoryGrowth growth(budget, MemoryClaim{"Extrapolate", "a"});
    ASSERT_TRUE(growth.grow_to(20 * kMiB).ok());
    EXPECT_EQ(growth.bytes(), 20 * kMiB);
    EXPECT_EQ(budget.reserved(), 50 * kMiB);
    EXPECT_EQ(budget.reserved_by("a"), 50 * kMiB);
    ASSERT_TRUE(growth.grow_to(5 * kMiB).ok());  // less than held: kept (never shrinks)
    EXPECT_EQ(growth.bytes(), 20 * kMiB);
    // 15 MiB more would take tenant a to 65 MiB of its 60: refused at once, nothing changed.
    const auto start = Clock::now();
    const Status over_share = growth.grow_to(35 * kMiB);
    EXPECT_LT(Clock::now() - start, 1s);
    ASSERT_EQ(over_share.code(), StatusCode::kResourceExhausted);
    EXPECT_NE(over_share.message().find("could not grow by 15 MiB"), std::string::npos)
        << over_share.message();
    EXPECT_NE(over_share.message().find("tenant a's"), std::string::npos) << over_share.message();
    EXPECT_NE(over_share.message().find("--tenant-memory-share"), std::string::npos);
    EXPECT_EQ(growth.bytes(), 20 * kMiB);
    EXPECT_EQ(budget.reserved_by("a"), 50 * kMiB);
    ASSERT_TRUE(growth.grow_to(30 * kMiB).ok());  // to the share's edge is still room
    EXPECT_EQ(budget.reserved_by("a"), 60 * kMiB);

    // Tenant b's reservation leaves its own growth no room in the budget (60 + 35 + 10 > 100).
    auto other = budget.reserve(35 * kMiB, MemoryClaim{"Extrapolate", "b"}, Clock::now());
    ASSERT_TRUE(other.ok());
    MemoryGrowth other_growth(budget, MemoryClaim{"Extrapolate", "b"});
    const Status over_budget = other_growth.grow_to(10 * kMiB);
    ASSERT_EQ(over_budget.code(), StatusCode::kResourceExhausted);
    EXPECT_NE(over_budget.message().find("hold 95 MiB of the server's 100 MiB (--max-memory)"),
              std::string::npos)
        << over_budget.message();
    EXPECT_EQ(other_growth.bytes(), 0);
    EXPECT_TRUE(other_growth.grow_to(5 * kMiB).ok());  // what is left is granted
    EXPECT_EQ(budget.reserved(), 100 * kMiB);
    EXPECT_EQ(budget.reservations(), 2);  // a growth is part of its computation's, not another
  }
  // The growths went with their computations; the reservations stay theirs.
  EXPECT_EQ(budget.reserved(), 30 * kMiB);
  EXPECT_EQ(budget.reserved_by("a"), 30 * kMiB);
  EXPECT_EQ(budget.reserved_by("b"), 0);
  EXPECT_EQ(budget.peak_reserved(), 100 * kMiB);
  fold = Status(cancelled("done"));
  EXPECT_EQ(budget.reserved(), 0);
}

TEST(MemoryBudget, AWaitingReservationIsGrantedWhenAGrowthIsReleased) {
  MemoryBudget budget(100 * kMiB);
  auto growth = std::make_unique<MemoryGrowth>(budget, MemoryClaim{"Extrapolate", ""});
  ASSERT_TRUE(growth->grow_to(90 * kMiB).ok());
  auto waiting = std::async(std::launch::async, [&] {
    return budget.reserve(50 * kMiB, "ComputeModes", Clock::now() + 20s).ok();
  });
  std::this_thread::sleep_for(50ms);
  growth.reset();
  EXPECT_TRUE(waiting.get());
}

TEST(MemoryBudget, ReadsCgroupLimits) {
  testing::TempDir dir;
  const auto write = [](const std::filesystem::path& file, const std::string& text) {
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file) << text << "\n";
  };
  EXPECT_FALSE(cgroup_memory_limit(dir.path()).has_value());
  write(dir.path() / "memory" / "memory.limit_in_bytes", "9223372036854771712");  // v1: none
  EXPECT_FALSE(cgroup_memory_limit(dir.path()).has_value());
  write(dir.path() / "memory" / "memory.limit_in_bytes", "1073741824");
  EXPECT_EQ(cgroup_memory_limit(dir.path()), std::int64_t{1} << 30);
  write(dir.path() / "memory.max", "max");  // v2, unlimited: v1's file is not consulted
  EXPECT_EQ(cgroup_memory_limit(dir.path()), std::int64_t{1} << 30);
  write(dir.path() / "memory.max", "2147483648");
  EXPECT_EQ(cgroup_memory_limit(dir.path()), std::int64_t{2} << 30);
  // The default leaves a margin below what the machine (or cgroup) has.
  const std::int64_t budget = default_memory_budget();
  EXPECT_GT(budget, 0);
  if (const auto physical = physical_memory()) {
    EXPECT_LT(budget, *physical);
  }
}

TEST(MemoryBudget, TheDefaultIsTheSmallestLimitLessAMargin) {
  constexpr std::int64_t kGiB = std::int64_t{1} << 30;
  const std::int64_t physical = 64 * kGiB;
  // 15 % of what limits the process is left to the rest of it.
  const auto less_margin = [](std::int64_t memory) {
    return memory - static_cast<std::int64_t>(0.15 * static_cast<double>(memory));
  };
  EXPECT_EQ(default_memory_budget(physical, std::nullopt, std::nullopt), less_margin(physical));
  EXPECT_EQ(default_memory_budget(physical, 8 * kGiB, std::nullopt), less_margin(8 * kGiB));
  EXPECT_EQ(default_memory_budget(physical, std::nullopt, 4 * kGiB), less_margin(4 * kGiB));
  EXPECT_EQ(default_memory_budget(physical, 8 * kGiB, 4 * kGiB), less_margin(4 * kGiB));
  EXPECT_EQ(default_memory_budget(physical, 2 * kGiB, 4 * kGiB), less_margin(2 * kGiB));
  EXPECT_EQ(default_memory_budget(2 * kGiB, 8 * kGiB, 4 * kGiB), less_margin(2 * kGiB));
  // At least 256 MiB of margin, and never less than half of the memory.
  EXPECT_EQ(default_memory_budget(physical, std::nullopt, kGiB), kGiB - 256 * kMiB);
  EXPECT_EQ(default_memory_budget(physical, std::nullopt, 300 * kMiB), 150 * kMiB);
  // Physical memory unknown: a 2 GiB machine is assumed, and the limits still apply.
  EXPECT_EQ(default_memory_budget(std::nullopt, std::nullopt, std::nullopt), less_margin(2 * kGiB));
  EXPECT_EQ(default_memory_budget(std::nullopt, std::nullopt, kGiB), kGiB - 256 * kMiB);
}

TEST(MemoryBudget, TheAddressSpaceLimitIsReadFromTheProcess) {
  // A soft limit far above anything this process maps (sanitizers' shadow included), set and
  // given back: the hard limit stays, so restoring the soft one needs no privilege.
  constexpr rlim_t kFarLimit = rlim_t{1} << 50;
  rlimit own{};
  ASSERT_EQ(::getrlimit(RLIMIT_AS, &own), 0);
  if (own.rlim_cur == RLIM_INFINITY) {
    EXPECT_FALSE(address_space_limit().has_value());
  }
  const rlim_t soft = own.rlim_max == RLIM_INFINITY ? kFarLimit : std::min(own.rlim_max, kFarLimit);
  const rlimit lowered{soft, own.rlim_max};
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &lowered), 0);
  const auto limit = address_space_limit();
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &own), 0);
  EXPECT_EQ(limit, static_cast<std::int64_t>(soft));
}

TEST(MemoryBudget, FormatsBytes) {
  EXPECT_EQ(format_bytes(100), "100 B");
  EXPECT_EQ(format_bytes(3 * (std::int64_t{1} << 30)), "3 GiB");
  EXPECT_EQ(format_bytes(1536 * kMiB), "1.5 GiB");
  EXPECT_EQ(format_bytes(1000 * 1024 + 512), "1000 KiB");  // not "1e+03 KiB"
  EXPECT_EQ(format_bytes(1023 * kMiB), "1023 MiB");
}

TEST(CancelToken, TimeLimitReadsAsCancelledAndIsToldApart) {
  CancelToken token;
  token.set_time_limit(0ms);  // none
  EXPECT_FALSE(token.cancelled());
  token.set_time_limit(30ms);
  EXPECT_FALSE(token.cancelled());
  std::this_thread::sleep_for(40ms);
  EXPECT_TRUE(token.cancelled());
  EXPECT_TRUE(token.deadline_passed());
  CancelToken other;
  other.cancel();
  EXPECT_TRUE(other.cancelled());
  EXPECT_FALSE(other.deadline_passed());
}

TEST(ComputationLease, OneHolderAtATimeAndWaitingIsCancellable) {
  ComputationLease lease;
  auto first = lease.acquire({});
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(lease.try_lock());
  std::atomic<bool> give_up{false};
  auto waiter =
      std::async(std::launch::async, [&] { return lease.acquire([&] { return give_up.load(); }); });
  EXPECT_EQ(waiter.wait_for(100ms), std::future_status::timeout);
  give_up = true;
  ASSERT_EQ(waiter.wait_for(2s), std::future_status::ready);
  EXPECT_EQ(waiter.get().status().code(), StatusCode::kCancelled);
  // Released from another thread than the one that took it (the worker task's).
  auto next = std::async(std::launch::async, [&] { return lease.acquire({}); });
  std::thread([held = std::move(first).value()]() mutable { held.reset(); }).join();
  ASSERT_EQ(next.wait_for(2s), std::future_status::ready);
  EXPECT_TRUE(next.get().ok());
  EXPECT_TRUE(lease.try_lock());  // the last holder (next's result) is gone
  lease.unlock();
}

}  // namespace
}  // namespace modalfold::server
