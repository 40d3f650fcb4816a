#include "fs/firmware/pipeline.h"

namespace fs::firmware {

size_t Pipeline::BytesNeeded(int width, int height, const Config& config) {
  return vision::FrameAnalyzer::BytesNeeded(width, height, config.vision);
}

vision::InitError Pipeline::Init(int width, int height, const Config& config,
                                 vision::Arena& arena) {
  config_ = config;
  width_ = width;
  height_ = height;
  const vision::InitError e = analyzer_.Init(width, height, config.vision, arena);
  if (e == vision::InitError::kNone) Reset();
  return e;
}

void Pipeline::Reset() {
  analyzer_.Reset();
  policy_.emplace(config_.guidance, config_.contact, config_.vision.tool.hand, width_, height_);
}

Decision Pipeline::Process(const vision::YuvView& frame, int32_t index, int64_t t_us,
                           FrameRecord& record) {
  const vision::FrameAnalysis a = analyzer_.Process(frame, t_us);
  // The quadrant sums are a full pass over the target mask: only when contact may be near.
  vision::QuadrantSums q;
  const bool have_q = policy_->WantsQuadrants(a);
  if (have_q) q = analyzer_.target().Quadrants(policy_->Reference(a));
  const Decision d = policy_->Update(a, q, have_q, t_us);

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
  return d;
}

}  // namespace fs::firmware
