// One frame's decision, shared by the board loop and the bench so both do exactly the same work:
// vision (tool tip and target), the quadrant sums when contact may be near, then the policy's
// cue. No clock, no I/O, no allocation after Init().
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "fs/base/status.h"
#include "fs/firmware/config.h"
#include "fs/firmware/policy.h"
#include "fs/vision/analyzer.h"

namespace fs::firmware {

// What the ring saw and did on one frame: one row of the per-frame CSV (design §10).
struct FrameRecord {
  int32_t frame = 0;
  vision::ToolState tool = vision::ToolState::kNone;
  vision::ToolReason reason = vision::ToolReason::kWarmingUp;
  vision::Point tip;
  bool target = false;
  float target_x = -1;
  float target_y = -1;
  int32_t target_area = 0;
  bool contact = false;
  Motion motion = Motion::kNone;
  // The cue that started on this frame: the policy's decision, as RingState passed it on (a
  // cue decided while a state pattern played is recorded where it played; paused: none).
  Cue cue = Cue::kNone;
  Cue state = Cue::kNone;  // a state pattern the ring played on this frame (ring_state.h)
};

// The frame's record from what vision saw and the policy decided (Pipeline::Process's last step;
// the stage profile, tools/perf, makes the same calls one by one).
void FillRecord(FrameRecord& record, int32_t index, const vision::FrameAnalysis& a,
                const Decision& d);

class Pipeline {
 public:
  // Arena bytes Init() needs for this frame size.
  static size_t BytesNeeded(int width, int height, const Config& config);

  // Carves every buffer from `arena`; fails for sizes or parameters vision cannot take.
  vision::InitError Init(int width, int height, const Config& config, vision::Arena& arena);

  // The start-up the board loop and the bench share: allocates the arena (once, here; the
  // pipeline owns it) and Init()s from it. Errors are kInvalidArgument and name `source`, its
  // size and the settings to check. Start-up only.
  Status Start(int width, int height, const Config& config, const std::string& source);

  // Forgets the past: empty mean window, fresh policy. For a new pass, or after the camera
  // stalled (the background model no longer matches what the camera sees).
  void Reset();
  // Guides the tool tip or the finger from the next frame on (the wearer's command): a fresh
  // policy in that mode; the mean window is kept, so no warm-up.
  void SetMode(Mode mode);
  Mode mode() const { return config_.guidance.mode; }
  // The target's colour bounds from the next frame on (the setup page's learnt colour; the
  // caller checks colour.valid()). Kept across Reset(). No allocation.
  void SetTargetColour(const vision::ColourRange& colour);

  // One frame at loop time t_us. Fills `record`; the returned decision carries the pattern to
  // submit when decision.cue != Cue::kNone.
  Decision Process(const vision::YuvView& frame, int32_t index, int64_t t_us, FrameRecord& record);

  const vision::FrameAnalyzer& analyzer() const { return analyzer_; }

 private:
  std::unique_ptr<std::byte[]> arena_memory_;  // Start()'s arena; empty after a bare Init()
  Config config_;
  int width_ = 0;
  int height_ = 0;
  vision::FrameAnalyzer analyzer_;
  std::optional<Policy> policy_;  // re-made in place by Reset() (no heap)
};

}  // namespace fs::firmware
