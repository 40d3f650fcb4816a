// Private to tools/scenegen: the camera's control loops beyond the exposure steps (README.md
// "Camera settings"): an auto white balance that follows the scene's colour, and the focus
// (fixed at the tool, fixed at the world, or a continuous AF that hunts between them), with the
// blur and magnification each gives, derived from the lens. Host only; allocates.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "fs/scenegen/scenegen.h"
#include "scene_parts.h"

namespace fs::scenegen::detail {

// Per frame, the white balance's channel gains (B, G, R; G is 1), relative to what it settled on
// at frame 0, and the steps it took. All 1 and no steps when it is locked.
struct WhiteBalancePlan {
  std::vector<cv::Vec3f> gains;
  std::vector<CameraStep> steps;
};
WhiteBalancePlan PlanWhiteBalance(const Options& o, const cv::Mat& table,
                                  const std::vector<Pose>& poses);

// The ring camera's lens, drawn from the seed (camera.cc has the derivation).
struct Lens {
  double focal_mm = 1.7;
  double aperture_mm = 0.8;  // the entrance pupil's diameter, f / N
  double base_sigma = 0.6;   // the lens's and sensor's own blur at best focus, px
  double tool_mm = 85;       // the tool's head from the lens
  double near_mm = 85;       // the fixed near focus
  double world_mm = 320;     // the fixed world focus
};
Lens DrawLens(uint64_t seed);

// Per frame: the Gaussian blur of the tool and of the world (base included), and the image's
// scale about its centre (focus breathing: 1 at the near focus, smaller focused farther).
struct FocusPlan {
  std::vector<double> tool_sigma, world_sigma, magnification;
};
FocusPlan PlanFocus(const Options& o, const Lens& lens, const std::vector<Pose>& poses);

}  // namespace fs::scenegen::detail
