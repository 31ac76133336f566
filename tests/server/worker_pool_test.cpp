#include "server/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <memory>
#include <stdexcept>

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

TEST(WorkerPool, RunsTasksAndDrainsOnStop) {
  WorkerPool pool(2, 100);
  std::atomic<int> done{0};
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(pool.submit([&] { done.fetch_add(1); }).ok());
  }
  pool.stop();
  EXPECT_EQ(done.load(), 50);
  EXPECT_EQ(pool.submit([] {}).code(), StatusCode::kFailedPrecondition);
}

/// Occupies the pool's one worker until `gate` opens; returns once the worker has started.
void occupy_worker(WorkerPool& pool, const std::shared_future<void>& gate) {
  auto started = std::make_shared<std::promise<void>>();
  std::future<void> running = started->get_future();
  ASSERT_TRUE(pool.submit([started, gate] {
                    started->set_value();
                    gate.wait();
                  })
                  .ok());
  running.wait();
}

TEST(WorkerPool, FullQueueIsResourceExhausted) {
  WorkerPool pool(1, 2);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  occupy_worker(pool, gate);  // the worker is busy; the queue is empty
  ASSERT_TRUE(pool.submit([gate] { gate.wait(); }).ok());
  ASSERT_TRUE(pool.submit([gate] { gate.wait(); }).ok());
  const Status full = pool.submit([] {});
  EXPECT_EQ(full.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(full.message().find("queue is full"), std::string::npos);
  release.set_value();
  pool.stop();
}

TEST(WorkerPool, AWithdrawnTaskFreesItsPlaceAndWhatItHoldsAtOnce) {
  WorkerPool pool(1, 1);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  occupy_worker(pool, gate);  // what follows stays queued
  std::atomic<int> ran{0};
  auto held = std::make_shared<int>(0);  // stands for a quota slot the task holds
  for (int i = 0; i < 20; ++i) {
    auto ticket = pool.submit_withdrawable([&ran, held] { ran.fetch_add(1); });
    ASSERT_TRUE(ticket.ok()) << i << ": " << ticket.status().to_string();
    EXPECT_EQ(held.use_count(), 2);
    EXPECT_TRUE(pool.withdraw(*ticket));
    EXPECT_EQ(held.use_count(), 1) << "the withdrawn task still holds its captures";
    EXPECT_EQ(pool.queued(), 0);
    EXPECT_FALSE(pool.withdraw(*ticket));  // once only
  }
  // A task a worker has taken is not withdrawn; it runs.
  auto last = pool.submit_withdrawable([&ran] { ran.fetch_add(1); });
  ASSERT_TRUE(last.ok());
  release.set_value();
  pool.stop();
  EXPECT_FALSE(pool.withdraw(*last));
  EXPECT_EQ(ran.load(), 1);
}

TEST(WorkerPool, AThrowingTaskDoesNotKillTheWorker) {
  WorkerPool pool(1, 10);
  std::promise<int> after;
  ASSERT_TRUE(pool.submit([] { throw std::runtime_error("boom"); }).ok());
  ASSERT_TRUE(pool.submit([&] { after.set_value(42); }).ok());
  auto future = after.get_future();
  ASSERT_EQ(future.wait_for(5s), std::future_status::ready);
  EXPECT_EQ(future.get(), 42);
}

}  // namespace
}  // namespace modalfold::server
