// The tactor scheduler on a fake clock: exact edge times, priorities, the on-time cap, one line
// at a time, all off at stop.
#include "fs/firmware/scheduler.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "fs/base/ring.h"
#include "fs/drivers/tactors.h"

namespace fs::drivers {
// Readable failures: {90000us down off}.
void PrintTo(const Edge& e, std::ostream* os) {
  *os << "{" << e.t_us << "us " << TactorName(e.line) << (e.on ? " on}" : " off}");
}
}  // namespace fs::drivers

namespace fs::firmware {
namespace {

using drivers::Edge;
constexpr int kUp = LineOf(Tactor::kUp), kRight = LineOf(Tactor::kRight),
              kDown = LineOf(Tactor::kDown), kLeft = LineOf(Tactor::kLeft);
constexpr uint32_t kPulseUs = 90'000;
constexpr uint32_t kGapUs = 50'000;
constexpr int64_t kMaxOnUs = 250'000;

struct Rig {
  std::vector<Edge> storage = std::vector<Edge>(4096);
  drivers::RecordingTactors tactors{storage};
  Scheduler scheduler{tactors, kMaxOnUs};

  // What the tactor thread does: wake at every deadline up to `until` (a fake clock).
  void RunTo(int64_t now, int64_t until) {
    for (int64_t t = now; t <= until;) {
      const int64_t next = scheduler.Advance(t, /*stamp_due_time=*/true);
      if (next == Scheduler::kIdle || next > until) break;
      t = next;
    }
    (void)scheduler.Advance(until, true);
  }
  std::vector<Edge> Edges() const { return {tactors.edges().begin(), tactors.edges().end()}; }
};

Pattern Guidance(int line) {
  return Pattern::Sequence({line}, kPulseUs, kGapUs, CuePriority::kGuidance, 1);
}

TEST(Scheduler, PulseEndsAfterNinetyMilliseconds) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kDown), 1'000));
  rig.RunTo(0, 1'000'000);
  EXPECT_EQ(rig.Edges(), (std::vector<Edge>{{1'000, kDown, true}, {91'000, kDown, false}}));
  EXPECT_FALSE(rig.scheduler.active());
}

