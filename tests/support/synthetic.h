// Small synthetic scenes for tests: a real photo panned like a waving hand, with a light tool
// drawn fixed in the frame. Clips with full realism come from tools/clipgen; these are for
// precise control (stop the hand on frame 40, put a sticker on the lens on frame 60).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace fs::testing {

struct SceneSpec {
  cv::Size size{640, 480};
  int frames = 60;
  double speed_px = 12;  // background motion per frame while the hand waves
  int stop_after = -1;   // frame from which the hand is still (-1: never)
  bool plain = false;    // a low-texture surface instead of the photo
  // >= 0: the world dimmed to this mean grey, with world_contrast of its contrast (a dark
  // table, a crowd in the dark); the tool is drawn over it as it is.
  double world_grey = -1;
  double world_contrast = 1;
  bool tool = true;
  cv::Point tip{372, 238};  // where the drawn tool ends (farthest from the bottom-right corner)
  cv::Scalar bowl_bgr{215, 215, 215};  // the tool's bowl (a red one: a red-orange held tool)
  // A red target (r = 25 px) on the table, about here in the first frame: it moves with the
  // background (a target fixed in the frame would be held by the hand, and is no target).
  bool target = false;
  cv::Point target_at{150, 120};
};

// BGR frames; the tool enters from the bottom-right corner and ends at spec.tip.
std::vector<cv::Mat> MakeScene(const SceneSpec& spec);

}  // namespace fs::testing
