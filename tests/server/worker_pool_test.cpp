#include "server/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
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

TEST(WorkerPool, FullQueueIsResourceExhausted) {
  WorkerPool pool(1, 2);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::promise<void> started;
  ASSERT_TRUE(pool.submit([&, gate] {
                    started.set_value();
                    gate.wait();
                  })
                  .ok());
  started.get_future().wait();  // the worker is busy; the queue is empty
  ASSERT_TRUE(pool.submit([gate] { gate.wait(); }).ok());
  ASSERT_TRUE(pool.submit([gate] { gate.wait(); }).ok());
  const Status full = pool.submit([] {});
  EXPECT_EQ(full.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(full.message().find("queue is full"), std::string::npos);
  release.set_value();
  pool.stop();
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
