// The camera.* controls on a libcamera camera (private to the camera module): the start-up
// ControlList for each setting, built only from the controls the camera lists (libcamera drops
// the others with a log line), the values a lock holds, read from a request's metadata, and the
// ControlList that holds them.
//
//   setting                  libcamera controls (those the camera offers)
//   exposure auto / lock     AeEnable = true (0.5 and later: ExposureTimeMode, AnalogueGainMode
//                            = Auto); lock: then AeEnable = false with ExposureTime and
//                            AnalogueGain from the metadata of the frame that ends settle_ms
//   exposure fixed           AeEnable = false (or the modes = Manual), ExposureTime, AnalogueGain
//   white_balance auto/lock  AwbEnable = true; lock: then AwbEnable = false with ColourGains from
//                            the metadata
//   white_balance fixed      AwbEnable = false, ColourGains = {red_gain, blue_gain}
//   focus fixed              AfMode = Manual, LensPosition = focus_dioptres
//   focus auto               AfMode = Continuous
//
// Controls a lock sets are sticky in libcamera: set once, on one request, they stay.
#pragma once

#include <libcamera/controls.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "fs/drivers/frame_source.h"

namespace fs::drivers {

struct LibcameraLockPlan {
  bool exposure = false;
  bool white_balance = false;
  bool any() const { return exposure || white_balance; }
};

// What the automatics had chosen when the lock was taken.
struct LibcameraHeld {
  std::optional<int32_t> exposure_us;
  std::optional<float> gain;
  std::optional<std::array<float, 2>> colour_gains;  // red, blue
};

// Fills `start` (the ControlList given to Camera::start()) and says what it did, per setting, or
// why not ("focus fixed: not offered (no AfMode or LensPosition)").
std::string BuildStartControls(const CameraControls& wanted,
                               const libcamera::ControlInfoMap& offered,
                               libcamera::ControlList& start, LibcameraLockPlan& lock);

// From a completed request's metadata. No allocation.
LibcameraHeld ReadChosen(const libcamera::ControlList& metadata, const LibcameraLockPlan& lock);

// The automatics off and the held values, into a request's controls (or the start list, after a
// restart). Only controls `offered` lists.
void SetHeld(const LibcameraHeld& held, const LibcameraLockPlan& lock,
             const libcamera::ControlInfoMap& offered, libcamera::ControlList& into);

// "locked: ExposureTime=16600, AnalogueGain=2.00, ColourGains=1.80,1.50".
std::string DescribeHeld(const LibcameraHeld& held);

// The camera.* controls a camera can act on, for list-cameras: "exposure gain white_balance
// focus frame_rate", or "none".
std::string OfferedControls(const libcamera::ControlInfoMap& offered);

}  // namespace fs::drivers
