// Pulse widths measured from an edge log on the real clock (bench --realtime, run's summary):
// how far each pulse the wearer felt was from the width its pattern asked for.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fs/drivers/tactors.h"
#include "fs/firmware/scheduler.h"

namespace fs::firmware {

struct PulseStats {
  int pulses = 0;        // on edges paired with the next off edge of their line
  int preempted = 0;     // pulses cut short by a new cue (the pre-emption rule; not counted)
  int cut_at_stop = 0;   // pulses the end of the run turned off (not counted)
  int unattributed = 0;  // pulses outside every logged pattern (a full start log; not counted)
  double median_ms = 0;
  double p50_abs_error_ms = 0;  // |width - asked|, asked: the on time of the pulse's own pattern
  double p99_abs_error_ms = 0;
  double max_abs_error_ms = 0;
};

// The q-quantile (0..1) of `v` by nearest rank; 0 when empty.
double SampleQuantile(std::vector<double> v, double q);

// `edges` and `starts` (the scheduler's start log) in time order, on one clock. A pulse belongs
// to the last pattern started at or before its on edge, if it lies inside that pattern's length
// (plus a frame of slack); its error is against that pattern's on time, so a 90 ms guidance
// pulse cut to 40 ms is 50 ms off, not a perfect alert. A pulse still on at `stop_us` (when the
// run was stopped) is set apart. Not for the hot path: it sorts copies.
PulseStats MeasurePulses(std::span<const drivers::Edge> edges, std::span<const PatternStart> starts,
                         int64_t stop_us = INT64_MAX);

}  // namespace fs::firmware
