// The named-counter registry: one name per counter, values read live, clashes refused.
#include "fs/firmware/counters.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "fs/firmware/loop.h"
#include "fs/firmware/scheduler.h"
#include "fs/firmware/tactor_thread.h"

namespace fs::firmware {
namespace {

TEST(CounterRegistry, ReadsTheFieldWhenAskedNotWhenRegistered) {
  LoopCounters c;
  CounterRegistry r;
  ASSERT_TRUE(r.AddAll(c, kLoopCounterFields));
  c.stalls = 3;
  c.frames = 41;
  EXPECT_EQ(r.Value("stalls"), 3u);
  EXPECT_EQ(r.Value("frames"), 41u);
  EXPECT_EQ(r.Value("no_such_counter"), std::nullopt);
}

TEST(CounterRegistry, RefusesASecondCounterUnderOneName) {
  const uint64_t a = 1;
  const uint64_t b = 2;
  CounterRegistry r;
  EXPECT_TRUE(r.Add("edges", &a));
  EXPECT_FALSE(r.Add("edges", &b));
  EXPECT_EQ(r.entries().size(), 1u);
  EXPECT_EQ(r.Value("edges"), 1u);
}

TEST(CounterRegistry, RefusesPastItsCapacity) {
  const uint64_t v = 0;
  static std::string names[CounterRegistry::kCapacity + 1];
  CounterRegistry r;
  for (size_t i = 0; i < CounterRegistry::kCapacity; ++i) {
    names[i] = "c" + std::to_string(i);
    ASSERT_TRUE(r.Add(names[i], &v));
  }
  names[CounterRegistry::kCapacity] = "one_more";
  EXPECT_FALSE(r.Add(names[CounterRegistry::kCapacity], &v));
  EXPECT_EQ(r.entries().size(), CounterRegistry::kCapacity);
}

// What Loop::RegisterCounters does: the loop's, the scheduler's and the tactor thread's tables
// together, every field under a name of its own (a clash would hide one counter in summaries).
TEST(CounterRegistry, TheRunsThreeTablesNameEveryFieldOnce) {
  LoopCounters loop;
  SchedulerCounters scheduler;
  TactorThreadCounters tactor;
  CounterRegistry r;
  EXPECT_TRUE(r.AddAll(loop, kLoopCounterFields));
  EXPECT_TRUE(r.AddAll(scheduler, kSchedulerCounterFields));
  EXPECT_TRUE(r.AddAll(tactor, kTactorThreadCounterFields));
  const size_t fields = (sizeof(LoopCounters) + sizeof(SchedulerCounters) +
                         sizeof(TactorThreadCounters)) / sizeof(uint64_t);
  EXPECT_EQ(r.entries().size(), fields);
  std::set<std::string_view> names;
  for (const NamedCounter& c : r.entries()) names.insert(c.name);
  EXPECT_EQ(names.size(), fields);
  scheduler.queue_full = 7;
  loop.queue_full = 2;
  EXPECT_EQ(r.Value("scheduler_queue_full"), 7u);
  EXPECT_EQ(r.Value("queue_full"), 2u);
}

}  // namespace
}  // namespace fs::firmware