// The real clock (edges stamped when written): a tactor thread woken late, as a busy kernel
// without preemption does, still gives the full 90 ms from when the line rose. The board test
// saw 48 ms pulses while the off stayed due 90 ms after the planned start.
TEST(Scheduler, APulseStartedLateOnTheRealClockKeepsItsFullWidth) {
  // The cue is taken at 0 for 10 ms later; the thread, asleep until then, wakes at 50 ms.
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kDown), 10'000));
  EXPECT_EQ(rig.scheduler.Advance(0, /*stamp_due_time=*/false), 10'000);
  EXPECT_EQ(rig.scheduler.Advance(50'000, false), 140'000);
  EXPECT_EQ(rig.scheduler.Advance(100'000, false), 140'000);  // an early wake-up: still on
  (void)rig.scheduler.Advance(140'000, false);
  EXPECT_EQ(rig.Edges(), (std::vector<Edge>{{50'000, kDown, true}, {140'000, kDown, false}}));

  // Woken after the whole pulse was due: it is felt all the same, not on and off at once; the
  // second pulse of a sequence keeps its gap after the first's real end.
  Rig late;
  const Pattern two = Pattern::Sequence({kUp, kLeft}, kPulseUs, kGapUs, CuePriority::kCorrective, 2);
  ASSERT_TRUE(late.scheduler.Submit(two, 10'000));
  EXPECT_EQ(late.scheduler.Advance(0, false), 10'000);
  EXPECT_EQ(late.scheduler.Advance(200'000, false), 290'000);
  EXPECT_EQ(late.scheduler.Advance(290'000, false), 340'000);
  EXPECT_EQ(late.scheduler.Advance(340'000, false), 430'000);
  (void)late.scheduler.Advance(430'000, false);
  EXPECT_EQ(late.Edges(), (std::vector<Edge>{{200'000, kUp, true},
                                             {290'000, kUp, false},
                                             {340'000, kLeft, true},
                                             {430'000, kLeft, false}}));
}

TEST(Scheduler, ClockwiseSequenceHasExactEdgeTimes) {
  Rig rig;
  const Pattern cw =
      Pattern::Sequence({kUp, kRight, kDown, kLeft}, kPulseUs, kGapUs, CuePriority::kCorrective, 2);
  ASSERT_TRUE(rig.scheduler.Submit(cw, 0));
  rig.RunTo(0, 2'000'000);
  std::vector<Edge> expected;
  int64_t t = 0;
  for (int line : {kUp, kRight, kDown, kLeft}) {
    expected.push_back({t, static_cast<uint8_t>(line), true});
    expected.push_back({t + kPulseUs, static_cast<uint8_t>(line), false});
    t += kPulseUs + kGapUs;
  }
  EXPECT_EQ(rig.Edges(), expected);
  EXPECT_EQ(cw.DurationUs(), 4 * (kPulseUs + kGapUs));
}

TEST(Scheduler, CorrectivePreemptsGuidanceAtItsStartTime) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kRight), 0));
  rig.RunTo(0, 30'000);
  const Pattern twice =
      Pattern::Sequence({kLeft, kLeft}, kPulseUs, kGapUs, CuePriority::kCorrective, 3);
  ASSERT_TRUE(rig.scheduler.Submit(twice, 30'000));
  rig.RunTo(30'000, 1'000'000);
  EXPECT_EQ(rig.Edges(), (std::vector<Edge>{{0, kRight, true},
                                            {30'000, kRight, false},
                                            {30'000, kLeft, true},
                                            {120'000, kLeft, false},
                                            {170'000, kLeft, true},
                                            {260'000, kLeft, false}}));
  EXPECT_EQ(rig.scheduler.counters().preempted, 1u);
}

TEST(Scheduler, GuidanceArrivingDuringACorrectiveIsDropped) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(
      Pattern::Sequence({kUp, kUp}, kPulseUs, kGapUs, CuePriority::kCorrective, 3), 0));
  rig.RunTo(0, 10'000);
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kDown), 10'000));
  rig.RunTo(10'000, 1'000'000);
  for (const Edge& e : rig.Edges()) EXPECT_EQ(e.line, kUp);
  EXPECT_EQ(rig.scheduler.counters().dropped, 1u);
}

TEST(Scheduler, AlertPreemptsACorrectiveSequence) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(
      Pattern::Sequence({kUp, kRight, kDown, kLeft}, kPulseUs, kGapUs, CuePriority::kCorrective, 4),
      0));
  rig.RunTo(0, 150'000);  // up done, right on since 140 ms
  ASSERT_TRUE(rig.scheduler.Submit(
      Pattern::Sequence({kDown, kUp}, 40'000, 20'000, CuePriority::kAlert, 9), 150'000));
  rig.RunTo(150'000, 1'000'000);
  const std::vector<Edge> edges = rig.Edges();
  ASSERT_GE(edges.size(), 6u);
  EXPECT_EQ(edges[2], (Edge{140'000, kRight, true}));
  EXPECT_EQ(edges[3], (Edge{150'000, kRight, false}));
  EXPECT_EQ(edges[4], (Edge{150'000, kDown, true}));
  EXPECT_EQ(edges.back(), (Edge{150'000 + 60'000 + 40'000, kUp, false}));
}

Pattern State(std::initializer_list<int> lines) {
  return Pattern::Sequence(lines, 200'000, 150'000, CuePriority::kState, 10);
}

// The ring holds a cue back until it thinks a state pattern is over, but the tactor thread may
// have started that pattern late: a cue arriving in its tail waits for its end, not dropped.
TEST(Scheduler, ACueArrivingDuringAStatePatternStartsAtItsEnd) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(State({kUp, kUp}), 20'000));  // ends at 720 ms
  rig.RunTo(0, 700'000);
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kRight), 700'000));
  rig.RunTo(700'000, 2'000'000);
  const std::vector<Edge> edges = rig.Edges();
  ASSERT_EQ(edges.size(), 6u);
  EXPECT_EQ(edges[4], (Edge{720'000, kRight, true}));
  EXPECT_EQ(edges[5], (Edge{810'000, kRight, false}));
  EXPECT_EQ(rig.scheduler.counters().deferred, 1u);
  EXPECT_EQ(rig.scheduler.counters().dropped, 0u);
}

TEST(Scheduler, OneCueWaitsForAStatePatternTheHigherPriorityThenTheNewer) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(State({kDown}), 0));  // ends at 350 ms
  rig.RunTo(0, 10'000);
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kUp), 10'000));
  rig.RunTo(10'000, 20'000);
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kLeft), 20'000));  // newer: replaces up
  rig.RunTo(20'000, 30'000);
  ASSERT_TRUE(rig.scheduler.Submit(
                  Pattern::Sequence({kRight, kRight}, kPulseUs, kGapUs, CuePriority::kCorrective, 3),
                  30'000));  // higher: replaces left
  rig.RunTo(30'000, 40'000);
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kUp), 40'000));  // lower than the waiting one
  rig.RunTo(40'000, 2'000'000);
  const std::vector<Edge> edges = rig.Edges();
  ASSERT_EQ(edges.size(), 6u);
  EXPECT_EQ(edges[2], (Edge{350'000, kRight, true}));
  EXPECT_EQ(edges[4], (Edge{350'000 + kPulseUs + kGapUs, kRight, true}));
  EXPECT_EQ(rig.scheduler.counters().dropped, 3u);
}

TEST(Scheduler, SilenceAndDiscardForgetACueWaitingForAStatePattern) {
  for (const bool silence : {true, false}) {
    Rig rig;
    ASSERT_TRUE(rig.scheduler.Submit(State({kDown}), 0));
    rig.RunTo(0, 10'000);
    ASSERT_TRUE(rig.scheduler.Submit(Guidance(kUp), 10'000));
    rig.RunTo(10'000, 20'000);
    if (silence) {
      rig.scheduler.Silence(20'000);  // the state pattern plays on, the cue is gone
    } else {
      rig.scheduler.DiscardQueued();
    }
    rig.RunTo(20'000, 2'000'000);
    for (const Edge& e : rig.Edges()) EXPECT_EQ(e.line, kDown) << (silence ? "silence" : "discard");
  }
}

TEST(Scheduler, NewGuidanceReplacesStaleGuidance) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kUp), 0));
  rig.RunTo(0, 40'000);
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kLeft), 40'000));
  rig.RunTo(40'000, 1'000'000);
  EXPECT_EQ(
      rig.Edges(),
      (std::vector<Edge>{
          {0, kUp, true}, {40'000, kUp, false}, {40'000, kLeft, true}, {130'000, kLeft, false}}));
}

TEST(Scheduler, NoPulseOutlastsTheMaximumOnTime) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(
      Pattern::Sequence({kRight}, 2'000'000, 0, CuePriority::kGuidance, 1), 0));
  rig.RunTo(0, 5'000'000);
  EXPECT_EQ(rig.Edges(), (std::vector<Edge>{{0, kRight, true}, {kMaxOnUs, kRight, false}}));
}

TEST(Scheduler, NeverTwoLinesOnAtOnceUnderRandomCues) {
  Rig rig;
  std::mt19937 rng(3);
  int64_t t = 0;
  for (int i = 0; i < 400; ++i) {
    const auto priority = static_cast<CuePriority>(rng() % 3);
    const int a = static_cast<int>(rng() % 4);
    const int b = static_cast<int>(rng() % 4);
    (void)rig.scheduler.Submit(
        Pattern::Sequence({a, b, a}, 20'000 + rng() % 100'000, rng() % 60'000, priority, 1), t);
    const int64_t next = t + static_cast<int64_t>(rng() % 200'000);
    rig.RunTo(t, next);
    t = next;
  }
  rig.RunTo(t, t + 5'000'000);
  int on = 0;
  int64_t last_t = 0;
  std::array<int64_t, 4> on_since{};
  for (const Edge& e : rig.Edges()) {
    EXPECT_GE(e.t_us, last_t) << "edges out of time order";
    last_t = e.t_us;
    if (e.on) {
      ++on;
      on_since[e.line] = e.t_us;
    } else {
      --on;
      EXPECT_LE(e.t_us - on_since[e.line], kMaxOnUs);
    }
    EXPECT_LE(on, 1) << "two tactors on at " << e.t_us;
    EXPECT_GE(on, 0);
  }
  EXPECT_EQ(on, 0);
  EXPECT_EQ(rig.tactors.lines_on(), 0);
  EXPECT_GT(rig.Edges().size(), 200u);
}

TEST(Scheduler, StopTurnsEverythingOffAndForgetsPendingCues) {
  Rig rig;
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kLeft), 0));
  rig.RunTo(0, 10'000);
  ASSERT_EQ(rig.tactors.lines_on(), 1);
  ASSERT_TRUE(rig.scheduler.Submit(Guidance(kUp), 20'000));
  rig.scheduler.Stop(15'000);
  EXPECT_EQ(rig.tactors.lines_on(), 0);
  EXPECT_EQ(rig.Edges().back(), (Edge{15'000, kLeft, false}));
  rig.RunTo(15'000, 1'000'000);
  EXPECT_EQ(rig.tactors.lines_on(), 0);
  EXPECT_EQ(rig.Edges().size(), 2u);
}

class FailingOutput final : public drivers::TactorOutput {
 public:
  bool Set(int line, bool on, int64_t) override {
    level[line] = on;
    return !on;  // every on-write "fails" (but may have gone through: drive it off again)
  }
  bool AllOff(int64_t) override {
    ++all_off_calls;
    level = {};
    return true;
  }
  std::array<bool, 4> level{};
  int all_off_calls = 0;
};

// A GPIO chip that stops answering: while `down`, every write is refused and the lines keep
// the level they had (the worst case: a line stuck on).
class DeadOutput final : public drivers::TactorOutput {
 public:
  bool Set(int line, bool on, int64_t t_us) override {
    if (down) return false;
    if (level[line] != on) edges.push_back({t_us, static_cast<uint8_t>(line), on});
    level[line] = on;
    return true;
  }
  bool AllOff(int64_t t_us) override {
    ++all_off_calls;
    if (down) return false;
    for (int line = 0; line < 4; ++line) (void)Set(line, false, t_us);
    return true;
  }
  bool down = false;
  std::array<bool, 4> level{};
  std::vector<Edge> edges;
  int all_off_calls = 0;
};

TEST(Scheduler, AFailedWriteDrivesAllLinesOffAndIsCounted) {
  FailingOutput out;
  Scheduler scheduler(out, kMaxOnUs);
  ASSERT_TRUE(scheduler.Submit(Guidance(kDown), 0));
  (void)scheduler.Advance(0, true);
  EXPECT_EQ(scheduler.counters().write_failures, 1u);
  EXPECT_EQ(out.all_off_calls, 1);
  EXPECT_EQ(out.level, (std::array<bool, 4>{}));
}

TEST(Scheduler, AnOutputThatStopsAnsweringIsRetriedEveryAdvanceAndNothingPlaysUntilItDoes) {
  DeadOutput out;
  Scheduler scheduler(out, kMaxOnUs);
  ASSERT_TRUE(scheduler.Submit(Guidance(kDown), 0));
  (void)scheduler.Advance(0, true);
  ASSERT_TRUE(out.level[kDown]);

  out.down = true;  // mid-pulse: the off edge at 90 ms is refused, the line stays on
  (void)scheduler.Advance(90'000, true);
  EXPECT_FALSE(scheduler.output_ok());
  EXPECT_EQ(scheduler.counters().output_faults, 1u);
  for (int64_t t = 91'000; t <= 95'000; t += 1'000) {
    ASSERT_TRUE(scheduler.Submit(Guidance(kUp), t));
    EXPECT_EQ(scheduler.Advance(t, true), Scheduler::kIdle) << "nothing to play while down";
  }
  EXPECT_EQ(out.all_off_calls, 1 + 5) << "the all-off after the refused edge, then one per wake";
  EXPECT_EQ(scheduler.counters().dropped, 5u);
  EXPECT_EQ(scheduler.counters().started, 1u);

  out.down = false;  // the chip answers: the first wake drives every line off
  (void)scheduler.Advance(96'000, true);
  EXPECT_TRUE(scheduler.output_ok());
  EXPECT_EQ(out.level, (std::array<bool, 4>{}));
  EXPECT_EQ(out.edges.back(), (Edge{96'000, kDown, false}));
  // and cues play again
  ASSERT_TRUE(scheduler.Submit(Guidance(kLeft), 100'000));
  (void)scheduler.Advance(100'000, true);
  EXPECT_TRUE(out.level[kLeft]);
  EXPECT_EQ(scheduler.counters().output_faults, 1u) << "one episode";
}

TEST(Scheduler, AStopWhileTheOutputIsDownKeepsRetrying) {
  DeadOutput out;
  Scheduler scheduler(out, kMaxOnUs);
  out.down = true;
  scheduler.Stop(0);
  EXPECT_FALSE(scheduler.output_ok());
  out.down = false;
  (void)scheduler.Advance(1'000, true);
  EXPECT_TRUE(scheduler.output_ok());
  EXPECT_EQ(out.all_off_calls, 2);
}

TEST(Scheduler, AFullQueueRefusesInsteadOfBlocking) {
  Rig rig;
  int accepted = 0;
  for (int i = 0; i < 100; ++i) accepted += rig.scheduler.Submit(Guidance(kUp), i);
  EXPECT_EQ(accepted, 16);
  EXPECT_EQ(rig.scheduler.counters().queue_full, 84u);
}

}  // namespace
}  // namespace fs::firmware
