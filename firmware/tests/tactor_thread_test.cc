// The tactor thread on the real clock, asserting what happens, never how long it took: a cue
// plays and ends off, Silence() cuts it, a stop request and a stale loop heartbeat turn every
// line off and keep cues from playing, Stop() leaves every line off.
#include "fs/firmware/tactor_thread.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "fs/base/ring.h"
#include "fs/firmware/clock.h"

namespace fs::firmware {
namespace {

// Records edges from the tactor thread; the test thread reads them under the same lock.
class LockedRecorder final : public drivers::TactorOutput {
 public:
  bool Set(int line, bool on, int64_t t_us) override {
    std::lock_guard<std::mutex> lock(mu_);
    if (level_[static_cast<size_t>(line)] != on)
      edges_.push_back({t_us, static_cast<uint8_t>(line), on});
    level_[static_cast<size_t>(line)] = on;
    return true;
  }
  bool AllOff(int64_t t_us) override {
    for (int line = 0; line < kTactorCount; ++line) (void)Set(line, false, t_us);
    return true;
  }
  std::vector<drivers::Edge> edges() const {
    std::lock_guard<std::mutex> lock(mu_);
    return edges_;
  }
  int lines_on() const {
    std::lock_guard<std::mutex> lock(mu_);
    int n = 0;
    for (bool l : level_) n += l;
    return n;
  }
  bool any_on_edge() const {
    std::lock_guard<std::mutex> lock(mu_);
    for (const drivers::Edge& e : edges_) {
      if (e.on) return true;
    }
    return false;
  }

 private:
  mutable std::mutex mu_;
  std::vector<drivers::Edge> edges_;
  std::array<bool, kTactorCount> level_{};
};

constexpr int kRight = LineOf(Tactor::kRight);
constexpr int64_t kMaxOnUs = 250'000;

// Waits (polling) until `done` holds; false if it never did in 10 s. Not a timing assertion:
// the deadline only keeps a broken build from hanging.
template <class Condition>
bool WaitFor(Condition done) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

Pattern Pulse(uint32_t on_us) {
  return Pattern::Sequence({kRight}, on_us, 50'000, CuePriority::kGuidance, 0);
}

TEST(TactorThread, PlaysASubmittedCueAndStopLeavesEveryLineOff) {
  LockedRecorder out;
  Scheduler scheduler(out, kMaxOnUs);
  const int64_t origin = MonotonicUs();
  TactorThread thread(scheduler, origin);
  thread.Start();
  ASSERT_TRUE(scheduler.Submit(Pulse(20'000), 0));
  ASSERT_TRUE(WaitFor([&] { return out.edges().size() >= 2; }));  // on, then off
  thread.Stop();
  const std::vector<drivers::Edge> e = out.edges();
  EXPECT_EQ(e[0].line, kRight);
  EXPECT_TRUE(e[0].on);
  EXPECT_EQ(e[1].line, kRight);
  EXPECT_FALSE(e[1].on);
  EXPECT_EQ(out.lines_on(), 0);
  EXPECT_EQ(thread.counters().silenced, 0u);
}

TEST(TactorThread, SilenceCutsThePulseAndForgetsQueuedCues) {
  LockedRecorder out;
  Scheduler scheduler(out, kMaxOnUs);
  const int64_t origin = MonotonicUs();
  TactorThread thread(scheduler, origin);
  thread.Start();
  ASSERT_TRUE(scheduler.Submit(Pulse(200'000), 0));
  ASSERT_TRUE(WaitFor([&] { return out.lines_on() == 1; }));
  // A cue due 300 ms from now, then Silence(): the thread may already have taken the cue up
  // (the scheduler's `started` counts it then, so that is not asserted), but it must never
  // play. Waiting past its due time is what lets a missing forget show as a third edge; a
  // slow machine can only make this pass, never fail.
  const int64_t queued_at = MonotonicUs() - origin + 300'000;
  ASSERT_TRUE(scheduler.Submit(Pulse(20'000), queued_at));
  thread.Silence();
  ASSERT_TRUE(WaitFor([&] { return out.lines_on() == 0; }));
  ASSERT_TRUE(WaitFor([&] { return MonotonicUs() - origin > queued_at + 100'000; }));
  thread.Stop();
  EXPECT_EQ(thread.counters().silenced, 1u);
  EXPECT_EQ(out.edges().size(), 2u);  // one on, one off: the queued cue never played
}

TEST(TactorThread, AStopRequestTurnsTheLinesOffAndKeepsCuesFromPlaying) {
  LockedRecorder out;
  Scheduler scheduler(out, kMaxOnUs);
  std::atomic<bool> stop_requested{false};
  TactorThread thread(scheduler, MonotonicUs(), 1000, {.stop_requested = &stop_requested});
  thread.Start();
  ASSERT_TRUE(scheduler.Submit(Pulse(200'000), 0));
  ASSERT_TRUE(WaitFor([&] { return out.lines_on() == 1; }));
  stop_requested.store(true);
  ASSERT_TRUE(WaitFor([&] { return out.lines_on() == 0; }));
  const size_t edges_at_stop = out.edges().size();
  ASSERT_TRUE(scheduler.Submit(Pulse(20'000), 0));             // after the request: must never play
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // several polls
  thread.Stop();
  EXPECT_EQ(thread.counters().stop_requests, 1u);
  EXPECT_EQ(out.edges().size(), edges_at_stop);
  EXPECT_EQ(out.lines_on(), 0);
}

TEST(TactorThread, AStaleLoopHeartbeatTripsTheWatchdogAndTheLinesGoOff) {
  LockedRecorder out;
  Scheduler scheduler(out, kMaxOnUs);
  // A heartbeat "in the future" is fresh whatever the clock says; one long past is stale at once.
  constexpr int64_t kFresh = int64_t{1} << 60;
  constexpr int64_t kStale = -(int64_t{1} << 40);
  std::atomic<int64_t> heartbeat{kFresh};
  TactorThread thread(scheduler, MonotonicUs(), 1000,
                      {.heartbeat_us = &heartbeat, .watchdog_us = 40'000});
  thread.Start();
  // Two pulses: a watchdog that only counted, or did not drop the pattern, would play the second.
  // The first is long (240 ms) so a slow test thread still stales the heartbeat inside it.
  ASSERT_TRUE(scheduler.Submit(
      Pattern::Sequence({kRight, kRight}, 240'000, 10'000, CuePriority::kCorrective, 0), 0));
  ASSERT_TRUE(WaitFor([&] { return out.lines_on() == 1; }));
  heartbeat.store(kStale);  // the loop hangs
  ASSERT_TRUE(WaitFor([&] { return out.lines_on() == 0; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // past where the second would be
  thread.Stop();
  EXPECT_EQ(thread.counters().watchdog_trips, 1u);
  EXPECT_EQ(out.edges().size(), 2u);  // the first pulse's on and off only
  EXPECT_EQ(out.lines_on(), 0);
}

}  // namespace
}  // namespace fs::firmware
