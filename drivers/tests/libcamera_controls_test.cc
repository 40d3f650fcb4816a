// The libcamera control lists for each camera.* setting (drivers/src/libcamera_controls.h),
// built against hand-made ControlInfoMaps: one with the controls the Raspberry Pi IPA lists
// for a Camera Module 3 (exposure, gain, white balance, focus, frame rate), one with what vimc's
// pipeline handler lists (brightness, contrast, saturation; no automatics), so no camera is
// needed. Whether a real camera then honours them is the emulated board test's (vimc) and the
// board's business.
#include <gtest/gtest.h>
#include <libcamera/control_ids.h>
#include <libcamera/controls.h>
#include <libcamera/version.h>

#include <array>
#include <string>

#include "libcamera_controls.h"

namespace fs::drivers {
namespace {

namespace lc = libcamera;
namespace ctl = libcamera::controls;

lc::ControlInfoMap PiCameraModule3() {
  lc::ControlInfoMap::Map map;
#if LIBCAMERA_VERSION_MAJOR > 0 || LIBCAMERA_VERSION_MINOR >= 5
  map.emplace(&ctl::ExposureTimeMode, lc::ControlInfo(ctl::ExposureTimeModeValues));
  map.emplace(&ctl::AnalogueGainMode, lc::ControlInfo(ctl::AnalogueGainModeValues));
#else
  map.emplace(&ctl::AeEnable, lc::ControlInfo(false, true));
#endif
  map.emplace(&ctl::ExposureTime, lc::ControlInfo(int32_t{0}, int32_t{66666}));
  map.emplace(&ctl::AnalogueGain, lc::ControlInfo(1.0f, 16.0f));
  map.emplace(&ctl::AwbEnable, lc::ControlInfo(false, true));
  map.emplace(&ctl::ColourGains, lc::ControlInfo(0.0f, 32.0f));
  map.emplace(&ctl::AfMode, lc::ControlInfo(ctl::AfModeValues));
  map.emplace(&ctl::LensPosition, lc::ControlInfo(0.0f, 32.0f, 1.0f));
  map.emplace(&ctl::FrameDurationLimits, lc::ControlInfo(int64_t{33333}, int64_t{120000}));
  return lc::ControlInfoMap(std::move(map), ctl::controls);
}

lc::ControlInfoMap Vimc() {
  lc::ControlInfoMap::Map map;
  map.emplace(&ctl::Brightness, lc::ControlInfo(-1.0f, 1.0f));
  map.emplace(&ctl::Contrast, lc::ControlInfo(0.0f, 2.0f));
  map.emplace(&ctl::Saturation, lc::ControlInfo(0.0f, 2.0f));
  return lc::ControlInfoMap(std::move(map), ctl::controls);
}

// Whether the exposure automatics are on (nullopt: not in the list), in either libcamera form.
std::optional<bool> ExposureAutomatic(const lc::ControlList& list) {
#if LIBCAMERA_VERSION_MAJOR > 0 || LIBCAMERA_VERSION_MINOR >= 5
  const auto mode = list.get(ctl::ExposureTimeMode);
  if (!mode) return std::nullopt;
  return *mode == ctl::ExposureTimeModeAuto;
#else
  return list.get(ctl::AeEnable);
#endif
}

TEST(LibcameraControls, LockStartsTheAutomaticsAndFixesTheFocusAtTheToolsDistance) {
  const lc::ControlInfoMap offered = PiCameraModule3();
  lc::ControlList start(ctl::controls);
  LibcameraLockPlan lock;
  CameraControls wanted;  // the defaults: lock, lock, fixed at 12 D
  const std::string notes = BuildStartControls(wanted, offered, start, lock);
  EXPECT_EQ(ExposureAutomatic(start), std::optional<bool>(true));
  EXPECT_EQ(start.get(ctl::AwbEnable), std::optional<bool>(true));
  EXPECT_EQ(start.get(ctl::AfMode), std::optional<int32_t>(ctl::AfModeManual));
  EXPECT_EQ(start.get(ctl::LensPosition), std::optional<float>(12.0f));
  EXPECT_FALSE(start.get(ctl::ExposureTime).has_value()) << "the automatic chooses it";
  EXPECT_TRUE(lock.exposure);
  EXPECT_TRUE(lock.white_balance);
  EXPECT_NE(notes.find("focus fixed: AfMode=Manual, LensPosition=12.00"), std::string::npos)
      << notes;
  EXPECT_NE(notes.find("lock after 1000 ms"), std::string::npos) << notes;
}

TEST(LibcameraControls, FixedSetsTheAutomaticsOffAndTheValues) {
  const lc::ControlInfoMap offered = PiCameraModule3();
  lc::ControlList start(ctl::controls);
  LibcameraLockPlan lock;
  CameraControls wanted;
  wanted.exposure = AutoMode::kFixed;
  wanted.exposure_us = 10000;
  wanted.gain = 2.0;
  wanted.white_balance = AutoMode::kFixed;
  wanted.red_gain = 1.8;
  wanted.blue_gain = 1.5;
  wanted.focus = FocusMode::kAuto;
  const std::string notes = BuildStartControls(wanted, offered, start, lock);
  EXPECT_EQ(ExposureAutomatic(start), std::optional<bool>(false));
  EXPECT_EQ(start.get(ctl::ExposureTime), std::optional<int32_t>(10000));
  EXPECT_EQ(start.get(ctl::AnalogueGain), std::optional<float>(2.0f));
  EXPECT_EQ(start.get(ctl::AwbEnable), std::optional<bool>(false));
  const auto gains = start.get(ctl::ColourGains);
  ASSERT_TRUE(gains.has_value());
  EXPECT_FLOAT_EQ((*gains)[0], 1.8f);
  EXPECT_FLOAT_EQ((*gains)[1], 1.5f);
  EXPECT_EQ(start.get(ctl::AfMode), std::optional<int32_t>(ctl::AfModeContinuous));
  EXPECT_FALSE(start.get(ctl::LensPosition).has_value());
  EXPECT_FALSE(lock.any());
  EXPECT_EQ(notes.find("lock"), std::string::npos) << notes;
}

TEST(LibcameraControls, VimcOffersNoneOfThemAndGetsNothingButOneNoteEach) {
  const lc::ControlInfoMap offered = Vimc();
  lc::ControlList start(ctl::controls);
  LibcameraLockPlan lock;
  const std::string notes = BuildStartControls(CameraControls{}, offered, start, lock);
  EXPECT_TRUE(start.empty());
  EXPECT_FALSE(lock.any()) << "nothing to lock";
  EXPECT_EQ(notes,
            "exposure lock: not offered (no AeEnable or ExposureTimeMode, ExposureTime or "
            "AnalogueGain); white_balance lock: not offered (no AwbEnable or ColourGains); focus "
            "fixed: not offered (no AfMode or LensPosition: a fixed lens)");
  EXPECT_EQ(OfferedControls(offered), "none");
}

TEST(LibcameraControls, TheLockHoldsWhatTheMetadataSaysTheAutomaticsChose) {
  const lc::ControlInfoMap offered = PiCameraModule3();
  lc::ControlList metadata(ctl::controls);
  metadata.set(ctl::ExposureTime, int32_t{16600});
  metadata.set(ctl::AnalogueGain, 2.5f);
  const std::array<float, 2> chosen = {1.75f, 1.25f};
  metadata.set(ctl::ColourGains, lc::Span<const float, 2>(chosen));
  const LibcameraLockPlan lock{.exposure = true, .white_balance = true};

  const LibcameraHeld held = ReadChosen(metadata, lock);
  lc::ControlList request(ctl::controls);
  SetHeld(held, lock, offered, request);
  EXPECT_EQ(ExposureAutomatic(request), std::optional<bool>(false));
  EXPECT_EQ(request.get(ctl::ExposureTime), std::optional<int32_t>(16600));
  EXPECT_EQ(request.get(ctl::AnalogueGain), std::optional<float>(2.5f));
  EXPECT_EQ(request.get(ctl::AwbEnable), std::optional<bool>(false));
  const auto gains = request.get(ctl::ColourGains);
  ASSERT_TRUE(gains.has_value());
  EXPECT_FLOAT_EQ((*gains)[0], 1.75f);
  EXPECT_EQ(DescribeHeld(held),
            "locked: ExposureTime=16600, AnalogueGain=2.50, ColourGains=1.75,1.25");
}

TEST(LibcameraControls, AnExposureOnlyLockLeavesTheWhiteBalanceAlone) {
  const lc::ControlInfoMap offered = PiCameraModule3();
  lc::ControlList metadata(ctl::controls);
  metadata.set(ctl::ExposureTime, int32_t{9000});
  const std::array<float, 2> chosen = {1.75f, 1.25f};
  metadata.set(ctl::ColourGains, lc::Span<const float, 2>(chosen));
  const LibcameraLockPlan lock{.exposure = true, .white_balance = false};
  const LibcameraHeld held = ReadChosen(metadata, lock);
  EXPECT_FALSE(held.colour_gains.has_value());
  EXPECT_FALSE(held.gain.has_value()) << "not in the metadata";
  lc::ControlList request(ctl::controls);
  SetHeld(held, lock, offered, request);
  EXPECT_FALSE(request.get(ctl::AwbEnable).has_value());
  EXPECT_FALSE(request.get(ctl::AnalogueGain).has_value());
  EXPECT_EQ(request.get(ctl::ExposureTime), std::optional<int32_t>(9000));
}

TEST(LibcameraControls, ListCamerasNamesWhatTheCameraCanSet) {
  EXPECT_EQ(OfferedControls(PiCameraModule3()), "exposure gain white_balance focus frame_rate");
}

}  // namespace
}  // namespace fs::drivers
