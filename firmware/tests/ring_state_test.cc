// The ring's own states on a fake clock: the vocabulary (distinct from every cue the policy
// plays), when each pattern is said, pause, mode and repeat, and the patterns through the real
// scheduler (precedence, the silence of a camera stall).
#include "fs/firmware/ring_state.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "fs/drivers/tactors.h"
#include "fs/firmware/config.h"
#include "fs/firmware/pulse_stats.h"
#include "fs/firmware/scheduler.h"

namespace fs::firmware {
namespace {

constexpr int kUp = LineOf(Tactor::kUp), kDown = LineOf(Tactor::kDown);
constexpr int kLostMs = 600;

StateParams Params(bool tool_events = false) {
  StateParams p = Resolved({}, /*guidance_pulse_ms=*/90, /*max_on_ms=*/250);
  p.tool_events = tool_events;
  return p;
}

// The cues of a step, in order.
std::vector<Cue> CuesOf(const Outgoing& out) {
  std::vector<Cue> cues;
  for (const Pattern& p : out.list()) cues.push_back(static_cast<Cue>(p.cue));
  return cues;
}

Decision Guide(Cue direction) {
  Decision d;
  d.cue = direction;
  d.pattern = Pattern::Sequence({LineOf(direction)}, 90'000, 50'000, CuePriority::kGuidance,
                                static_cast<uint8_t>(direction));
  d.standing = direction;
  return d;
}

// A frame on which the policy cues nothing new but still stands by `direction`.
Decision Standing(Cue direction) {
  Decision d;
  d.standing = direction;
  return d;
}

TEST(StateVocabulary, EveryPatternIsLongAndUnlikeAnyOther) {
  const StateParams p = Params();
  EXPECT_EQ(p.pulse_ms, 200);  // twice the 90 ms guidance pulse would be 180: at least 200
  std::set<std::vector<int8_t>> seen;
  for (Cue c : kStateCues) {
    const Pattern pattern = StatePattern(c, p);
    ASSERT_GE(pattern.count, 2) << CueName(c);
    EXPECT_EQ(pattern.priority, CuePriority::kState) << CueName(c);
    std::vector<int8_t> lines;
    for (int i = 0; i < pattern.count; ++i) {
      // Longer than every pattern the policy plays: guidance and sequences 90 ms, alert 40 ms.
      EXPECT_EQ(pattern.steps[static_cast<size_t>(i)].on_us, 200'000u) << CueName(c);
      lines.push_back(pattern.steps[static_cast<size_t>(i)].line);
    }
    EXPECT_TRUE(seen.insert(lines).second) << CueName(c) << " has the lines of another pattern";
    EXPECT_TRUE(IsStateCue(c));
  }
  EXPECT_EQ(seen.size(), kStateCues.size());
  for (Cue c : {Cue::kUp, Cue::kOutOfView, Cue::kMiss, Cue::kBump, Cue::kRollLeft}) {
    EXPECT_FALSE(IsStateCue(c)) << CueName(c);
  }
}

TEST(StateVocabulary, TheDefaultPulseFollowsTheWearersGuidancePulse) {
  EXPECT_EQ(Resolved({}, 120, 250).pulse_ms, 240);
  EXPECT_EQ(Resolved({}, 150, 250).pulse_ms, 250);  // capped by tactors.max_on_ms
  StateParams fixed;
  fixed.pulse_ms = 180;
  EXPECT_EQ(Resolved(fixed, 90, 250).pulse_ms, 180);
}

TEST(StateVocabulary, ConfigRefusesStatePulsesThatFeelLikeGuidance) {
  Config c;
  c.state.pulse_ms = 120;  // 1.33x the 90 ms guidance pulse
  const Status s = Validate(c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("state.pulse_ms"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("raise state.pulse_ms"), std::string::npos) << s.message();
  c.state.pulse_ms = 0;
  c.guidance.pulse_ms = 200;  // auto would be 250 (the cap): 1.25x
  EXPECT_EQ(Validate(c).code(), StatusCode::kInvalidArgument);
  c.guidance.pulse_ms = 150;  // auto 250: 1.67x
  EXPECT_TRUE(Validate(c).ok()) << Validate(c).message();
}

TEST(RingState, ReadyOnTheFirstFrameOnly) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  EXPECT_EQ(CuesOf(ring.OnFrame({}, false, 0)), std::vector<Cue>{Cue::kReady});
  EXPECT_TRUE(CuesOf(ring.OnFrame({}, false, 33'000)).empty());
  // ready lasts 2 x (200 + 150) ms: a cue after it plays at once.
  EXPECT_EQ(CuesOf(ring.OnFrame(Guide(Cue::kUp), false, 700'000)), std::vector<Cue>{Cue::kUp});
}

TEST(RingState, ACueDecidedWhileAStatePatternPlaysWaitsForItsEnd) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  EXPECT_EQ(CuesOf(ring.OnFrame(Guide(Cue::kUp), false, 0)), std::vector<Cue>{Cue::kReady});
  EXPECT_TRUE(CuesOf(ring.OnFrame(Guide(Cue::kLeft), false, 300'000)).empty());
  EXPECT_TRUE(CuesOf(ring.OnFrame(Standing(Cue::kLeft), false, 699'000)).empty());
  // The newest one, once ready has played (the policy would not repeat it for 500 ms).
  EXPECT_EQ(CuesOf(ring.OnFrame(Standing(Cue::kLeft), false, 700'000)),
            std::vector<Cue>{Cue::kLeft});
  EXPECT_TRUE(CuesOf(ring.OnFrame(Standing(Cue::kLeft), false, 733'000)).empty());
}

TEST(RingState, AHeldBackDirectionThePolicyNoLongerStandsByIsDropped) {
  // The target swung from above the tip to its left while ready played: "up" at its end would
  // send the hand the wrong way.
  RingState ring(Params(), Mode::kTool, kLostMs);
  EXPECT_EQ(CuesOf(ring.OnFrame({}, false, 0)), std::vector<Cue>{Cue::kReady});
  EXPECT_TRUE(CuesOf(ring.OnFrame(Guide(Cue::kUp), false, 300'000)).empty());
  EXPECT_TRUE(CuesOf(ring.OnFrame(Standing(Cue::kUp), false, 600'000)).empty());
  EXPECT_TRUE(CuesOf(ring.OnFrame({}, false, 666'000)).empty());  // not sure of "left" yet
  EXPECT_TRUE(CuesOf(ring.OnFrame({}, false, 700'000)).empty());  // ready's end: no "up"
  // The policy's own cue of the new direction plays at once.
  EXPECT_EQ(CuesOf(ring.OnFrame(Guide(Cue::kLeft), false, 733'000)), std::vector<Cue>{Cue::kLeft});
}

TEST(RingState, AHeldBackContactSequencePlaysWhateverThePolicyStandsByNow) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  EXPECT_EQ(CuesOf(ring.OnFrame({}, false, 0)), std::vector<Cue>{Cue::kReady});
  Decision miss;
  miss.cue = Cue::kMiss;
  miss.pattern = Pattern::Sequence({kUp, kDown}, 90'000, 50'000, CuePriority::kCorrective,
                                   static_cast<uint8_t>(Cue::kMiss));
  EXPECT_TRUE(CuesOf(ring.OnFrame(miss, false, 300'000)).empty());
  EXPECT_TRUE(CuesOf(ring.OnFrame({}, false, 666'000)).empty());
  EXPECT_EQ(CuesOf(ring.OnFrame({}, false, 700'000)), std::vector<Cue>{Cue::kMiss});
}

TEST(RingState, AHiccupOnlySilencesButALossIsSaidAndRepeated) {
  StateParams p = Params();
  p.lost_after_ms = 1000;
  p.lost_repeat_ms = 10'000;
  RingState ring(p, Mode::kTool, kLostMs);
  (void)ring.OnFrame({}, false, 0);
  // Frames stop after 1 s: nothing for the first second of the episode.
  EXPECT_TRUE(CuesOf(ring.OnNoFrame(1'100'000, 1'000'000)).empty());
  EXPECT_TRUE(CuesOf(ring.OnNoFrame(1'999'000, 1'000'000)).empty());
  EXPECT_FALSE(ring.camera_lost());
  EXPECT_EQ(CuesOf(ring.OnNoFrame(2'000'000, 1'000'000)), std::vector<Cue>{Cue::kCameraLost});
  EXPECT_TRUE(ring.camera_lost());
  EXPECT_TRUE(CuesOf(ring.OnNoFrame(11'999'000, 1'000'000)).empty());
  EXPECT_EQ(CuesOf(ring.OnNoFrame(12'000'000, 1'000'000)), std::vector<Cue>{Cue::kCameraLost});
  // Frames again: camera_back, and the frame's own cue waits (the state pattern pre-empts it).
  EXPECT_EQ(CuesOf(ring.OnFrame(Guide(Cue::kLeft), false, 13'000'000)),
            std::vector<Cue>{Cue::kCameraBack});
  EXPECT_EQ(CuesOf(ring.OnFrame(Standing(Cue::kLeft), false, 13'700'000)),
            std::vector<Cue>{Cue::kLeft});
}

TEST(RingState, AHiccupThatEndsBeforeTheLostTimeSaysNothingAfterwards) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  (void)ring.OnFrame({}, false, 0);
  EXPECT_TRUE(CuesOf(ring.OnNoFrame(500'000, 400'000)).empty());
  EXPECT_TRUE(CuesOf(ring.OnFrame({}, false, 600'000)).empty());  // no camera_back
}

TEST(RingState, NoCameraAtStartThenReadyWhenItComes) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  // The wait for a camera calls with "since" far enough back: camera_lost at once.
  EXPECT_EQ(CuesOf(ring.OnNoFrame(0, -1'000'000)), std::vector<Cue>{Cue::kCameraLost});
  // The ring was never ready, so the first frame is ready, not camera_back.
  EXPECT_EQ(CuesOf(ring.OnFrame({}, false, 4'000'000)), std::vector<Cue>{Cue::kReady});
}

TEST(RingState, PauseSilencesEveryCueButItsOwnStates) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  (void)ring.OnFrame({}, false, 0);
  EXPECT_EQ(CuesOf(ring.OnCommand(Command::kPauseToggle, 100'000)),
            std::vector<Cue>{Cue::kPaused});
  EXPECT_TRUE(ring.paused());
  // Long after the paused pattern has played (700 ms), still no cue.
  EXPECT_TRUE(CuesOf(ring.OnFrame(Guide(Cue::kUp), true, 1'000'000)).empty());
  EXPECT_TRUE(CuesOf(ring.OnFrame({}, true, 1'100'000)).empty()) << "nothing kept for later";
  Decision alert;
  alert.cue = Cue::kOutOfView;
  alert.pattern = Pattern::Sequence({kUp, kDown}, 40'000, 30'000, CuePriority::kAlert,
                                    static_cast<uint8_t>(Cue::kOutOfView));
  EXPECT_TRUE(CuesOf(ring.OnFrame(alert, true, 1'200'000)).empty());
  // The camera is still reported while paused.
  EXPECT_EQ(CuesOf(ring.OnNoFrame(2'000'000, 0)), std::vector<Cue>{Cue::kCameraLost});
  // "Repeat" while paused is answered with paused, not with a cue.
  EXPECT_EQ(CuesOf(ring.OnCommand(Command::kRepeat, 2'100'000)), std::vector<Cue>{Cue::kPaused});
  EXPECT_EQ(CuesOf(ring.OnCommand(Command::kPauseToggle, 2'200'000)),
            std::vector<Cue>{Cue::kResumed});
  EXPECT_FALSE(ring.paused());
  EXPECT_EQ(CuesOf(ring.OnFrame(Guide(Cue::kUp), true, 3'000'000)),
            (std::vector<Cue>{Cue::kCameraBack}));
  EXPECT_EQ(CuesOf(ring.OnFrame(Guide(Cue::kUp), true, 3'700'000)), std::vector<Cue>{Cue::kUp});
}

TEST(RingState, RepeatPlaysTheLastCueAgainAndBeforeAnyCueTheMode) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  (void)ring.OnFrame({}, false, 0);
  EXPECT_EQ(CuesOf(ring.OnCommand(Command::kRepeat, 10'000)), std::vector<Cue>{Cue::kModeTool});
  (void)ring.OnFrame({}, true, 720'000);
  (void)ring.OnFrame(Guide(Cue::kRight), true, 733'000);
  (void)ring.OnFrame({}, true, 766'000);
  const Outgoing again = ring.OnCommand(Command::kRepeat, 800'000);
  ASSERT_EQ(CuesOf(again), std::vector<Cue>{Cue::kRight});
  EXPECT_EQ(again.list()[0].priority, CuePriority::kGuidance);
  EXPECT_EQ(again.state, Cue::kNone);
}

TEST(RingState, ModeToggleSaysTheNewModeAndForgetsTheOldModesCue) {
  RingState ring(Params(), Mode::kTool, kLostMs);
  (void)ring.OnFrame(Guide(Cue::kDown), true, 0);
  EXPECT_EQ(CuesOf(ring.OnCommand(Command::kModeToggle, 50'000)),
            std::vector<Cue>{Cue::kModeReach});
  EXPECT_EQ(ring.mode(), Mode::kReach);
  // The tool-mode "down" means nothing for the finger: repeat says the mode instead.
  EXPECT_EQ(CuesOf(ring.OnCommand(Command::kRepeat, 60'000)), std::vector<Cue>{Cue::kModeReach});
  EXPECT_EQ(CuesOf(ring.OnCommand(Command::kModeToggle, 70'000)),
            std::vector<Cue>{Cue::kModeTool});
  EXPECT_EQ(ring.mode(), Mode::kTool);
}

TEST(RingState, ToolEventsAreOptInAndDebounced) {
  RingState quiet(Params(false), Mode::kTool, kLostMs);
  RingState ring(Params(true), Mode::kTool, kLostMs);
  std::vector<Cue> said, said_quiet;
  int64_t t = 0;
  const auto frame = [&](bool tool) {
    for (Cue c : CuesOf(ring.OnFrame({}, tool, t))) said.push_back(c);
    for (Cue c : CuesOf(quiet.OnFrame({}, tool, t))) said_quiet.push_back(c);
    t += 33'333;
  };
  for (int i = 0; i < 22; ++i) frame(false);       // ready, and its 700 ms
  frame(true), frame(false), frame(true);          // a flicker: not found
  frame(true), frame(true), frame(true);           // three in a row: found
  for (int i = 0; i < 10; ++i) frame(false);       // 333 ms out of view: not yet lost
  frame(true);                                     // back before lost_ms: nothing
  for (int i = 0; i < 20; ++i) frame(false);       // 667 ms: lost
  EXPECT_EQ(said, (std::vector<Cue>{Cue::kReady, Cue::kToolFound, Cue::kToolLost}));
  EXPECT_EQ(said_quiet, std::vector<Cue>{Cue::kReady});
  // The tool arrives while ready plays (700 ms): tool_found waits for its end, it never cuts it.
  RingState early(Params(true), Mode::kTool, kLostMs);
  EXPECT_EQ(CuesOf(early.OnFrame({}, true, 0)), std::vector<Cue>{Cue::kReady});
  for (int64_t at = 33'333; at < 700'000; at += 33'333) {
    EXPECT_TRUE(CuesOf(early.OnFrame({}, true, at)).empty()) << at;
  }
  EXPECT_EQ(CuesOf(early.OnFrame({}, true, 700'000)), std::vector<Cue>{Cue::kToolFound});
  // Nor a command's answer: a mode switch with the tool in view says the mode, then the tool.
  EXPECT_EQ(CuesOf(early.OnCommand(Command::kModeToggle, 2'000'000)),
            std::vector<Cue>{Cue::kModeReach});
  EXPECT_EQ(CuesOf(early.OnCommand(Command::kModeToggle, 2'100'000)),
            std::vector<Cue>{Cue::kModeTool});
  EXPECT_TRUE(CuesOf(early.OnFrame({}, true, 2'133'000)).empty());
  EXPECT_EQ(CuesOf(early.OnFrame({}, true, 2'800'000)), std::vector<Cue>{Cue::kToolFound});
}

TEST(RingState, CommandsAreNamedForTheBenchAndTheButton) {
  EXPECT_EQ(CommandForPress("short"), Command::kPauseToggle);
  EXPECT_EQ(CommandForPress("long"), Command::kModeToggle);
  EXPECT_EQ(CommandForPress("double"), Command::kRepeat);
  EXPECT_FALSE(CommandForPress("triple").has_value());
}

// --- through the scheduler ------------------------------------------------------------------

struct Rig {
  std::vector<drivers::Edge> storage = std::vector<drivers::Edge>(256);
  drivers::RecordingTactors tactors{storage};
  Scheduler scheduler{tactors, 250'000};
  void RunTo(int64_t until, int64_t from = 0) {
    for (int64_t t = from; t <= until;) {
      const int64_t next = scheduler.Advance(t, true);
      if (next == Scheduler::kIdle || next > until) break;
      t = next;
    }
    (void)scheduler.Advance(until, true);
  }
};

TEST(StatePatterns, PreemptEverySequenceAndAlertAndWhatArrivesDuringThemWaits) {
  Rig rig;
  const StateParams p = Params();
  const Pattern alert = Pattern::Sequence({kUp, kDown, kUp, kDown}, 40'000, 30'000,
                                          CuePriority::kAlert, static_cast<uint8_t>(Cue::kOutOfView));
  ASSERT_TRUE(rig.scheduler.Submit(alert, 0));
  ASSERT_TRUE(rig.scheduler.Submit(StatePattern(Cue::kCameraLost, p), 50'000));
  ASSERT_TRUE(rig.scheduler.Submit(alert, 100'000));  // waits: the state pattern plays on
  rig.RunTo(2'000'000);
  const std::vector<drivers::Edge> e(rig.tactors.edges().begin(), rig.tactors.edges().end());
  // up 0-40 ms of the alert, then down x3 at 200 ms each from 50 ms (with 150 ms gaps, the
  // pattern ends at 1100 ms), then the second alert whole.
  ASSERT_EQ(e.size(), 16u);
  EXPECT_EQ(e[2], (drivers::Edge{50'000, static_cast<uint8_t>(kDown), true}));
  EXPECT_EQ(e[3], (drivers::Edge{250'000, static_cast<uint8_t>(kDown), false}));
  EXPECT_EQ(e[7], (drivers::Edge{950'000, static_cast<uint8_t>(kDown), false}));
  EXPECT_EQ(e[8], (drivers::Edge{1'100'000, static_cast<uint8_t>(kUp), true}));
  EXPECT_EQ(rig.scheduler.counters().dropped, 0u);
  EXPECT_EQ(rig.scheduler.counters().deferred, 1u);
  EXPECT_EQ(rig.scheduler.counters().preempted, 1u);
}

TEST(StatePatterns, SurviveTheSilenceOfACameraStall) {
  const StateParams p = Params();
  // Queued just before the silence is served: the guidance goes, camera_lost plays.
  {
    Rig rig;
    ASSERT_TRUE(rig.scheduler.Submit(Pattern::Sequence({kUp}, 90'000, 50'000,
                                                       CuePriority::kGuidance, 1),
                                     0));
    (void)rig.scheduler.Advance(0, true);  // the up pulse is on
    ASSERT_TRUE(rig.scheduler.Submit(Pattern::Sequence({kUp}, 90'000, 50'000,
                                                       CuePriority::kGuidance, 1),
                                     10'000));
    ASSERT_TRUE(rig.scheduler.Submit(StatePattern(Cue::kCameraLost, p), 10'000));
    rig.scheduler.Silence(10'000);
    EXPECT_FALSE(rig.tactors.level(kUp));
    EXPECT_EQ(rig.scheduler.line_on(), -1);
    EXPECT_TRUE(rig.scheduler.active());
    rig.RunTo(2'000'000);
    int down_pulses = 0, up_pulses = 0;
    for (const drivers::Edge& e : rig.tactors.edges()) {
      if (e.on) (e.line == kDown ? down_pulses : up_pulses) += 1;
    }
    EXPECT_EQ(down_pulses, 3);
    EXPECT_EQ(up_pulses, 1);  // only the pulse that was on before the silence
  }
  // Already playing when the silence is served: it plays on, whole.
  {
    Rig rig;
    ASSERT_TRUE(rig.scheduler.Submit(StatePattern(Cue::kCameraLost, p), 0));
    (void)rig.scheduler.Advance(0, true);
    rig.scheduler.Silence(5'000);
    rig.RunTo(2'000'000);
    EXPECT_EQ(rig.tactors.edges().size(), 6u);
  }
}

TEST(StatePatterns, TheStartLogNamesWhatPlayed) {
  Rig rig;
  std::vector<PatternStart> log(4);
  rig.scheduler.set_start_log(log);
  ASSERT_TRUE(rig.scheduler.Submit(StatePattern(Cue::kReady, Params()), 0));
  rig.RunTo(999'000);  // ready has played (700 ms) when the cue comes
  ASSERT_TRUE(rig.scheduler.Submit(
      Pattern::Sequence({kUp}, 90'000, 50'000, CuePriority::kGuidance,
                        static_cast<uint8_t>(Cue::kUp)),
      1'000'000));
  rig.RunTo(2'000'000, 999'000);
  ASSERT_EQ(rig.scheduler.starts().size(), 2u);
  EXPECT_EQ(static_cast<Cue>(rig.scheduler.starts()[0].cue), Cue::kReady);
  EXPECT_EQ(rig.scheduler.starts()[1].t_us, 1'000'000);
  EXPECT_EQ(static_cast<Cue>(rig.scheduler.starts()[1].cue), Cue::kUp);
  // What each asked of the lines, for the pulse statistics: the step's on time and the length.
  const Pattern ready = StatePattern(Cue::kReady, Params());
  EXPECT_EQ(rig.scheduler.starts()[0].on_us, ready.steps[0].on_us);
  EXPECT_EQ(rig.scheduler.starts()[0].duration_us, ready.DurationUs());
  EXPECT_EQ(rig.scheduler.starts()[1].on_us, 90'000u);
  EXPECT_EQ(rig.scheduler.starts()[1].duration_us, 140'000u);
  const PulseStats st = MeasurePulses(rig.tactors.edges(), rig.scheduler.starts());
  EXPECT_EQ(st.pulses, ready.count + 1);
  EXPECT_EQ(st.unattributed, 0);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 0.0);  // on the fake clock every pulse is exact
}

// A step longer than the cap is cut to it (the safety rule): the log says what was asked after
// the cap, so the cut pulse is not an error.
TEST(StatePatterns, TheStartLogAsksNoMoreThanTheCap) {
  Rig rig;  // max on 250 ms
  std::vector<PatternStart> log(2);
  rig.scheduler.set_start_log(log);
  ASSERT_TRUE(rig.scheduler.Submit(
      Pattern::Sequence({kUp}, 400'000, 50'000, CuePriority::kGuidance,
                        static_cast<uint8_t>(Cue::kUp)),
      0));
  rig.RunTo(1'000'000);
  ASSERT_EQ(rig.scheduler.starts().size(), 1u);
  EXPECT_EQ(rig.scheduler.starts()[0].on_us, 250'000u);
  const PulseStats st = MeasurePulses(rig.tactors.edges(), rig.scheduler.starts());
  EXPECT_EQ(st.pulses, 1);
  EXPECT_DOUBLE_EQ(st.median_ms, 250.0);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 0.0);
}

}  // namespace
}  // namespace fs::firmware
