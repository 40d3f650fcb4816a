// `fingersight run`: the ring itself. Opens the configured camera (libcamera, V4L2, or a video
// file standing in for it) and tactor backend (GPIO, or the recording backend), runs the loop
// until a stop signal, the end of a file, or --for, and leaves every line off on the way out.
#pragma once

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/frame_source.h"
#include "fs/drivers/tactors.h"
#include "fs/firmware/config.h"

namespace fs::firmware {

struct RunOptions {
  std::string edges;     // recording backend: write every edge here at the end (t_us,tactor,state)
  std::string csv;       // per-frame records (the bench's columns)
  std::string summary;   // JSON: counters, stage timings
  double run_for_s = 0;  // 0: until stopped
  bool loop_video = false;  // camera.source = file: start the clip again when it ends
  // After a run that ended by itself (--for, end of file), keep the tactor lines requested, all
  // off, this long before exiting: a test can then read them while they are still held (once
  // released, a simulator shows its pull, whatever the ring did). A stop signal ends it early.
  double hold_lines_s = 0;
  std::FILE* log = stderr;  // one line per fault and recovery, and the final report
};

// Returns the first error that stopped the ring from starting or running. Every tactor line is
// off when it returns, on every path.
Status RunRing(const Config& config, const RunOptions& options, const std::atomic<bool>& stop);

// The tactor backend tactors.backend names: GPIO lines, or the recording backend with fixed
// storage (edges past `record_capacity` are counted, not stored).
struct Tactors {
  std::unique_ptr<drivers::TactorOutput> output;
  std::vector<drivers::Edge> storage;
  drivers::RecordingTactors* recorder = nullptr;  // set for the recording backend
  std::string name;                               // "gpiochip0" or "the recording backend"
};
Status OpenTactors(const Config& config, size_t record_capacity, Tactors& out);

// Opens the source camera.source names (for `run` and tests). Live cameras get a Read() timeout
// of the stall time, so a stall is noticed within it.
Result<std::unique_ptr<drivers::FrameSource>> OpenCameraSource(const Config& config);

// `fingersight safe-off`: every configured line driven off from this process.
// hold_lines_s: keep the lines requested, all off, this long before releasing them (tests).
Status SafeOff(const Config& config, double hold_lines_s = 0);

// `fingersight list-cameras`: one line per camera libcamera and V4L2 see, or a line saying there
// is none and what to check. Returns false when there is none.
bool ListCameras(std::FILE* out);

}  // namespace fs::firmware
