// The ring's geometry both ways: the policy's image-to-ring turn and the annotation's way back.
#include "fs/firmware/ring_geometry.h"

#include <gtest/gtest.h>

#include "fs/firmware/policy.h"

namespace fs::firmware {
namespace {

constexpr Tactor kTactors[] = {Tactor::kUp, Tactor::kRight, Tactor::kDown, Tactor::kLeft};
constexpr int kRotations[] = {0, 90, 180, 270};

TEST(RingGeometry, ImageToRingAndBackIsTheIdentityForEveryMounting) {
  const Vec2 samples[] = {{1, 0}, {0, 1}, {3, -7}, {-120, 45.5}};
  for (int rotation : kRotations) {
    for (bool mirror : {false, true}) {
      const Mounting m{rotation, mirror};
      for (const Vec2& v : samples) {
        EXPECT_EQ(RingToImage(ImageToRing(v, m), m), v) << rotation << " " << mirror;
        EXPECT_EQ(ImageToRing(RingToImage(v, m), m), v) << rotation << " " << mirror;
      }
    }
  }
}

TEST(RingGeometry, ClockwiseMountingTurnsImageRightIntoRingDown) {
  // y down: a camera turned 90 degrees clockwise sees the ring's "down" as image right.
  EXPECT_EQ(ImageToRing({1, 0}, {90, false}), (Vec2{0, 1}));
  EXPECT_EQ(ImageToRing({1, 0}, {180, false}), (Vec2{-1, 0}));
  EXPECT_EQ(ImageToRing({1, 0}, {270, false}), (Vec2{0, -1}));
  EXPECT_EQ(ImageToRing({1, 0}, {0, true}), (Vec2{-1, 0}));
}

TEST(RingGeometry, EveryTactorIsOneUnitStepAndTheirCuesRoundTrip) {
  for (Tactor t : kTactors) {
    const Vec2 v = TactorVector(t);
    EXPECT_EQ(v.x * v.x + v.y * v.y, 1.0) << TactorName(LineOf(t));
    EXPECT_EQ(LineOf(CueOf(t)), LineOf(t));
    EXPECT_STREQ(CueName(CueOf(t)), TactorName(LineOf(t)));
  }
  EXPECT_EQ(LineOf(Cue::kMiss), -1);
  EXPECT_EQ(LineOf(Cue::kNone), -1);
}

// The policy cues the tactor whose ring direction the image error points to, for every
// mounting: so the annotation's arrow (RingToImage of the cue) points along the error.
TEST(RingGeometry, ThePolicyCuesTheTactorTheAnnotationDrawsBack) {
  for (int rotation : kRotations) {
    for (bool mirror : {false, true}) {
      for (Tactor t : kTactors) {
        GuidanceParams g;
        g.rotation = rotation;
        g.mirror = mirror;
        Policy policy(g, ContactParams{}, Hand::kRight, 640, 480);
        const Vec2 image = RingToImage(TactorVector(t), {rotation, mirror});
        EXPECT_EQ(policy.Direction(image.x * 100, image.y * 100), CueOf(t))
            << "rotation " << rotation << " mirror " << mirror << " " << TactorName(LineOf(t));
      }
    }
  }
}

}  // namespace
}  // namespace fs::firmware
