// One frame in, tool and target out: the vision half of the per-frame pipeline.
// Not thread-safe; the loop thread owns it. Process() never allocates.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fs/vision/image.h"
#include "fs/vision/status.h"
#include "fs/vision/target.h"
#include "fs/vision/tool_tracker.h"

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

}  // namespace fs::vision
