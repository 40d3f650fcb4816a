// The guidance policy and the contact classifier on hand-made inputs with known answers.
#include "fs/firmware/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace fs::firmware {
namespace {

constexpr int64_t kFrameUs = 33'333;
constexpr int kUp = LineOf(Tactor::kUp), kRight = LineOf(Tactor::kRight),
              kDown = LineOf(Tactor::kDown), kLeft = LineOf(Tactor::kLeft);

vision::FrameAnalysis Seen(int tip_x, int tip_y, double target_x, double target_y, int area = 800) {
  vision::FrameAnalysis a;
  a.tool.state = vision::ToolState::kTracking;
  a.tool.tip = {tip_x, tip_y};
  a.target.found = true;
  a.target.x = target_x;
  a.target.y = target_y;
  a.target.area = area;
  return a;
}

std::vector<int> Lines(const Pattern& p) {
  std::vector<int> lines;
  for (int i = 0; i < p.count; ++i) lines.push_back(p.steps[i].line);
  return lines;
}

Decision Step(Policy& policy, const vision::FrameAnalysis& a, int64_t t) {
  return policy.Update(a, {}, false, t);
}

// Most cases here are about one frame's geometry: a cue at once, without the frames in a row
// that confirm a new tip and a new direction (tested on their own below).
GuidanceParams AtOnce() {
  GuidanceParams g;
  g.confirm_frames = 1;
  return g;
}

TEST(Policy, FiresOnlyTheDominantAxis) {
  Policy policy(AtOnce(), {}, Hand::kRight, 640, 480);
  const Decision d = Step(policy, Seen(300, 200, 400, 400), 0);  // e = (100, 200)
  EXPECT_EQ(d.cue, Cue::kDown);
  EXPECT_EQ(Lines(d.pattern), (std::vector<int>{kDown}));
  EXPECT_EQ(d.pattern.steps[0].on_us, 90'000u);
  EXPECT_EQ(d.pattern.priority, CuePriority::kGuidance);
}

TEST(Policy, EachDirectionMapsToItsTactor) {
  const std::pair<std::pair<double, double>, Cue> cases[] = {{{0, -100}, Cue::kUp},
                                                             {{100, 0}, Cue::kRight},
                                                             {{0, 100}, Cue::kDown},
                                                             {{-100, 0}, Cue::kLeft}};
  for (const auto& [e, cue] : cases) {
    Policy policy(AtOnce(), {}, Hand::kRight, 640, 480);
    EXPECT_EQ(Step(policy, Seen(320, 240, 320 + e.first, 240 + e.second), 0).cue, cue);
  }
}

TEST(Policy, InsideTheOnTargetRadiusSaysNothing) {
  Policy policy({}, {}, Hand::kRight, 640, 480);
  EXPECT_EQ(Step(policy, Seen(320, 240, 330, 250), 0).cue, Cue::kNone);
}

TEST(Policy, ANewTipIsCuedOnlyAfterItWasSeenOnConfirmFramesInARow) {
  Policy policy({}, {}, Hand::kRight, 640, 480);  // confirm_frames = 3
  std::vector<Cue> cues;
  for (int f = 0; f < 4; ++f)
    cues.push_back(Step(policy, Seen(300, 200, 500, 200), f * kFrameUs).cue);
  EXPECT_EQ(cues, (std::vector<Cue>{Cue::kNone, Cue::kNone, Cue::kRight, Cue::kNone}));
}

TEST(Policy, ATipSeenOnceAndThenHeldNeverCues) {
  // A plate's edge that passes the stationary test on one frame: the tracker holds it for
  // seconds, but it was never confirmed.
  Policy policy({}, {}, Hand::kRight, 640, 480);
  vision::FrameAnalysis held = Seen(300, 200, 500, 200);
  held.tool.state = vision::ToolState::kHeld;
  int cues = Step(policy, Seen(300, 200, 500, 200), 0).cue != Cue::kNone;
  for (int f = 1; f < 60; ++f) cues += Step(policy, held, f * kFrameUs).cue != Cue::kNone;
  EXPECT_EQ(cues, 0);
  // Confirmed first, then held: the held tip is as sure as the one it holds.
  Policy other({}, {}, Hand::kRight, 640, 480);
  cues = 0;
  for (int f = 0; f < 3; ++f)
    cues += Step(other, Seen(300, 200, 500, 200), f * kFrameUs).cue != Cue::kNone;
  for (int f = 3; f < 60; ++f) cues += Step(other, held, f * kFrameUs).cue != Cue::kNone;
  EXPECT_GE(cues, 3);
}

TEST(Policy, ATipThatJumpsEveryFrameIsNeverConfirmed) {
  Policy policy({}, {}, Hand::kRight, 640, 480);
  int cues = 0;
  for (int f = 0; f < 60; ++f) {
    const int x = f % 2 == 0 ? 100 : 300;  // 200 px apart: two things, not one tip moving
    cues += Step(policy, Seen(x, 300, 500, 100), f * kFrameUs).cue != Cue::kNone;
  }
  EXPECT_EQ(cues, 0);
}

TEST(Policy, ADirectionThatOneFrameSaysIsNotCued) {
  Policy policy({}, {}, Hand::kRight, 640, 480);
  for (int f = 0; f < 3; ++f) (void)Step(policy, Seen(300, 200, 500, 200), f * kFrameUs);  // right
  // One frame puts the target above (a red fleck taken for it), then it is back on the right.
  EXPECT_EQ(Step(policy, Seen(300, 200, 300, 0), 3 * kFrameUs).cue, Cue::kNone);
  EXPECT_EQ(Step(policy, Seen(300, 200, 500, 200), 4 * kFrameUs).cue, Cue::kNone);
  // Up on three frames in a row: now it is said.
  std::vector<Cue> cues;
  for (int f = 5; f < 8; ++f)
    cues.push_back(Step(policy, Seen(300, 200, 300, 0), f * kFrameUs).cue);
  EXPECT_EQ(cues, (std::vector<Cue>{Cue::kNone, Cue::kNone, Cue::kUp}));
}

TEST(Policy, StandsByADirectionOnlyOnceItWouldCueIt) {
  // What a cue held back while "ready" plays is checked against (RingState).
  Policy policy({}, {}, Hand::kRight, 640, 480);  // confirm_frames = 3
  std::vector<Cue> standing;
  for (int f = 0; f < 5; ++f)
    standing.push_back(Step(policy, Seen(300, 200, 500, 200), f * kFrameUs).standing);
  // Not while the tip is new; from the cue on, also on the frames that repeat nothing.
  EXPECT_EQ(standing,
            (std::vector<Cue>{Cue::kNone, Cue::kNone, Cue::kRight, Cue::kRight, Cue::kRight}));
  // The target swings above: not "right" any more, and not "up" until that is confirmed.
  EXPECT_EQ(Step(policy, Seen(300, 200, 300, 0), 5 * kFrameUs).standing, Cue::kNone);
  // On target: none.
  EXPECT_EQ(Step(policy, Seen(300, 200, 305, 205), 6 * kFrameUs).standing, Cue::kNone);
}

TEST(Policy, HysteresisKeepsTheAxisWhenTheErrorIsDiagonal) {
  Policy policy(AtOnce(), {}, Hand::kRight, 640, 480);
  EXPECT_EQ(Step(policy, Seen(300, 200, 400, 290), 0).cue, Cue::kRight);  // (100, 90)
  // (100, 110): y is larger but not 1.3 times larger: stay on x (repeat after the period).
  EXPECT_EQ(Step(policy, Seen(300, 200, 400, 310), 600'000).cue, Cue::kRight);
  // (100, 140): now y wins.
  EXPECT_EQ(Step(policy, Seen(300, 200, 400, 340), 1'200'000).cue, Cue::kDown);
}

TEST(Policy, RepeatsAtThePeriodWhileTheErrorPersists) {
  GuidanceParams g;
  g.repeat_ms = 500;
  Policy policy(g, {}, Hand::kRight, 640, 480);
  int cues = 0;
  for (int f = 0; f < 60; ++f)
    cues += Step(policy, Seen(300, 200, 500, 200), f * kFrameUs).cue != Cue::kNone;
  EXPECT_EQ(cues, 4);  // t = 0, 0.5, 1.0, 1.5 s within 2 s (frames are 33.3 ms apart)
}

TEST(Policy, ProximityBandsRepeatFasterWhenNear) {
  GuidanceParams g;
  g.proximity = true;
  g.repeat_ms = 800;
  auto count = [&](int area) {
    Policy policy(g, {}, Hand::kRight, 640, 480);
    int cues = 0;
    for (int f = 0; f < 48; ++f) {
      cues += Step(policy, Seen(300, 200, 500, 200, area), f * kFrameUs).cue != Cue::kNone;
    }
    return cues;
  };
  EXPECT_EQ(count(500), 2);   // far: every 800 ms over 1.6 s
  EXPECT_EQ(count(4000), 4);  // mid: every 400 ms
  // near: every 200 ms; 200 ms is 5.99994 frames, so a cue every 7th frame over 48 frames.
  EXPECT_EQ(count(20000), 7);
}

TEST(Policy, MountingRotationTurnsTheErrorIntoTheRingFrame) {
  const std::pair<int, Cue> cases[] = {
      {0, Cue::kRight}, {90, Cue::kDown}, {180, Cue::kLeft}, {270, Cue::kUp}};
  for (const auto& [rotation, cue] : cases) {
    GuidanceParams g = AtOnce();
    g.rotation = rotation;
    Policy policy(g, {}, Hand::kRight, 640, 480);
    EXPECT_EQ(Step(policy, Seen(300, 240, 420, 240), 0).cue, cue) << rotation;
  }
  GuidanceParams g = AtOnce();
  g.mirror = true;
  Policy mirrored(g, {}, Hand::kRight, 640, 480);
  EXPECT_EQ(Step(mirrored, Seen(300, 240, 420, 240), 0).cue, Cue::kLeft);
}

TEST(Policy, ReachModeGuidesTheAimPointWithTheWearersOffset) {
  GuidanceParams g = AtOnce();
  g.mode = Mode::kReach;
  g.aim_dx = 40;
  Policy policy(g, {}, Hand::kRight, 640, 480);
  vision::FrameAnalysis a = Seen(0, 0, 300, 240);
  a.tool.state = vision::ToolState::kNone;        // no tool needed in reach mode
  EXPECT_EQ(Step(policy, a, 0).cue, Cue::kLeft);  // aim point (360, 240) is right of the target
  EXPECT_EQ(policy.Reference(a), (vision::Point{360, 240}));
}

TEST(Policy, OutOfViewAlertAfterLostMsAndThenAtItsRepeatPeriod) {
  GuidanceParams g = AtOnce();
  g.lost_ms = 600;
  g.alert_repeat_ms = 1500;
  Policy policy(g, {}, Hand::kRight, 640, 480);
  ASSERT_NE(Step(policy, Seen(300, 200, 500, 200), 0).cue, Cue::kNone);
  vision::FrameAnalysis lost = Seen(300, 200, 0, 0);
  lost.target.found = false;
  std::vector<int64_t> alerts;
  for (int f = 1; f < 120; ++f) {
    const Decision d = Step(policy, lost, f * kFrameUs);
    if (d.cue == Cue::kOutOfView) {
      alerts.push_back(f * kFrameUs);
      EXPECT_EQ(d.pattern.priority, CuePriority::kAlert);
      EXPECT_EQ(Lines(d.pattern), (std::vector<int>{kUp, kDown, kUp, kDown}));
    } else {
      EXPECT_EQ(d.cue, Cue::kNone);
    }
  }
  ASSERT_GE(alerts.size(), 2u);
  EXPECT_GE(alerts[0], 600'000);
  EXPECT_LT(alerts[0], 600'000 + kFrameUs);
  EXPECT_GE(alerts[1] - alerts[0], 1'500'000);
  EXPECT_LT(alerts[1] - alerts[0], 1'500'000 + kFrameUs);
}

// A contact: the target sits on the tip for a few frames, then moves `step` px per frame with
// `area_step` px of area per frame.
Decision RunContact(Policy& policy, double step_x, double step_y, int area_step,
                    std::vector<Decision>* all = nullptr) {
  vision::FrameAnalysis a = Seen(320, 300, 322, 298, 3000);
  const vision::QuadrantSums centred{100, 100, 100, 100};
  Decision last;
  for (int f = 1; f < 30; ++f) {
    if (f > 3) {
      a.target.x += step_x;
      a.target.y += step_y;
      a.target.area += area_step;
    }
    last = policy.Update(a, centred, true, f * kFrameUs);
    if (all != nullptr) all->push_back(last);
    if (last.motion != Motion::kNone) return last;
  }
  return last;
}

TEST(Policy, TableOneSequencesFollowTheLastSuggestedDirection) {
  // The tool points from the bottom-right corner (639, 479) through the tip (320, 300).
  const double fx = (320 - 639) / std::hypot(319.0, 179.0),
               fy = (300 - 479) / std::hypot(319.0, 179.0);
  struct Case {
    Motion motion;
    double dx, dy;
    int area_step;
    std::vector<int> lines;
  };
  const Case cases[] = {
      {Motion::kMiss, 0, 12, 40, {kDown, kDown}},  // opposite of the last direction (up), twice
      {Motion::kBump, 12 * fx, 12 * fy, -150, {kUp, kUp}},          // the last direction, twice
      {Motion::kRollRight, 12, 0, 0, {kUp, kRight, kDown, kLeft}},  // clockwise
      {Motion::kRollLeft, -12, 0, 0, {kUp, kLeft, kDown, kRight}},  // counter-clockwise
  };
  for (const Case& c : cases) {
    Policy policy(AtOnce(), {}, Hand::kRight, 640, 480);
    ASSERT_EQ(Step(policy, Seen(320, 300, 320, 150), 0).cue, Cue::kUp);
    std::vector<Decision> all;
    const Decision d = RunContact(policy, c.dx, c.dy, c.area_step, &all);
    EXPECT_TRUE(all.front().contact) << MotionName(c.motion);
    EXPECT_EQ(d.motion, c.motion) << MotionName(c.motion);
    EXPECT_EQ(Lines(d.pattern), c.lines) << MotionName(c.motion);
    EXPECT_EQ(d.pattern.priority, CuePriority::kCorrective);
    EXPECT_EQ(d.cue, static_cast<Cue>(d.pattern.cue));
  }
}

TEST(Policy, AnUnsureVerdictPlaysNoSequence) {
  // Down-right at 45 degrees, shrinking a little: as much a miss as a roll to the right.
  Policy policy({}, {}, Hand::kRight, 640, 480);
  std::vector<Decision> all;
  const Decision d = RunContact(policy, 9, 9, -12, &all);
  ASSERT_TRUE(all.front().contact) << "the verdict must come from a contact";
  EXPECT_EQ(d.motion, Motion::kUnsure);
  EXPECT_EQ(d.cue, Cue::kNone);
  EXPECT_EQ(d.pattern.count, 0);
}

TEST(Policy, NoGuidanceDuringContact) {
  Policy policy({}, {}, Hand::kRight, 640, 480);
  std::vector<Decision> all;
  (void)RunContact(policy, 1, 0, 0, &all);  // slow drift: no verdict
  ASSERT_EQ(all.size(), 29u) << "no verdict: the contact runs through every frame";
  for (const Decision& d : all) {
    EXPECT_TRUE(d.contact) << "the tip stays on the target: in contact all along";
    EXPECT_EQ(d.cue, Cue::kNone);
  }
}

TEST(Policy, ATipLostDuringAContactEndsItWithoutAVerdict) {
  // In contact, the target growing as the camera closes in; then the tracker loses the tool
  // while the target stays in view. Nothing can be read against a tip that is not there: no
  // verdict, no sequence (it is not the target leaving the view, which would be a miss here).
  Policy policy({}, {}, Hand::kRight, 640, 480);
  vision::FrameAnalysis a = Seen(320, 300, 322, 298, 3000);
  const vision::QuadrantSums centred{100, 100, 100, 100};
  int f = 1;
  Decision d;
  for (; f <= 4; ++f) {
    a.target.area += 400;
    d = policy.Update(a, centred, true, f * kFrameUs);
    ASSERT_EQ(d.motion, Motion::kNone) << "frame " << f;
  }
  ASSERT_TRUE(d.contact);
  a.tool.state = vision::ToolState::kNone;
  for (; f < 30; ++f) {
    a.target.area += 400;
    d = policy.Update(a, centred, true, f * kFrameUs);
    EXPECT_EQ(d.motion, Motion::kNone) << "frame " << f;
    // (The out-of-view alert may play once the tool has been gone for lost_ms.)
    EXPECT_NE(d.pattern.priority, CuePriority::kCorrective) << "frame " << f;
    EXPECT_FALSE(d.contact) << "frame " << f;
  }
}

// Share of moving background tiles: the hand still (the target moves on its own) or moving.
constexpr double kStill = 0.02;
constexpr double kHandMoving = 0.5;

TEST(ContactClassifier, ATargetMovingWithTheWholeViewWasPassedNotRolled) {
  // The same rightward image motion: a roll when only the target moves, a miss when the whole
  // view moved with it (the hand carried the tool past), a bump when it went ahead of the tool.
  const vision::QuadrantSums q{10, 10, 10, 10};
  const vision::Point tip{320, 300};  // right hand: the tool points up-left from (639, 479)
  auto verdict = [&](double hand, double vx, double vy) {
    ContactClassifier c({}, Hand::kRight, 640, 480);
    Motion m = Motion::kNone;
    for (int f = 0; f < 8 && m == Motion::kNone; ++f) {
      m = c.Update(true, true, tip, q, 320 + vx * f, 300 + vy * f, 3000, hand, f * kFrameUs);
    }
    return m;
  };
  EXPECT_EQ(verdict(kStill, 12, 0), Motion::kRollRight);
  EXPECT_EQ(verdict(kHandMoving, 12, 0), Motion::kMiss);
  EXPECT_EQ(verdict(kHandMoving, 0, 12), Motion::kMiss);
  EXPECT_EQ(verdict(kHandMoving, -10, -7), Motion::kBump);
  EXPECT_EQ(verdict(kStill, -10, -7), Motion::kBump);
  EXPECT_EQ(verdict(kStill, -12, 0), Motion::kRollLeft);
}

TEST(ContactClassifier, ATargetComingBackWithTheViewButStillAheadOfTheTipIsTheApproach) {
  // The hand carries the tool toward a target ahead of its tip: in the image the target comes
  // back along the tool at 12 px a frame. Nothing has been passed while it is still ahead of the
  // tip; once it has gone past, the tool passed it: a miss.
  const vision::QuadrantSums q{10, 10, 10, 10};
  const vision::Point tip{320, 300};
  const double n = std::hypot(319.0, 179.0);
  const double fx = (320 - 639) / n, fy = (300 - 479) / n;  // the tool's direction, up-left
  ContactClassifier c({}, Hand::kRight, 640, 480);
  Motion m = Motion::kNone;
  int f = 0;
  for (; f < 30 && m == Motion::kNone; ++f) {
    const double ahead = 150 - 12.0 * f;
    m = c.Update(true, true, tip, q, tip.x + ahead * fx, tip.y + ahead * fy, 3000, kHandMoving,
                 f * kFrameUs);
    if (ahead > 0) {
      EXPECT_EQ(m, Motion::kNone) << "still ahead of the tip by " << ahead << " px";
      EXPECT_TRUE(c.in_contact()) << "frame " << f;
    }
  }
  EXPECT_EQ(m, Motion::kMiss);
  EXPECT_GT(f - 1, 12) << "the verdict comes once the target is behind the tip";
}

// A world shift measured around the target (vision/world_shift.h): the world moved (dx, dy).
vision::WorldShift Shifted(double dx, double dy) {
  vision::WorldShift w;
  w.dx = dx;
  w.dy = dy;
  w.known = true;
  return w;
}

// The hand travels up the image at 8 px a frame (the world flows down), reaches a ball 60 px
// ahead of the tip and goes on for 12 frames; the ball's own motion on the table from the first
// contact frame is (own_x, own_y) px a frame. Returns the verdict and the frame it came on.
std::pair<Motion, int> HandGoesOn(const ContactParams& p, double own_x, double own_y,
                                  bool shift_known = true) {
  ContactClassifier c(p, Hand::kRight, 640, 480);
  const vision::QuadrantSums q{10, 10, 10, 10};
  const vision::Point tip{320, 300};
  const vision::WorldShift flow = shift_known ? Shifted(0, 8) : vision::WorldShift{};
  // The approach, seen from afar: the ball comes down the image with the world.
  double x = 320, y = 300 - 60 - 8 * 10;
  int f = 0;
  for (; f < 10; ++f, y += 8) {
    (void)c.Update(false, true, tip, q, x, y, 400, kHandMoving, f * kFrameUs, flow);
  }
  for (; f < 22; ++f) {
    const bool pushed = f >= 10 + 7;  // the tool reaches it 7 frames on
    x += pushed ? own_x : 0;
    y += 8 + (pushed ? own_y : 0);
    const Motion m = c.Update(true, true, tip, q, x, y, 3000, kHandMoving, f * kFrameUs, flow);
    if (m != Motion::kNone) return {m, f};
  }
  return {Motion::kNone, f};
}

TEST(ContactClassifier, WhileTheHandGoesOnTheTargetsOwnMotionOnTheTableDecides) {
  const ContactParams p;  // world_px 20
  // Pushed ahead at the hand's speed: it stays put in the image, and only the world's shift
  // shows that it moved. Before the world shift was used: nothing.
  EXPECT_EQ(HandGoesOn(p, 0, -8).first, Motion::kBump);
  // Knocked off to the right or the left while the hand goes on.
  EXPECT_EQ(HandGoesOn(p, 6, -1).first, Motion::kRollRight);
  EXPECT_EQ(HandGoesOn(p, -6, -1).first, Motion::kRollLeft);
  // Left where it lay: the hand passes it. A miss, once all of it (31 px across) is behind the
  // tip, not before.
  const auto [m, f] = HandGoesOn(p, 0, 0);
  EXPECT_EQ(m, Motion::kMiss);
  EXPECT_GE(f, 10 + 11) << "the ball is 52 px ahead at frame 10 and comes 8 px a frame";
}

TEST(ContactClassifier, WithoutTheWorldsShiftTheHandMovingRuleReadsTheImageMotion) {
  ContactParams off;
  off.world_px = 0;
  // The push that stays put in the image is no event to the image-motion rule ...
  EXPECT_EQ(HandGoesOn(off, 0, -8).first, Motion::kNone);
  // ... and neither when the world showed nothing (plain table), with the rule on.
  EXPECT_EQ(HandGoesOn(ContactParams{}, 0, -8, false).first, Motion::kNone);
  // A ball the hand passes is a miss either way.
  EXPECT_EQ(HandGoesOn(off, 0, 0).first, Motion::kMiss);
  EXPECT_EQ(HandGoesOn(ContactParams{}, 0, 0, false).first, Motion::kMiss);
}

TEST(ContactClassifier, IsUnsureWhenTwoClassesFitAlikeOrTheMotionRunsAcrossTheTool) {
  const vision::QuadrantSums q{10, 10, 10, 10};
  const vision::Point tip{320, 300};
  auto verdict = [&](double hand, double vx, double vy, int area_step) {
    ContactClassifier c({}, Hand::kRight, 640, 480);
    Motion m = Motion::kNone;
    for (int f = 0; f < 8 && m == Motion::kNone; ++f) {
      m = c.Update(true, true, tip, q, 320 + vx * f, 300 + vy * f, 3000 + area_step * f, hand,
                   f * kFrameUs);
    }
    return m;
  };
  // Between miss (down) and roll_right (right), neither growing nor pushed away.
  EXPECT_EQ(verdict(kStill, 9, 9, -12), Motion::kUnsure);
  // The hand moved and the target went across the tool (it points up-left from the corner).
  const double n = std::hypot(319.0, 179.0);
  EXPECT_EQ(verdict(kHandMoving, 12 * 179.0 / n, -12 * 319.0 / n, 0), Motion::kUnsure);
  // Off the diagonal the verdict is given again.
  EXPECT_EQ(verdict(kStill, 12, 3, -12), Motion::kRollRight);
}

TEST(ContactClassifier, SlowDriftWhileApproachingIsNotAnEvent) {
  ContactClassifier c({}, Hand::kRight, 640, 480);
  const vision::QuadrantSums q{100, 100, 100, 100};
  for (int f = 0; f < 40; ++f) {
    EXPECT_EQ(c.Update(true, true, {320, 300}, q, 300 + 3.0 * f / 5, 280 + 2.0 * f / 5,
                       3000 + 20 * f, kStill, f * kFrameUs),
              Motion::kNone);
  }
  EXPECT_TRUE(c.in_contact());
}

TEST(ContactClassifier, GivesOneVerdictPerContactAndThenWaitsTheRefractoryTime) {
  ContactParams p;
  p.refractory_ms = 1000;
  ContactClassifier c(p, Hand::kRight, 640, 480);
  const vision::QuadrantSums q{100, 100, 100, 100};
  Motion first = Motion::kNone;
  int f = 0;
  for (; f < 20 && first == Motion::kNone; ++f) {
    first = c.Update(true, true, {320, 300}, q, 320 + 10.0 * f, 300, 3000, kStill, f * kFrameUs);
  }
  EXPECT_EQ(first, Motion::kRollRight);
  EXPECT_FALSE(c.in_contact());
  // Within the refractory time a new contact does not start.
  EXPECT_EQ(c.Update(true, true, {320, 300}, q, 320, 300, 3000, kStill, f * kFrameUs),
            Motion::kNone);
  EXPECT_FALSE(c.in_contact());
  EXPECT_EQ(c.Update(true, true, {320, 300}, q, 320, 300, 3000, kStill, f * kFrameUs + 1'100'000),
            Motion::kNone);
  EXPECT_TRUE(c.in_contact());
}

TEST(ContactClassifier, ATargetThatLeavesWhileGrowingIsAMiss) {
  ContactClassifier c({}, Hand::kRight, 640, 480);
  const vision::QuadrantSums q{100, 100, 100, 100};
  EXPECT_EQ(c.Update(true, true, {320, 300}, q, 320, 300, 3000, kStill, 0), Motion::kNone);
  EXPECT_EQ(c.Update(true, true, {320, 300}, q, 321, 301, 3400, kStill, kFrameUs), Motion::kNone);
  EXPECT_EQ(c.Update(false, false, {320, 300}, {}, -1, -1, 0, kStill, 2 * kFrameUs), Motion::kMiss);
  // Beyond the contact radius from the tip (still within the contact's hold), the target that
  // grew as it left was the hand turning: it passed nothing.
  ContactClassifier far({}, Hand::kRight, 640, 480);
  EXPECT_EQ(far.Update(true, true, {320, 300}, q, 320, 192, 3000, kStill, 0), Motion::kNone);
  EXPECT_EQ(far.Update(true, true, {320, 300}, q, 320, 188, 3000, kStill, kFrameUs), Motion::kNone);
  EXPECT_EQ(far.Update(true, true, {320, 300}, q, 321, 185, 3400, kStill, 2 * kFrameUs),
            Motion::kNone);
  EXPECT_TRUE(far.in_contact());
  EXPECT_EQ(far.Update(false, false, {320, 300}, {}, -1, -1, 0, kStill, 3 * kFrameUs),
            Motion::kNone);
}

TEST(ContactClassifier, KeepsTheLocationVectorOfTheQuadrants) {
  ContactClassifier c({}, Hand::kRight, 640, 480);
  (void)c.Update(true, true, {320, 300}, {30, 10, 10, 50}, 330, 305, 3000, kStill, 0);
  // L = ((A1 + A4) - (A2 + A3), (A3 + A4) - (A1 + A2)) / sum = (60, 20) / 100.
  EXPECT_DOUBLE_EQ(c.lx(), 0.6);
  EXPECT_DOUBLE_EQ(c.ly(), 0.2);
}

}  // namespace
}  // namespace fs::firmware
