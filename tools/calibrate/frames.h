// Reading a calibration's frames, shared by the aim (calibrate.cc) and the colour (colour.cc).
#pragma once

#include <string>

#include "fs/base/status.h"
#include "fs/drivers/frame_source.h"

namespace fs::calibrate {

// The next frame of `source`, `read` frames in: true with a frame, false at the end of a clip.
// A camera that times out or fails is an error naming it and what to check.
Result<bool> ReadCalibrationFrame(drivers::FrameSource& source, int read, drivers::Frame& frame);

// A calibration is recorded at one size: a frame of another size is an error.
Status CheckSameSize(const std::string& name, int index, const drivers::Frame& frame, int width,
                     int height);

}  // namespace fs::calibrate
