#include "fs/firmware/pipeline.h"

namespace fs::firmware {

size_t Pipeline::BytesNeeded(int width, int height, const Config& config) {
  return vision::FrameAnalyzer::BytesNeeded(width, height, config.vision);
}

Status Pipeline::Start(int width, int height, const Config& config, const std::string& source) {
  const size_t bytes = BytesNeeded(width, height, config);
  arena_memory_ = std::make_unique<std::byte[]>(bytes);
  vision::Arena arena({arena_memory_.get(), bytes});
  if (const vision::InitError e = Init(width, height, config, arena);
      e != vision::InitError::kNone) {
    return Status::InvalidArgument("cannot start the vision pipeline for " + source + " (" +
                                   std::to_string(width) + "x" + std::to_string(height) +
                                   "): " + vision::Describe(e) +
                                   " (check camera.width/height, tool.* and target.*)");
  }
  return {};
}

vision::InitError Pipeline::Init(int width, int height, const Config& config,
                                 vision::Arena& arena) {
  config_ = config;
  width_ = width;
  height_ = height;
  const vision::InitError e = analyzer_.Init(width, height, config.vision, arena);
  if (e == vision::InitError::kNone) SetMode(config.guidance.mode);
  return e;
}

// Red held by the hand is a tool-mode idea: in reach mode no tool is held, and a target that the
// finger homes in on stays put in the frame while the world around it moves.
void Pipeline::SetMode(Mode mode) {
  config_.guidance.mode = mode;
  analyzer_.SetExcludeHeld(config_.vision.target.exclude_held && mode == Mode::kTool);
  policy_.emplace(config_.guidance, config_.contact,
                  ToolOrigin{config_.vision.tool.hand, config_.vision.tool.entry}, width_, height_);
}

void Pipeline::SetTargetColour(const vision::ColourRange& colour) {
  analyzer_.SetTargetColour(colour);
  config_.vision.target.SetColour(colour);
}

void Pipeline::Reset() {
  analyzer_.Reset();
  SetMode(config_.guidance.mode);  // a fresh policy in the current mode: one place makes it
}

Decision Pipeline::Process(const vision::YuvView& frame, int32_t index, int64_t t_us,
                           FrameRecord& record) {
  const vision::FrameAnalysis a = analyzer_.Process(frame, t_us);
  // The quadrant sums are a full pass over the target mask: only when contact may be near.
  vision::QuadrantSums q;
  const bool have_q = policy_->WantsQuadrants(a);
  // So is the world's shift around the target (the contact classifier's hand-moving rule).
  vision::WorldShift world;
  if (have_q) {
    q = analyzer_.target().Quadrants(policy_->Reference(a));
    if (policy_->WantsWorldShift(a)) world = analyzer_.WorldShiftAroundTarget(a);
  }
  const Decision d = policy_->Update(a, q, have_q, t_us, world);
  FillRecord(record, index, a, d);
  return d;
}

void FillRecord(FrameRecord& record, int32_t index, const vision::FrameAnalysis& a,
                const Decision& d) {
  record.frame = index;
  record.tool = a.tool.state;
  record.reason = a.tool.reason;
  record.tip = a.tool.tip;
  record.target = a.target.found;
  record.target_x = static_cast<float>(a.target.x);
  record.target_y = static_cast<float>(a.target.y);
  record.target_area = a.target.found ? a.target.area : 0;
  record.contact = d.contact;
  record.motion = d.motion;
  record.cue = d.cue;
}

}  // namespace fs::firmware
