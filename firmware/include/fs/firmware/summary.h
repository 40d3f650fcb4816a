// The one summary schema that `fingersight run --summary` and `fingersight bench --summary`
// write (README "Summary JSON"). Sections either command can fill have one shape here; a
// section a run cannot measure is left out, never written as zeros:
//
//   schema, command          1, "run" | "bench"
//   version, config          the program's version; every key as --set reads it
//   source                   name, width, height, fps; scaled_from {width, height} and scale
//                            when a larger video was scaled down on input (camera.fit_*)
//   tool                     n, h, k, hand (the mean-frame parameters in force)
//   frames                   frames processed
//   perception               tool/held/target rates, the tracker's reasons by frame count
//                            (tool_reasons), cues and motions by class (when the frames'
//                            records were kept: bench always, run with --csv)
//   counters                 every registered counter by name (counters.h)
//   timing_ms                {stage: {median, p99, max, samples}}: per-frame stages, in ms (every
//                            time in a summary is in ms, its key says so: *_ms or a *_ms table)
//   pulses                   widths measured from the edge log on the real clock (run on the
//                            recording backend, bench --realtime)
//   tactors                  edges, edges_dropped, lines_on_at_exit (the recording backend)
//
// Each command adds its own sections after these (run: state, stop_signal; bench: cue
// latency, truth).
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string_view>

#include "fs/drivers/frame_source.h"
#include "fs/drivers/tactors.h"
#include "fs/firmware/config.h"
#include "fs/firmware/counters.h"
#include "fs/firmware/pipeline.h"
#include "fs/firmware/pulse_stats.h"
#include "fs/firmware/stats.h"

namespace fs::firmware {

inline constexpr int kSummarySchema = 1;

using Json = nlohmann::ordered_json;

// The program's version ("0.1.0"), for every file that records what wrote it.
const char* Version();
// Every key as --set reads it, {"tool.h": "13", ...}: a run can be repeated from it alone.
Json EffectiveConfigJson(const Config& config);

// schema, command, source, tool and frames: the head every summary starts with.
Json SummaryHead(std::string_view command, const drivers::SourceInfo& source, const Config& config,
                 uint64_t frames);
// Frames with a tool (seen or held), with a held tip, and with a target.
struct PerceptionCounts {
  size_t frames = 0;
  size_t tool = 0;
  size_t held = 0;
  size_t target = 0;
  double Rate(size_t n) const { return frames > 0 ? static_cast<double>(n) / frames : 0.0; }
};
PerceptionCounts CountPerception(std::span<const FrameRecord> records);
Json PerceptionJson(std::span<const FrameRecord> records);
Json CountersJson(const CounterRegistry& registry);
// A duration histogram (ns) in ms: median, p99, max, samples. The quantiles are the bucket
// middles (LatencyHistogram::Estimate), to three significant figures: the buckets are 1/64 to
// 1/128 of the value wide, so a fourth figure would be noise (33.4, not 33.554431). max is
// recorded exactly and given to the microsecond.
Json DurationsMsJson(const LatencyHistogram& ns);
// `v` to `figures` significant figures (0 stays 0).
double SignificantFigures(double v, int figures);
// A time in ms measured on a microsecond clock (edge logs), to the microsecond: 0.016, not
// 0.016000000000005343.
double ToMicrosecond(double ms);
// A pixel error averaged over frames of whole-pixel tips, to 0.01 px: what such a mean can mean.
double ToHundredthPx(double px);
Json PulsesJson(const PulseStats& pulses);
Json RecordingJson(const drivers::RecordingTactors& recorder);

}  // namespace fs::firmware
