#include "fs/firmware/summary.h"

#include <cmath>

#include "fs/firmware/contact.h"
#include "fs/firmware/policy.h"

namespace fs::firmware {

const char* Version() { return FS_VERSION; }

Json EffectiveConfigJson(const Config& config) {
  Json effective = Json::object();
  for (const auto& [key, value] : KeyValues(config)) effective[std::string(key)] = value;
  return effective;
}

Json SummaryHead(std::string_view command, const drivers::SourceInfo& source, const Config& config,
                 uint64_t frames) {
  const vision::ToolParams& p = config.vision.tool;
  Json j;
  j["schema"] = kSummarySchema;
  j["command"] = command;
  j["version"] = Version();
  j["source"] = {{"name", source.name},
                 {"width", source.width},
                 {"height", source.height},
                 {"fps", source.fps}};
  if (source.file_width > 0 &&
      (source.file_width != source.width || source.file_height != source.height)) {
    j["source"]["scaled_from"] = {{"width", source.file_width}, {"height", source.file_height}};
    j["source"]["scale"] = SignificantFigures(
        static_cast<double>(source.width) / static_cast<double>(source.file_width), 4);
  }
  if (!source.controls.empty()) j["source"]["controls"] = source.controls;
  j["config"] = EffectiveConfigJson(config);
  j["tool"] = {{"n", p.n},
               {"h", p.h},
               {"k", p.k},
               {"hand", p.hand == Hand::kRight ? "right" : "left"},
               {"entry", p.entry == Entry::kCorner ? "corner" : "bottom"}};
  j["frames"] = frames;
  return j;
}

PerceptionCounts CountPerception(std::span<const FrameRecord> records) {
  PerceptionCounts c;
  c.frames = records.size();
  for (const FrameRecord& r : records) {
    c.tool += r.tool != vision::ToolState::kNone;
    c.held += r.tool == vision::ToolState::kHeld;
    c.target += r.target;
  }
  return c;
}

Json PerceptionJson(std::span<const FrameRecord> records) {
  Json cues = Json::object();
  Json motions = Json::object();
  for (Motion m :
       {Motion::kMiss, Motion::kBump, Motion::kRollLeft, Motion::kRollRight, Motion::kUnsure}) {
    motions[MotionName(m)] = 0;
  }
  // Why the tracker did or did not believe the frames, by reason: what kept the ring silent.
  Json reasons = Json::object();
  for (const FrameRecord& r : records) {
    const char* reason = vision::Describe(r.reason);
    reasons[reason] = reasons.value(reason, 0) + 1;
    if (r.cue != Cue::kNone) cues[CueName(r.cue)] = cues.value(CueName(r.cue), 0) + 1;
    if (r.motion != Motion::kNone) {
      motions[MotionName(r.motion)] = motions[MotionName(r.motion)].get<int>() + 1;
    }
  }
  const PerceptionCounts c = CountPerception(records);
  return {{"tool_detect_rate", c.Rate(c.tool)},
          {"tool_held_rate", c.Rate(c.held)},
          {"target_detect_rate", c.Rate(c.target)},
          {"tool_reasons", reasons},
          {"cues", cues},
          {"motions", motions}};
}

Json CountersJson(const CounterRegistry& registry) {
  Json j = Json::object();
  for (const NamedCounter& c : registry.entries()) j[std::string(c.name)] = *c.value;
  return j;
}

double SignificantFigures(double v, int figures) {
  if (v == 0 || !std::isfinite(v)) return v;
  const double scale = std::pow(10.0, figures - 1 - std::floor(std::log10(std::fabs(v))));
  return std::round(v * scale) / scale;
}

double ToMicrosecond(double ms) { return std::round(ms * 1000.0) / 1000.0; }

double ToHundredthPx(double px) { return std::round(px * 100.0) / 100.0; }

Json DurationsMsJson(const LatencyHistogram& ns) {
  const auto ms = [](int64_t v) { return static_cast<double>(v) / 1e6; };
  return {{"median", SignificantFigures(ms(ns.Estimate(0.5)), 3)},
          {"p99", SignificantFigures(ms(ns.Estimate(0.99)), 3)},
          {"max", ToMicrosecond(ms(ns.max()))},
          {"samples", ns.count()}};
}

Json PulsesJson(const PulseStats& p) {
  // Widths come from the edge log's microsecond stamps.
  return {{"count", p.pulses},
          {"preempted", p.preempted},
          {"cut_at_stop", p.cut_at_stop},
          {"unattributed", p.unattributed},
          {"median_ms", ToMicrosecond(p.median_ms)},
          {"abs_error_p50_ms", ToMicrosecond(p.p50_abs_error_ms)},
          {"abs_error_p99_ms", ToMicrosecond(p.p99_abs_error_ms)},
          {"abs_error_max_ms", ToMicrosecond(p.max_abs_error_ms)}};
}

Json RecordingJson(const drivers::RecordingTactors& recorder) {
  return {{"edges", recorder.edges().size()},
          {"edges_dropped", recorder.dropped()},
          {"lines_on_at_exit", recorder.lines_on()}};
}

}  // namespace fs::firmware
