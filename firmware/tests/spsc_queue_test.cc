// The loop-to-tactor-thread queue: order, capacity, wrap-around, and one producer with one
// consumer on two threads (TSan, preset host-tsan, checks the memory orders).
#include "fs/firmware/spsc_queue.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace fs::firmware {
namespace {

TEST(SpscQueue, PopsInPushOrderAndSaysWhenEmpty) {
  SpscQueue<int, 4> q;
  int out = -1;
  EXPECT_TRUE(q.Empty());
  EXPECT_FALSE(q.Pop(out));
  EXPECT_TRUE(q.Push(1));
  EXPECT_TRUE(q.Push(2));
  EXPECT_FALSE(q.Empty());
  ASSERT_TRUE(q.Pop(out));
  EXPECT_EQ(out, 1);
  ASSERT_TRUE(q.Pop(out));
  EXPECT_EQ(out, 2);
  EXPECT_TRUE(q.Empty());
}

TEST(SpscQueue, RefusesTheItemPastCapacityAndKeepsTheOthers) {
  SpscQueue<int, 4> q;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.Push(i));
  EXPECT_FALSE(q.Push(99));  // full: refused, nothing overwritten
  int out = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.Pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(q.Pop(out));
}

TEST(SpscQueue, WrapsAroundItsSlotsManyTimes) {
  SpscQueue<int, 8> q;
  int next_out = 0;
  int out = -1;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q.Push(i));
    if (i % 3 == 2) {  // drain in bursts so the head and tail indices cross every slot
      while (q.Pop(out)) EXPECT_EQ(out, next_out++);
    }
  }
  while (q.Pop(out)) EXPECT_EQ(out, next_out++);
  EXPECT_EQ(next_out, 1000);
}

TEST(SpscQueue, OneProducerAndOneConsumerLoseNothingAndKeepOrder) {
  constexpr uint32_t kItems = 200'000;
  SpscQueue<uint32_t, 16> q;
  std::thread producer([&q] {
    for (uint32_t i = 0; i < kItems;) {
      if (q.Push(i)) ++i;  // full: try again
    }
  });
  uint32_t expected = 0;
  uint32_t out = 0;
  bool in_order = true;
  while (expected < kItems) {
    if (q.Pop(out)) {
      in_order = in_order && out == expected;
      ++expected;
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_TRUE(q.Empty());
}

}  // namespace
}  // namespace fs::firmware
