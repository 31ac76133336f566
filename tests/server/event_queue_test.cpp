#include "server/event_queue.h"

#include <gtest/gtest.h>

#include <thread>

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using Queue = EventQueue<int>;

TEST(EventQueue, DeliversInOrderThenFinishes) {
  Queue queue(4);
  ASSERT_TRUE(queue.mark_started());
  EXPECT_TRUE(queue.push(1));
  EXPECT_TRUE(queue.push(2));
  queue.finish(cancelled("stop"));
  int event = 0;
  EXPECT_EQ(queue.next(event, 10ms), Queue::Next::kEvent);
  EXPECT_EQ(event, 1);
  EXPECT_EQ(queue.next(event, 10ms), Queue::Next::kEvent);
  EXPECT_EQ(event, 2);
  EXPECT_EQ(queue.next(event, 10ms), Queue::Next::kFinished);
  EXPECT_EQ(queue.status().code(), StatusCode::kCancelled);
}

TEST(EventQueue, TimesOutWhenIdle) {
  Queue queue(1);
  int event = 0;
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kTimeout);
}

TEST(EventQueue, CoalescesDroppableEventsNewestWins) {
  Queue queue(1);
  EXPECT_TRUE(queue.push(1));
  // The queue is full: progress neither blocks nor piles up; the newest replaces the older.
  EXPECT_TRUE(queue.push(2, /*droppable=*/true));
  EXPECT_TRUE(queue.push(3, /*droppable=*/true));
  int event = 0;
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kEvent);
  EXPECT_EQ(event, 1);
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kEvent);
  EXPECT_EQ(event, 3);
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kTimeout);
  // A kept event is never replaced: progress after it is queued behind it.
  EXPECT_TRUE(queue.push(4));
  EXPECT_TRUE(queue.push(5, /*droppable=*/true));
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kEvent);
  EXPECT_EQ(event, 4);
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kEvent);
  EXPECT_EQ(event, 5);
}

TEST(EventQueue, AbandonWakesABlockedProducer) {
  Queue queue(1);
  ASSERT_TRUE(queue.mark_started());
  ASSERT_TRUE(queue.push(1));
  std::thread producer([&] {
    EXPECT_FALSE(queue.push(2));  // blocks on the full queue until abandoned
    queue.finish(cancelled("consumer left"));
  });
  std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(queue.abandon());  // had started
  queue.wait_finished();
  producer.join();
}

TEST(EventQueue, AbandonedBeforeStartNeverRuns) {
  Queue queue(1);
  EXPECT_FALSE(queue.abandon());
  EXPECT_FALSE(queue.mark_started());
}

}  // namespace
}  // namespace modalfold::server
