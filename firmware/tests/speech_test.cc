// The voice channel's words on fixed frames: the state phrases, and the scene put in the ring's
// own directions (the camera's mounting turns "up" as it turns the up tactor).
#include "fs/firmware/speech.h"

#include <gtest/gtest.h>

#include <array>
#include <string>

#include "fs/firmware/ring_state.h"

namespace fs::firmware {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;

FrameRecord ToolAndTarget(int tip_x, int tip_y, float target_x, float target_y, int area) {
  FrameRecord r;
  r.tool = vision::ToolState::kTracking;
  r.tip = {tip_x, tip_y};
  r.target = true;
  r.target_x = target_x;
  r.target_y = target_y;
  r.target_area = area;
  return r;
}

std::string Describe(const FrameRecord& r, Mode mode = Mode::kTool, GuidanceParams g = {},
                     int width = kWidth, int height = kHeight) {
  std::array<char, kScenePhraseBytes> out{};
  const size_t n = DescribeScene(r, mode, g, width, height, out);
  EXPECT_EQ(n, std::string(out.data()).size());
  return out.data();
}

TEST(StatePhrase, EveryStateCueHasItsWords) {
  const std::array<const char*, 10> expected = {
      "ready",  "camera lost", "camera back", "tool found", "tool lost",
      "paused", "resumed",     "tool mode",   "reach mode", "tactor fault"};
  for (size_t i = 0; i < kStateCues.size(); ++i) {
    ASSERT_NE(StatePhrase(kStateCues[i]), nullptr) << CueName(kStateCues[i]);
    EXPECT_STREQ(StatePhrase(kStateCues[i]), expected[i]);
  }
}

TEST(StatePhrase, GuidanceCuesAreNotStates) {
  EXPECT_EQ(StatePhrase(Cue::kUp), nullptr);
  EXPECT_EQ(StatePhrase(Cue::kOutOfView), nullptr);
  EXPECT_EQ(StatePhrase(Cue::kNone), nullptr);
}

TEST(DescribeScene, TargetUpAndLeftOfTheTipNear) {
  // 100 px left and 80 px up of the tip (image y down), area above near_area (12000).
  EXPECT_EQ(Describe(ToolAndTarget(320, 240, 220, 160, 15000)), "target up and left, near");
}

TEST(DescribeScene, MostlyOneAxisNamesOnlyThatAxis) {
  EXPECT_EQ(Describe(ToolAndTarget(320, 240, 420, 250, 5000)), "target right, mid");
  EXPECT_EQ(Describe(ToolAndTarget(320, 240, 310, 400, 500)), "target down, far");
}

TEST(DescribeScene, WithinTheOnTargetRadiusIsOnTarget) {
  EXPECT_EQ(Describe(ToolAndTarget(320, 240, 335, 250, 20000)), "on target, near");  // 18 < 24 px
}

TEST(DescribeScene, NoTargetAndNoToolAreSaid) {
  FrameRecord none;
  EXPECT_EQ(Describe(none), "no target in view");
  FrameRecord no_tool = ToolAndTarget(-1, -1, 300, 200, 5000);
  no_tool.tool = vision::ToolState::kNone;
  EXPECT_EQ(Describe(no_tool), "no tool in view");
  // Reach mode needs no tool: the aim point (the image centre) is the reference.
  EXPECT_EQ(Describe(no_tool, Mode::kReach), "target up and left, mid");
}

TEST(DescribeScene, TheMountingTurnsDirectionsLikeTheTactors) {
  // Target to the image's right of the tip. Mounted 90 deg clockwise, image right is ring down
  // (ImageToRing); mirrored, image right is ring left. The policy's cue turns the same way.
  const FrameRecord r = ToolAndTarget(320, 240, 420, 240, 5000);
  GuidanceParams rotated;
  rotated.rotation = 90;
  EXPECT_EQ(Describe(r, Mode::kTool, rotated), "target down, mid");
  GuidanceParams mirrored;
  mirrored.mirror = true;
  EXPECT_EQ(Describe(r, Mode::kTool, mirrored), "target left, mid");

  Policy policy(rotated, ContactParams{}, ToolOrigin{}, kWidth, kHeight);
  EXPECT_EQ(policy.Direction(100, 0), Cue::kDown);
}

TEST(DescribeScene, AreasAndRadiusScaleWithTheFrameWidth) {
  // At 1280 px wide every length doubles and every area quadruples: 15000 px is near at 640,
  // only mid at 1280 (near from 48000), and 40 px off is on target (radius 48).
  EXPECT_EQ(Describe(ToolAndTarget(640, 480, 400, 320, 15000), Mode::kTool, {}, 1280, 960),
            "target up and left, mid");
  EXPECT_EQ(Describe(ToolAndTarget(640, 480, 680, 480, 50000), Mode::kTool, {}, 1280, 960),
            "on target, near");
}

TEST(DescribeScene, ASmallBufferIsCutAndTerminated) {
  std::array<char, 10> small{};
  const size_t n = DescribeScene(ToolAndTarget(320, 240, 220, 160, 15000), Mode::kTool, {}, kWidth,
                                 kHeight, small);
  EXPECT_EQ(n, 9u);
  EXPECT_STREQ(small.data(), "target up");
}

}  // namespace
}  // namespace fs::firmware
