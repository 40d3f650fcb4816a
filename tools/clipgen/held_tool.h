// The tool in the hand and the thumb on it (private to tools/clipgen). Both are drawn in camera
// coordinates, so they move with the camera; the tool only wobbles in the grip.
#pragma once

#include <opencv2/core.hpp>

#include "internal.h"
#include "tool.h"

namespace fs::clipgen::internal {

class HeldTool {
 public:
  // The tool from the spec's hand corner toward the image centre, `scale` times its 640x480
  // size; draws from the kTool stream.
  HeldTool(const ClipSpec& spec, double scale);

  // The tip without wobble, and the unit direction from the hand corner toward it.
  cv::Point2d nominal_tip() const { return corner_ + dir_ * tip_distance_; }
  cv::Point2d direction() const { return dir_; }

  // Composites the tool at time t and the thumb in front of it onto img (BGR, the frame size).
  // tool_mask (CV_8U, the frame size) becomes the visible tool, attached_mask the tool and the
  // thumb.
  void Draw(double t, cv::Mat& img, cv::Mat& tool_mask, cv::Mat& attached_mask);

  // The tool_mask pixel farthest from the hand corner, the first in raster order on ties;
  // (-1, -1) when the last Draw() showed no tool.
  cv::Point2d Tip(const cv::Mat& tool_mask) const;

 private:
  void SetUpTool(const ClipSpec& spec, double scale);
  void SetUpThumb(const ClipSpec& spec, double scale);
  void DrawTool(double t, cv::Mat& img, cv::Mat& tool_mask);

  cv::Point2d corner_, dir_, perp_, origin_;
  double tip_distance_ = 0;
  Sprite sprite_;
  Waves wobble_x_, wobble_y_, wobble_angle_;
  cv::Mat thumb_;  // CV_32FC4 premultiplied, over thumb_roi_
  cv::Rect thumb_roi_;
  cv::Mat patch_;      // the placed sprite
  cv::Rect tool_roi_;  // where the last Draw() placed it
};

}  // namespace fs::clipgen::internal
