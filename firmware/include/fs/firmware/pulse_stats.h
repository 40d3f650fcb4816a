// Pulse widths measured from an edge log on the real clock (bench --realtime, run's summary):
// how far each pulse the wearer felt was from the width the policy asked for.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fs/drivers/tactors.h"
#include "fs/firmware/config.h"

namespace fs::firmware {

struct PulseStats {
  int pulses = 0;     // on edges paired with the next off edge of their line
  int preempted = 0;  // pulses cut short by a new cue (the pre-emption rule; not counted)
  int cut_at_stop = 0;  // pulses the end of the run turned off (not counted)
  double median_ms = 0;
  double p50_abs_error_ms = 0;  // |width - nominal|, nominal: the closest of `nominal_ms`
  double p99_abs_error_ms = 0;
  double max_abs_error_ms = 0;
};

// The widths the ring asks for, in ms: the wearer's guidance pulse, the alert's, and the state
// patterns'.
std::array<double, 3> NominalPulseWidthsMs(const Config& config);

// The q-quantile (0..1) of `v` by nearest rank; 0 when empty.
double SampleQuantile(std::vector<double> v, double q);

// `edges` in time order; a pulse still on at `stop_us` (when the run was stopped) is set apart.
// Not for the hot path: it sorts copies.
PulseStats MeasurePulses(std::span<const drivers::Edge> edges, std::span<const double> nominal_ms,
                         int64_t stop_us = INT64_MAX);

}  // namespace fs::firmware
