// Fault injection through the driver interfaces. A live camera and a GPIO backend that fail on
// command, and a rig that runs the real Loop (tactor thread and all) at the camera's rate,
// injects one fault while a tactor line is on, and measures what the ring did.
//
// Times come from the real clock, so they are figures for the fault report
// (tests/bench/fault_report.cc), never assertions; the tests (fault_test.cc) check counters,
// reports, the order of edges and the lines' levels.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/tactors.h"
#include "fs/firmware/loop.h"

namespace fs::testing {

enum class Fault : uint8_t {
  kStall,         // no frames for 0.5 s, short of a restart
  kLongStall,     // no frames for 1.6 s: the loop restarts the camera after 1 s
  kDisconnect,    // Read() fails, the first 3 restarts fail too, then the camera is back
  kShortFrames,   // 0.5 s of frames half the size the loop was started for
  kShortRows,     // 0.5 s of frames whose stride is shorter than the width
  kWrongFormat,   // 0.5 s of frames in a pixel format the loop does not know
  kMissingPlane,  // 0.5 s of frames without a chroma plane
  kNoisePixels,   // 0.5 s of frames of noise (valid geometry: nothing to refuse)
  kGpioGlitch,    // the next 3 tactor writes are refused
  kGpioDown,      // every tactor write refused for 0.5 s; the lines keep their level
  kOverrunStorm,  // 1 s in which the loop's work per frame takes 2 frame periods
  kLoopHang,      // the loop thread blocks for 1 s inside one frame
};
const char* FaultName(Fault fault);
std::span<const Fault> AllFaults();

struct RigOptions {
  double fps = 30;
  int64_t warmup_us = 1'000'000;  // guidance first, then the fault at the next line on
  int64_t after_us = 2'000'000;   // run on this long after the fault ends
};

// Loop times in us (CLOCK_MONOTONIC minus the loop's origin, the edges' clock). -1: did not happen.
struct FaultResult {
  Fault fault = Fault::kStall;
  bool line_on_at_onset = false;  // the fault met a line on (the case that matters)
  // The fault reached the loop: the first bad read or frame, refused write, slow or hung frame;
  // for a stall, the time the first missing frame was due.
  int64_t onset_us = -1;
  int64_t all_off_us = -1;         // first time at or after the onset every line was off
  int64_t fault_end_us = -1;       // the device is healthy again
  int64_t first_on_after_us = -1;  // the first line on after the fault ended: guidance is back
  // Lines turned on between all_off_us and fault_end_us by a cue (guidance, alert, sequence),
  // and the state patterns that started then (the ring saying camera_lost, say).
  int on_edges_in_fault = 0;
  std::vector<firmware::Cue> states_in_fault;
  // Widths of the guidance pulses that started between onset_us and fault_end_us, us.
  std::vector<int64_t> guidance_widths_in_fault;
  int max_lines_on = 0;            // at once, over the whole run
  int64_t longest_on_us = 0;       // over the whole run
  int lines_on_at_end = 0;
  int faulty_frames = 0;  // broken frames the camera handed over
  firmware::LoopCounters loop;
  firmware::SchedulerCounters scheduler;
  firmware::TactorThreadCounters tactor;
  std::vector<std::string> faults;  // what the loop reported, once per episode
  std::vector<std::string> recoveries;
  std::vector<drivers::Edge> edges;  // every physical edge
  std::vector<firmware::PatternStart> starts;  // every pattern started, in time order
  Status status;
};

FaultResult RunFault(Fault fault, const RigOptions& options = {});

}  // namespace fs::testing
