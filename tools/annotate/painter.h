// The annotated frame's drawing: the overlays for one frame, from its record and the re-run's
// images (annotate.cc runs the pass and owns the writers). Private to tools/annotate.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <optional>

#include "fs/annotate/annotate.h"
#include "fs/firmware/config.h"
#include "fs/firmware/pipeline.h"
#include "fs/vision/analyzer.h"

namespace fs::annotate {

// Everything drawn on one frame that does not come from the record itself.
struct FrameExtras {
  const vision::ToolEstimate* tool = nullptr;  // the re-run's estimate
  const vision::ToolTracker* tracker = nullptr;
  const vision::TargetFinder* target = nullptr;
  std::optional<vision::Point> reference;  // quadrant centre when contact is imminent
  std::array<bool, kTactorCount> tactors{};
  firmware::Cue active_cue = firmware::Cue::kNone;
  firmware::Motion recent_motion = firmware::Motion::kNone;
  int frame = 0;
  double fps = 30;
  bool have_record = false;
};

class Painter {
 public:
  Painter(cv::Size size, const firmware::Config& config);
  void Draw(cv::Mat& img, const firmware::FrameRecord* record, const FrameExtras& x);

 private:
  static cv::Point Pt(vision::Point p) { return {p.x, p.y}; }
  int Px(double px) const { return std::max(1, static_cast<int>(std::lround(px * scale_))); }

  // The stationary mask tinted and the tool blob outlined, when the frame's mask means something:
  // while the window fills, or when the background does not move (everything is "stationary"),
  // the top bar says so instead of tinting the whole picture.
  void DrawVision(cv::Mat& img, const FrameExtras& x);

  // The cross through the reference point and the paper's location vector L on the picture; the
  // shares of c(x, y) per quadrant in a panel laid out like the quadrants.
  void DrawQuadrants(cv::Mat& img, vision::Point ref, const vision::TargetFinder& target);

  void DrawTarget(cv::Mat& img, const firmware::FrameRecord& r);

  void DrawTip(cv::Mat& img, const firmware::FrameRecord& r);

  void DrawMotion(cv::Mat& img, firmware::Motion m);

  void DrawTopBar(cv::Mat& img, const firmware::FrameRecord* r, const FrameExtras& x);

  void DrawTactors(cv::Mat& img, const FrameExtras& x);

  // The legend strip: each mark the frame may carry, drawn as it is drawn, and its name.
  void DrawLegend(cv::Mat& img);

  cv::Size size_;
  double scale_;
  Layout layout_;
  firmware::GuidanceParams guidance_;
  Hand hand_;
  cv::Mat blob_mask_;
};

// Whether a cue is one of the four directions (it has a tactor and an arrow).
bool IsDirection(firmware::Cue c);

}  // namespace fs::annotate
