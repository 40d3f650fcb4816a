// The camera.* controls at the V4L2 kernel boundary: what S_CTRLs the source sends at open and
// when, for auto, lock and fixed, on a camera that offers a UVC-like set of controls (an exposure
// menu without full auto, exposure and gain driven by the automatics while they run), and on one
// that offers none. The fake kernel records every S_CTRL with the number of frames captured
// before it (tests/support/fake_v4l2_kernel.h).
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "support/heap_guard.h"
#include "v4l2_source_fixture.h"

namespace fs::v4l2_test {
namespace {

using drivers::AutoMode;
using drivers::FocusMode;
using Set = std::pair<uint32_t, int32_t>;

constexpr int32_t kAutoChoseExposure = 166;  // what "the automatic" picked: 16.6 ms
constexpr int32_t kAutoChoseGain = 40;
constexpr int32_t kAutoChoseKelvin = 3900;

// A UVC webcam's controls: manual and aperture priority only, exposure in 100 us steps.
std::vector<fake::Control> WebcamControls() {
  using C = fake::Control;
  return {
      C::Menu(V4L2_CID_EXPOSURE_AUTO, {V4L2_EXPOSURE_MANUAL, V4L2_EXPOSURE_APERTURE_PRIORITY},
              V4L2_EXPOSURE_APERTURE_PRIORITY),
      C::Integer(V4L2_CID_EXPOSURE_ABSOLUTE, 3, 2047, 1, 250)
          .FollowingAuto(V4L2_CID_EXPOSURE_AUTO, kAutoChoseExposure),
      C::Boolean(V4L2_CID_AUTOGAIN, true),
      C::Integer(V4L2_CID_GAIN, 0, 255, 1, 0).FollowingAuto(V4L2_CID_AUTOGAIN, kAutoChoseGain),
      C::Boolean(V4L2_CID_AUTO_WHITE_BALANCE, true),
      C::Integer(V4L2_CID_WHITE_BALANCE_TEMPERATURE, 2800, 6500, 10, 4600)
          .FollowingAuto(V4L2_CID_AUTO_WHITE_BALANCE, kAutoChoseKelvin),
      C::Boolean(V4L2_CID_FOCUS_AUTO, true),
      C::Integer(V4L2_CID_FOCUS_ABSOLUTE, 0, 250, 5, 0),
  };
}

class V4l2Controls : public V4l2Source {
 protected:
  V4l2Controls() { cam_.controls = WebcamControls(); }
  // Opens with `controls`, then captures and reads `frames` frames.
  void OpenAndRead(const drivers::CameraControls& controls, int frames) {
    CameraOptions options = Options();
    options.controls = controls;
    ASSERT_TRUE(Open(options));
    for (int i = 0; i < frames; ++i) {
      ASSERT_GE(Capture(), 0);
      Frame f;
      ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
    }
  }
  // The S_CTRLs sent after `captured` frames had been captured (0: at open).
  std::vector<Set> SetAfter(uint32_t captured) const {
    std::vector<Set> sets;
    for (size_t i = 0; i < cam_.set_ctrls.size(); ++i) {
      if (cam_.set_ctrls_at_capture[i] == captured) sets.push_back(cam_.set_ctrls[i]);
    }
    return sets;
  }
  int32_t Value(uint32_t id) { return cam_.FindControl(id)->value; }
};

drivers::CameraControls Lock(int settle_ms) {
  drivers::CameraControls c;
  c.exposure = AutoMode::kLock;
  c.white_balance = AutoMode::kLock;
  c.settle_ms = settle_ms;
  return c;
}

TEST_F(V4l2Controls, LockRunsTheAutomaticsUntilSettledThenHoldsWhatTheyChose) {
  // 100 ms at 30 fps: the lock comes with the 3rd frame read.
  OpenAndRead(Lock(100), 2);
  EXPECT_EQ(SetAfter(0), (std::vector<Set>{{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_APERTURE_PRIORITY},
                                           {V4L2_CID_AUTOGAIN, 1},
                                           {V4L2_CID_AUTO_WHITE_BALANCE, 1},
                                           {V4L2_CID_FOCUS_AUTO, 0}}));
  EXPECT_EQ(cam_.set_ctrls.size(), 4u) << "nothing more before the settling ends";
  EXPECT_FALSE(source_->controls_locked());

  ASSERT_GE(Capture(), 0);
  Frame f;
  testing::ArmHeapGuard();  // the lock runs on the loop thread, inside Read()
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  EXPECT_EQ(testing::DisarmHeapGuard(), 0) << "the lock allocates nothing";
  EXPECT_EQ(SetAfter(3), (std::vector<Set>{{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL},
                                           {V4L2_CID_EXPOSURE_ABSOLUTE, kAutoChoseExposure},
                                           {V4L2_CID_AUTOGAIN, 0},
                                           {V4L2_CID_GAIN, kAutoChoseGain},
                                           {V4L2_CID_AUTO_WHITE_BALANCE, 0},
                                           {V4L2_CID_WHITE_BALANCE_TEMPERATURE, kAutoChoseKelvin}}));
  EXPECT_TRUE(source_->controls_locked());
  // Held: the values read back are the automatics' choice, now with the automatics off.
  EXPECT_EQ(Value(V4L2_CID_EXPOSURE_ABSOLUTE), kAutoChoseExposure);
  EXPECT_EQ(Value(V4L2_CID_GAIN), kAutoChoseGain);
  const std::string report = source_->ControlsReport();
  EXPECT_NE(report.find("locked: exposure_time_absolute=166, gain=40, "
                        "white_balance_temperature=3900; now: auto_exposure=1, "
                        "exposure_time_absolute=166, gain_automatic=0, gain=40, "
                        "white_balance_automatic=0, white_balance_temperature=3900"),
            std::string::npos)
      << report;

  // And only once.
  for (int i = 0; i < 5; ++i) {
    ASSERT_GE(Capture(), 0);
    ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  }
  EXPECT_EQ(cam_.set_ctrls.size(), 10u);
}

TEST_F(V4l2Controls, AutoLeavesTheAutomaticsOnForGood) {
  drivers::CameraControls c;
  c.exposure = AutoMode::kAuto;
  c.white_balance = AutoMode::kAuto;
  c.focus = FocusMode::kAuto;
  OpenAndRead(c, 40);
  EXPECT_EQ(cam_.set_ctrls, (std::vector<Set>{{V4L2_CID_EXPOSURE_AUTO,
                                               V4L2_EXPOSURE_APERTURE_PRIORITY},
                                              {V4L2_CID_AUTOGAIN, 1},
                                              {V4L2_CID_AUTO_WHITE_BALANCE, 1},
                                              {V4L2_CID_FOCUS_AUTO, 1}}));
  EXPECT_FALSE(source_->controls_locked());
}

TEST_F(V4l2Controls, FullAutoExposureIsPreferredWhereTheMenuHasIt) {
  *cam_.FindControl(V4L2_CID_EXPOSURE_AUTO) = fake::Control::Menu(
      V4L2_CID_EXPOSURE_AUTO,
      {V4L2_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, V4L2_EXPOSURE_APERTURE_PRIORITY},
      V4L2_EXPOSURE_MANUAL);
  OpenAndRead(Lock(1000), 0);
  EXPECT_EQ(Value(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_AUTO);
}

TEST_F(V4l2Controls, FixedWritesTheValuesInTheDriversStepsAndSaysWhatItReadsBack) {
  drivers::CameraControls c;
  c.exposure = AutoMode::kFixed;
  c.exposure_us = 8000;  // 80 steps of 100 us
  c.gain = 300;          // above the range: clamped to 255
  c.white_balance = AutoMode::kFixed;
  c.wb_kelvin = 5007;  // to the nearest 10 K step (the kernel would floor it)
  c.focus = FocusMode::kFixed;
  c.v4l2_focus = 44;  // to the nearest step of 5
  OpenAndRead(c, 40);
  EXPECT_EQ(cam_.set_ctrls, (std::vector<Set>{{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL},
                                              {V4L2_CID_EXPOSURE_ABSOLUTE, 80},
                                              {V4L2_CID_AUTOGAIN, 0},
                                              {V4L2_CID_GAIN, 255},
                                              {V4L2_CID_AUTO_WHITE_BALANCE, 0},
                                              {V4L2_CID_WHITE_BALANCE_TEMPERATURE, 5010},
                                              {V4L2_CID_FOCUS_AUTO, 0},
                                              {V4L2_CID_FOCUS_ABSOLUTE, 45}}));
  const std::string& notes = source_->info().controls;
  EXPECT_NE(notes.find("exposure fixed: auto_exposure=1, exposure_time_absolute=80, "
                       "gain_automatic=0, gain=255"),
            std::string::npos)
      << notes;
  EXPECT_FALSE(source_->controls_locked());
}

TEST_F(V4l2Controls, AValueTheDeviceChangesIsSaidAsItReadsBack) {
  // A driver that takes the write and then reports another value (rounded by the hardware).
  cam_.FindControl(V4L2_CID_FOCUS_AUTO)->follows_auto = V4L2_CID_FOCUS_AUTO;
  cam_.FindControl(V4L2_CID_FOCUS_AUTO)->auto_value = 7;
  drivers::CameraControls c;
  c.focus = FocusMode::kAuto;
  OpenAndRead(c, 0);
  EXPECT_NE(source_->info().controls.find("focus auto: focus_automatic_continuous=1 (reads 7)"),
            std::string::npos)
      << source_->info().controls;
}

TEST_F(V4l2Controls, ACameraWithoutControlsIsToldOfEachInOneNoteAndGetsNoWrites) {
  cam_.controls.clear();
  OpenAndRead(Lock(100), 10);
  EXPECT_TRUE(cam_.set_ctrls.empty());
  EXPECT_FALSE(source_->controls_locked());
  const std::string& notes = source_->info().controls;
  EXPECT_NE(notes.find("exposure lock: not offered"), std::string::npos) << notes;
  EXPECT_NE(notes.find("white_balance lock: not offered"), std::string::npos) << notes;
  EXPECT_NE(notes.find("focus fixed: not offered"), std::string::npos) << notes;
}

TEST_F(V4l2Controls, ADisabledControlIsNotOffered) {
  for (fake::Control& c : cam_.controls) c.flags = V4L2_CTRL_FLAG_DISABLED;
  OpenAndRead(Lock(100), 10);
  EXPECT_TRUE(cam_.set_ctrls.empty());
}

TEST_F(V4l2Controls, VividsGainOnlySetIsLockedByItsGainAlone) {
  // Debian 12's vivid: "Gain, Automatic" and "Gain", nothing else of these.
  cam_.controls = {
      fake::Control::Boolean(V4L2_CID_AUTOGAIN, true),
      fake::Control::Integer(V4L2_CID_GAIN, 0, 255, 1, 100).FollowingAuto(V4L2_CID_AUTOGAIN, 73)};
  OpenAndRead(Lock(100), 3);
  EXPECT_EQ(cam_.set_ctrls,
            (std::vector<Set>{{V4L2_CID_AUTOGAIN, 1}, {V4L2_CID_AUTOGAIN, 0}, {V4L2_CID_GAIN, 73}}));
  EXPECT_TRUE(source_->controls_locked());
  EXPECT_EQ(source_->ControlsReport().find("refused"), std::string::npos)
      << source_->ControlsReport();
}

}  // namespace
}  // namespace fs::v4l2_test
