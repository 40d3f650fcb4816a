// One frame in, tool and target out: the vision half of the per-frame pipeline.
// Not thread-safe; the loop thread owns it. Process() never allocates.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>

#include "fs/base/frame_size.h"
#include "fs/vision/image.h"
#include "fs/vision/status.h"
#include "fs/vision/target.h"
#include "fs/vision/tool_tracker.h"
#include "fs/vision/world_shift.h"

namespace fs::vision {

struct AnalyzerParams {
  ToolParams tool;
  TargetParams target;
};

struct FrameAnalysis {
  ToolEstimate tool;
  TargetEstimate target;
};

class FrameAnalyzer {
 public:
  static size_t BytesNeeded(int width, int height, const AnalyzerParams& params) {
    return ToolTracker::BytesNeeded(width, height, params.tool) +
           TargetFinder::BytesNeeded(width, height);
  }
  [[nodiscard]] InitError Init(int width, int height, const AnalyzerParams& params, Arena& arena) {
    if (InitError e = tool_.Init(width, height, params.tool, arena); e != InitError::kNone) {
      return e;
    }
    return target_.Init(width, height, params.target, arena);
  }

  FrameAnalysis Process(const YuvView& frame, int64_t t_us) {
    FrameAnalysis a;
    a.tool = tool_.Process(frame.y, t_us);
    a.target = target_.Process(frame, tool_.Held(a.tool));
    return a;
  }

  // WorldShiftAroundTarget(tool(), a), below.
  WorldShift WorldShiftAroundTarget(const FrameAnalysis& a) const;

  void Reset() {
    tool_.Reset();
    target_.Reset();
  }
  void SetExcludeHeld(bool on) { target_.set_exclude_held(on); }
  void SetTargetColour(const ColourRange& colour) { target_.set_colour(colour); }
  const ToolTracker& tool() const { return tool_; }
  const TargetFinder& target() const { return target_; }

 private:
  ToolTracker tool_;
  TargetFinder target_;
};

// The world's shift around the target since the last frame (world_shift.h), leaving out the
// target and, when the background moved, what stayed put in the image (the tool, the fingers).
// Unknown without a target or two frames. Up to about 0.25 M sample differences: the caller asks
// only near contact.
inline WorldShift WorldShiftAroundTarget(const ToolTracker& tool, const FrameAnalysis& a) {
  if (!a.target.found || tool.frames() < 2) return {};
  const ImageView now = tool.Frame(0);
  const double scale = ReferenceScale(now.width);
  WorldShiftParams params;
  params.outer_px = static_cast<int>(params.outer_px * scale + 0.5);
  params.max_px = static_cast<int>(params.max_px * scale + 0.5);
  // The target's radius from its area, and a margin for its shadow and blur.
  const int inner = static_cast<int>(1.5 * std::sqrt(a.target.area / std::numbers::pi) + 4 * scale);
  return MeasureWorldShift(
      tool.Frame(1), now, BackgroundMoved(a.tool) ? &tool.stationary() : nullptr,
      {static_cast<int>(a.target.x), static_cast<int>(a.target.y)}, inner, params);
}

inline WorldShift FrameAnalyzer::WorldShiftAroundTarget(const FrameAnalysis& a) const {
  return vision::WorldShiftAroundTarget(tool_, a);
}

}  // namespace fs::vision
