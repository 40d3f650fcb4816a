// The target (private to tools/clipgen): a red cherry-like sphere resting on the desk, so it
// moves with the background.
#pragma once

#include <opencv2/core.hpp>

#include "camera.h"

namespace fs::clipgen::internal {

// The sphere in the image.
struct TargetDraw {
  cv::Point2d centre;
  double radius = 0;  // image px
};

// Projects the sphere; radius 0 when it is behind the camera.
TargetDraw ProjectTarget(const Camera& camera, const Pose& pose, const cv::Vec3d& centre,
                         double world_radius);

// Soft contact shadow on the desk, slightly away from the light, then the shaded sphere, on a
// BGRA desk render made at `scale` times the camera's resolution. Draws nothing when the sphere
// or its shadow is behind the camera or far outside the frame.
void DrawTarget(const Camera& camera, const Pose& pose, const cv::Vec3d& centre,
                double world_radius, double scale, cv::Mat& img);

// Sets the pixels of mask (CV_8U) whose centre lies inside the projected sphere to 255, the
// rest to 0; returns their bounding region (empty when none can be).
cv::Rect TargetDisc(const TargetDraw& t, cv::Mat& mask);

}  // namespace fs::clipgen::internal
