// The guidance policy and the contact classifier on hand-made inputs with known answers.
#include <gtest/gtest.h>

#include "fs/firmware/policy.h"

namespace fs::firmware {
namespace {

constexpr int64_t kFrameUs = 33'333;
constexpr int kUp = 0, kRight = 1, kDown = 2, kLeft = 3;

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

TEST(Policy, FiresOnlyTheDominantAxis) {
  Policy policy({}, {}, 640, 480);
  const Decision d = Step(policy, Seen(300, 200, 400, 400), 0);  // e = (100, 200)
  EXPECT_EQ(d.cue, Cue::kDown);
  EXPECT_EQ(Lines(d.pattern), (std::vector<int>{kDown}));
  EXPECT_EQ(d.pattern.steps[0].on_us, 90'000u);
  EXPECT_EQ(d.pattern.priority, CuePriority::kGuidance);
}

TEST(Policy, EachDirectionMapsToItsTactor) {
  const std::pair<std::pair<double, double>, Cue> cases[] = {
      {{0, -100}, Cue::kUp}, {{100, 0}, Cue::kRight}, {{0, 100}, Cue::kDown}, {{-100, 0}, Cue::kLeft}};
  for (const auto& [e, cue] : cases) {
    Policy policy({}, {}, 640, 480);
    EXPECT_EQ(Step(policy, Seen(320, 240, 320 + e.first, 240 + e.second), 0).cue, cue);
  }
}

TEST(Policy, InsideTheOnTargetRadiusSaysNothing) {
  Policy policy({}, {}, 640, 480);
  EXPECT_EQ(Step(policy, Seen(320, 240, 330, 250), 0).cue, Cue::kNone);
}

TEST(Policy, HysteresisKeepsTheAxisWhenTheErrorIsDiagonal) {
  Policy policy({}, {}, 640, 480);
  EXPECT_EQ(Step(policy, Seen(300, 200, 400, 290), 0).cue, Cue::kRight);  // (100, 90)
  // (100, 110): y is larger but not 1.3 times larger: stay on x (repeat after the period).
  EXPECT_EQ(Step(policy, Seen(300, 200, 400, 310), 600'000).cue, Cue::kRight);
  // (100, 140): now y wins.
  EXPECT_EQ(Step(policy, Seen(300, 200, 400, 340), 1'200'000).cue, Cue::kDown);
}

TEST(Policy, RepeatsAtThePeriodWhileTheErrorPersists) {
  GuidanceParams g;
  g.repeat_ms = 500;
  Policy policy(g, {}, 640, 480);
  int cues = 0;
  for (int f = 0; f < 60; ++f) cues += Step(policy, Seen(300, 200, 500, 200), f * kFrameUs).cue != Cue::kNone;
  EXPECT_EQ(cues, 4);  // t = 0, 0.5, 1.0, 1.5 s within 2 s (frames are 33.3 ms apart)
}

TEST(Policy, ProximityBandsRepeatFasterWhenNear) {
  GuidanceParams g;
  g.proximity = true;
  g.repeat_ms = 800;
  auto count = [&](int area) {
    Policy policy(g, {}, 640, 480);
    int cues = 0;
    for (int f = 0; f < 48; ++f) {
      cues += Step(policy, Seen(300, 200, 500, 200, area), f * kFrameUs).cue != Cue::kNone;
    }
    return cues;
  };
  EXPECT_EQ(count(500), 2);     // far: every 800 ms over 1.6 s
  EXPECT_EQ(count(4000), 4);    // mid: every 400 ms
  // near: every 200 ms; 200 ms is 5.99994 frames, so a cue every 7th frame over 48 frames.
  EXPECT_EQ(count(20000), 7);
}

TEST(Policy, MountingRotationTurnsTheErrorIntoTheRingFrame) {
  const std::pair<int, Cue> cases[] = {{0, Cue::kRight}, {90, Cue::kDown}, {180, Cue::kLeft},
                                       {270, Cue::kUp}};
  for (const auto& [rotation, cue] : cases) {
    GuidanceParams g;
    g.rotation = rotation;
    Policy policy(g, {}, 640, 480);
    EXPECT_EQ(Step(policy, Seen(300, 240, 420, 240), 0).cue, cue) << rotation;
  }
  GuidanceParams g;
  g.mirror = true;
  Policy mirrored(g, {}, 640, 480);
  EXPECT_EQ(Step(mirrored, Seen(300, 240, 420, 240), 0).cue, Cue::kLeft);
}

TEST(Policy, ReachModeGuidesTheAimPointWithTheWearersOffset) {
  GuidanceParams g;
  g.mode = Mode::kReach;
  g.aim_dx = 40;
  Policy policy(g, {}, 640, 480);
  vision::FrameAnalysis a = Seen(0, 0, 300, 240);
  a.tool.state = vision::ToolState::kNone;  // no tool needed in reach mode
  EXPECT_EQ(Step(policy, a, 0).cue, Cue::kLeft);  // aim point (360, 240) is right of the target
  EXPECT_EQ(policy.Reference(a), (vision::Point{360, 240}));
}

TEST(Policy, OutOfViewAlertAfterLostMsAndThenAtItsRepeatPeriod) {
  GuidanceParams g;
  g.lost_ms = 600;
  g.alert_repeat_ms = 1500;
  Policy policy(g, {}, 640, 480);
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

TEST(Policy, TableOneSequencesFollowTheLastSuggestedDirection) {
  const std::pair<Motion, std::vector<int>> cases[] = {
      {Motion::kMiss, {kDown, kDown}},     // opposite of the last direction (up), twice
      {Motion::kBump, {kUp, kUp}},         // the last direction, twice
      {Motion::kRollRight, {kUp, kRight, kDown, kLeft}},
      {Motion::kRollLeft, {kUp, kLeft, kDown, kRight}}};
  for (const auto& [motion, lines] : cases) {
    ContactParams c;
    Policy policy({}, c, 640, 480);
    ASSERT_EQ(Step(policy, Seen(320, 300, 320, 150), 0).cue, Cue::kUp);
    // Contact: a big target on the tip, centred; then it moves as the motion says.
    vision::FrameAnalysis a = Seen(320, 300, 320, 300, 8000);
    vision::QuadrantSums centred{100, 100, 100, 100};
    Decision d = policy.Update(a, centred, true, kFrameUs);
    ASSERT_TRUE(d.contact);
    vision::QuadrantSums moved = centred;
    int area = 8000;
    switch (motion) {
      case Motion::kMiss: moved = {20, 20, 180, 180}; area = 9000; break;   // slid below the tip
      case Motion::kBump: area = 4000; break;                                // shrank in line
      case Motion::kRollRight: moved = {190, 10, 10, 190}; break;
      case Motion::kRollLeft: moved = {10, 190, 190, 10}; break;
      case Motion::kNone: break;
    }
    a.target.area = area;
    d = policy.Update(a, moved, true, 2 * kFrameUs);
    EXPECT_EQ(d.motion, motion) << MotionName(motion);
    EXPECT_EQ(Lines(d.pattern), lines) << MotionName(motion);
    EXPECT_EQ(d.pattern.priority, CuePriority::kCorrective);
  }
}

TEST(ContactClassifier, GivesOneVerdictPerContactAndThenWaitsTheRefractoryTime) {
  ContactParams p;
  p.refractory_ms = 1000;
  ContactClassifier c(p);
  const vision::QuadrantSums centred{100, 100, 100, 100};
  const vision::QuadrantSums right{190, 10, 10, 190};
  EXPECT_EQ(c.Update(true, false, centred, 8000, 0), Motion::kNone);
  EXPECT_EQ(c.Update(true, false, right, 8000, kFrameUs), Motion::kRollRight);
  EXPECT_FALSE(c.in_contact());
  // Within the refractory time a new contact does not start.
  EXPECT_EQ(c.Update(true, false, centred, 8000, 2 * kFrameUs), Motion::kNone);
  EXPECT_FALSE(c.in_contact());
  EXPECT_EQ(c.Update(true, false, centred, 8000, 1'100'000), Motion::kNone);
  EXPECT_TRUE(c.in_contact());
}

TEST(ContactClassifier, ATargetThatLeavesWhileGrowingIsAMiss) {
  ContactClassifier c({});
  const vision::QuadrantSums centred{100, 100, 100, 100};
  EXPECT_EQ(c.Update(true, false, centred, 8000, 0), Motion::kNone);
  EXPECT_EQ(c.Update(true, false, centred, 9000, kFrameUs), Motion::kNone);
  EXPECT_EQ(c.Update(false, true, {}, 0, 2 * kFrameUs), Motion::kMiss);
}

TEST(ContactClassifier, SmallJitterGivesNoVerdict) {
  ContactParams p;
  p.window_frames = 10;
  ContactClassifier c(p);
  EXPECT_EQ(c.Update(true, false, {100, 100, 100, 100}, 8000, 0), Motion::kNone);
  for (int f = 1; f <= 10; ++f) {
    const int64_t j = f % 2 ? 10 : -10;
    EXPECT_EQ(c.Update(true, false, {100 + j, 100, 100, 100 - j}, 8000 + 50 * (f % 3), f * kFrameUs),
              Motion::kNone);
  }
  EXPECT_FALSE(c.in_contact());  // the window ended without a verdict
}

}  // namespace
}  // namespace fs::firmware
