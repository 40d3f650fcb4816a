// A camera, or a video file standing in for one. One small interface for every backend.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fs/base/status.h"

namespace fs::drivers {

// Pixel layouts a source may hand out. The loop takes 4:2:0 (what libcamera gives); sources that
// read something else convert into their own pool.
enum class PixelFormat : uint8_t {
  kI420,  // planar Y, U, V
  kNv12,  // planar Y, interleaved UV
};

// A frame lent by the source: valid until the next Read() or Close() on that source.
struct Frame {
  const uint8_t* y = nullptr;
  const uint8_t* u = nullptr;  // for kNv12, the interleaved UV plane (v = u + 1)
  const uint8_t* v = nullptr;
  int y_stride = 0;
  int chroma_stride = 0;
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kI420;
  int64_t timestamp_us = 0;  // capture time on the source's clock (clip time for files)
  uint64_t sequence = 0;     // frame number from the source, from 0
};

struct SourceInfo {
  std::string name;  // "video file clips/sample.avi", "libcamera imx219", ...
  int width = 0;
  int height = 0;
  double fps = 0;
  int64_t frame_count = -1;  // files only; -1 when unknown or live
  // Files: the size the file holds. It differs from width x height when the frames are scaled
  // down on input (VideoFileSource's fit); 0 for live cameras.
  int file_width = 0;
  int file_height = 0;
  // Live cameras: what each camera.* control was set to at open, or why it was not ("exposure
  // lock: ...; white_balance lock: ...; focus: not offered (...)"). Empty for files.
  std::string controls;
};

enum class ReadResult : uint8_t { kFrame, kEnd, kTimeout, kError };

// The camera's own automatics, which the mean-frame test needs held still: auto-exposure
// re-scales every pixel when the scene's brightness changes, auto white balance shifts the chroma
// the target test reads, and continuous autofocus hunts between the tool and the world behind it.
enum class AutoMode : uint8_t {
  kAuto,   // the camera's automatic, always running
  kLock,   // the automatic runs for settle_ms from the start, then what it chose is held
  kFixed,  // the values below from the start
};
// "auto", "lock", "fixed": the camera.* keys' own words, for the notes the sources write.
inline const char* AutoModeName(AutoMode m) {
  switch (m) {
    case AutoMode::kAuto:
      return "auto";
    case AutoMode::kLock:
      return "lock";
    case AutoMode::kFixed:
      return "fixed";
  }
  return "?";
}

enum class FocusMode : uint8_t {
  kFixed,  // held at focus_dioptres (libcamera) or v4l2_focus (V4L2)
  kAuto,   // continuous autofocus
};

// camera.* control keys. Each is applied only where the camera offers it; SourceInfo::controls
// says what was done. The two backends speak different units where noted.
struct CameraControls {
  AutoMode exposure = AutoMode::kLock;
  int exposure_us = 0;  // kFixed: exposure time (V4L2 in its 100 us steps)
  double gain = 0;      // kFixed: libcamera AnalogueGain (1 = none); V4L2 the driver's gain units
  AutoMode white_balance = AutoMode::kLock;
  double red_gain = 0;   // kFixed, libcamera: ColourGains red
  double blue_gain = 0;  // kFixed, libcamera: ColourGains blue
  int wb_kelvin = 0;     // kFixed, V4L2: white balance temperature
  FocusMode focus = FocusMode::kFixed;
  double focus_dioptres = 12;  // libcamera LensPosition, 1/m: 12 D is 8.3 cm, the tool's distance
  int v4l2_focus = -1;         // V4L2 focus_absolute in the driver's units (-1: leave it)
  int settle_ms = 1000;        // kLock: how long the automatics run before they are held
};

// What the config asks of a live camera. Sources pick the nearest mode the device offers and
// report what they got in info().
struct CameraOptions {
  std::string device;  // V4L2: "/dev/video0"; libcamera: camera id or index ("" or "0": first)
  int width = 640;
  int height = 480;
  double fps = 30;
  int timeout_ms = 1000;  // Read() returns kTimeout after this long without a frame
  int buffers = 4;        // buffers mapped once at start; the pool frames are lent from
  CameraControls controls;
};

// One camera a backend can see, for `fingersight list-cameras`.
struct CameraDescription {
  std::string backend;  // "v4l2" or "libcamera"
  std::string id;       // what goes in camera.device
  std::string description;
  std::string controls;  // the camera.* controls it can set: "exposure gain white_balance focus"
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const SourceInfo& info() const = 0;
  // Blocks until the next frame, the end of a file, or a timeout. The frame stays valid until
  // the next call. On kError, last_error() says what happened.
  virtual ReadResult Read(Frame& frame) = 0;
  virtual const std::string& last_error() const = 0;
  // Stops and starts the stream again after a timeout or error (live cameras). Frames lent
  // before are invalid afterwards.
  virtual Status Restart() { return Status::Unimplemented(info().name + " cannot be restarted"); }
  // Live cameras: info().controls plus what happened since (a lock taken, and at what values).
  // Not for the frame path: it builds a string.
  virtual std::string ControlsReport() const { return info().controls; }
};

}  // namespace fs::drivers
