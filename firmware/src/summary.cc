#include "fs/firmware/summary.h"

#include "fs/firmware/contact.h"
#include "fs/firmware/policy.h"

namespace fs::firmware {

Json SummaryHead(std::string_view command, const drivers::SourceInfo& source, const Config& config,
                 uint64_t frames) {
  const vision::ToolParams& p = config.vision.tool;
  Json j;
  j["schema"] = kSummarySchema;
  j["command"] = command;
  j["version"] = FS_VERSION;
  j["source"] = {{"name", source.name},
                 {"width", source.width},
                 {"height", source.height},
                 {"fps", source.fps}};
  if (!source.controls.empty()) j["source"]["controls"] = source.controls;
  // Every key as --set reads it: the run can be repeated from its summary alone.
  Json effective = Json::object();
  for (const auto& [key, value] : KeyValues(config)) effective[std::string(key)] = value;
  j["config"] = effective;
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
  for (const FrameRecord& r : records) {
    if (r.cue != Cue::kNone) cues[CueName(r.cue)] = cues.value(CueName(r.cue), 0) + 1;
    if (r.motion != Motion::kNone) {
      motions[MotionName(r.motion)] = motions[MotionName(r.motion)].get<int>() + 1;
    }
  }
  const PerceptionCounts c = CountPerception(records);
  return {{"tool_detect_rate", c.Rate(c.tool)},
          {"tool_held_rate", c.Rate(c.held)},
          {"target_detect_rate", c.Rate(c.target)},
          {"cues", cues},
          {"motions", motions}};
}

Json CountersJson(const CounterRegistry& registry) {
  Json j = Json::object();
  for (const NamedCounter& c : registry.entries()) j[std::string(c.name)] = *c.value;
  return j;
}

Json DurationsMsJson(const LatencyHistogram& ns) {
  return {{"median", static_cast<double>(ns.Quantile(0.5)) / 1e6},
          {"p99", static_cast<double>(ns.Quantile(0.99)) / 1e6},
          {"max", static_cast<double>(ns.max()) / 1e6},
          {"samples", ns.count()}};
}

Json PulsesJson(const PulseStats& p) {
  return {{"count", p.pulses},
          {"preempted", p.preempted},
          {"cut_at_stop", p.cut_at_stop},
          {"unattributed", p.unattributed},
          {"median_ms", p.median_ms},
          {"abs_error_p50_ms", p.p50_abs_error_ms},
          {"abs_error_p99_ms", p.p99_abs_error_ms},
          {"abs_error_max_ms", p.max_abs_error_ms}};
}

Json RecordingJson(const drivers::RecordingTactors& recorder) {
  return {{"edges", recorder.edges().size()},
          {"edges_dropped", recorder.dropped()},
          {"lines_on_at_exit", recorder.lines_on()}};
}

}  // namespace fs::firmware
