#include "server/event_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <optional>
#include <thread>

#include "test_support.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using Queue = EventQueue<int>;

/// The next event within `wait`, or nothing (timeout, or the end).
std::optional<int> next_event(Queue& queue, std::chrono::milliseconds wait) {
  int event = 0;
  if (queue.next(event, wait) != Queue::Next::kEvent) return std::nullopt;
  return event;
}

TEST(EventQueue, DeliversInOrderThenFinishes) {
  Queue queue(4);
  ASSERT_TRUE(queue.mark_started());
  EXPECT_TRUE(queue.push(1));
  EXPECT_TRUE(queue.push(2));
  queue.finish(cancelled("stop"));
  int event = 0;
  EXPECT_EQ(next_event(queue, 10ms), 1);
  EXPECT_EQ(next_event(queue, 10ms), 2);
  EXPECT_EQ(queue.next(event, 10ms), Queue::Next::kFinished);
  EXPECT_EQ(queue.status().code(), StatusCode::kCancelled);
}

TEST(EventQueue, TimesOutWhenIdle) {
  Queue queue(1);
  int event = 0;
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kTimeout);
}

TEST(EventQueue, CoalescesProgressNewestWins) {
  Queue queue(1);
  EXPECT_TRUE(queue.push(1));
  // Progress neither blocks nor piles up: the newest replaces the older one still waiting.
  EXPECT_TRUE(queue.push(2, Delivery::kLatest));
  EXPECT_TRUE(queue.push(3, Delivery::kLatest));
  int event = 0;
  EXPECT_EQ(next_event(queue, 5ms), 1);
  EXPECT_EQ(next_event(queue, 5ms), 3);
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kTimeout);
  // A kept event is never replaced: progress after it is queued behind it.
  EXPECT_TRUE(queue.push(4));
  EXPECT_TRUE(queue.push(5, Delivery::kLatest));
  EXPECT_EQ(next_event(queue, 5ms), 4);
  EXPECT_EQ(next_event(queue, 5ms), 5);
}

TEST(EventQueue, NeverBlocksTheProducerAndKeepsEveryRecord) {
  Queue queue(1);
  ASSERT_TRUE(queue.mark_started());
  // Nobody reads: a producer of many records runs to its end at once (the old queue
  // blocked it on its capacity until the reader took some).
  constexpr int kRecords = 10000;
  std::thread producer([&] {
    for (int i = 0; i < kRecords; ++i) {
      ASSERT_TRUE(queue.push(i));
      ASSERT_TRUE(queue.push(-i, Delivery::kLatest));
    }
    queue.finish(Status{});
  });
  producer.join();
  int event = 0;
  for (int i = 0; i < kRecords; ++i) {
    ASSERT_EQ(queue.next(event, 5ms), Queue::Next::kEvent);
    EXPECT_EQ(event, i);
    ASSERT_EQ(queue.next(event, 5ms), Queue::Next::kEvent);  // each record's newest progress
    EXPECT_EQ(event, -i);
  }
  EXPECT_EQ(queue.next(event, 5ms), Queue::Next::kFinished);
}

/// A record that may carry a payload (as a step its positions).
struct Record {
  int id = 0;
  bool payload = false;
  bool shed = false;
};

PayloadShedding<Record> record_shedding() {
  return {[](const Record& r) { return r.payload; },
          [](Record& r) {
            r.payload = false;
            r.shed = true;
          }};
}

TEST(EventQueue, ShedsTheOldestWaitingPayloadBeyondItsCapacityAndKeepsTheNewest) {
  EventQueue<Record> queue(2, record_shedding());
  for (int id = 0; id < 5; ++id) ASSERT_TRUE(queue.push({id, true}));
  ASSERT_TRUE(queue.push({5, false}));  // a record without payload sheds nothing
  queue.finish(Status{});
  EXPECT_EQ(queue.shed_count(), 3u);
  Record record;
  for (int id = 0; id < 6; ++id) {
    ASSERT_EQ(queue.next(record, 5ms), EventQueue<Record>::Next::kEvent);
    EXPECT_EQ(record.id, id);              // every record arrives, in order...
    EXPECT_EQ(record.shed, id < 3) << id;  // ...the oldest ones without their payload
    EXPECT_EQ(record.payload, id == 3 || id == 4) << id;
  }
  EXPECT_EQ(queue.next(record, 5ms), EventQueue<Record>::Next::kFinished);
}

TEST(EventQueue, ATakenPayloadFreesItsPlace) {
  EventQueue<Record> queue(1, record_shedding());
  Record record;
  for (int id = 0; id < 3; ++id) {
    ASSERT_TRUE(queue.push({id, true}));
    ASSERT_EQ(queue.next(record, 5ms), EventQueue<Record>::Next::kEvent);
    EXPECT_TRUE(record.payload);  // a reader that keeps up loses nothing
  }
  EXPECT_EQ(queue.shed_count(), 0u);
}

TEST(EventQueue, AReaderThatAskedForEveryPayloadMakesTheProducerWaitInstead) {
  PayloadShedding<Record> waiting = record_shedding();
  waiting.wait_for_room = true;
  EventQueue<Record> queue(1, waiting);
  ASSERT_TRUE(queue.mark_started());
  ASSERT_TRUE(queue.push({0, true}));
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    EXPECT_TRUE(queue.push({1, true}));  // waits until the reader takes record 0
    pushed = 1;
    EXPECT_FALSE(queue.push({2, true}));  // waits until the reader leaves
    queue.finish(cancelled("consumer left"));
  });
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(pushed.load(), 0);
  Record record;
  ASSERT_EQ(queue.next(record, 5ms), EventQueue<Record>::Next::kEvent);
  EXPECT_EQ(record.id, 0);
  EXPECT_TRUE(record.payload);
  ASSERT_TRUE(::modalfold::server::testing::eventually([&] { return pushed.load() == 1; }, 2s));
  EXPECT_TRUE(queue.abandon());
  queue.wait_finished();
  producer.join();
  EXPECT_EQ(queue.shed_count(), 0u);
}

TEST(EventQueue, AbandonStopsTheProducer) {
  Queue queue(1);
  ASSERT_TRUE(queue.mark_started());
  ASSERT_TRUE(queue.push(1));
  EXPECT_TRUE(queue.abandon());  // had started
  EXPECT_FALSE(queue.push(2));   // the producer is told to stop
  EXPECT_FALSE(queue.push(3, Delivery::kLatest));
  queue.finish(cancelled("consumer left"));
  queue.wait_finished();
}

TEST(EventQueue, AbandonedBeforeStartNeverRuns) {
  Queue queue(1);
  EXPECT_FALSE(queue.abandon());
  EXPECT_FALSE(queue.mark_started());
}

}  // namespace
}  // namespace modalfold::server
