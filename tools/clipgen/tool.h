// The tool in the hand (private to tools/clipgen): a plastic spoon or fork drawn once, in its own
// frame, as an anti-aliased shaded sprite that each frame places in the image.
#pragma once

#include <opencv2/core.hpp>

#include "internal.h"

namespace fs::clipgen::internal {

// Premultiplied colour and coverage (CV_32FC4: B, G, R, alpha) in sprite pixels, where sprite
// pixel (i, j) is local (u, v) = (i + 0.5 - pad, j + 0.5 - half_v): u along the tool from the
// handle end (outside the image) to the tip, v across it.
struct Sprite {
  cv::Mat bgra;
  double pad = 0;
  double half_v = 0;
};

// The tool's sprite, tip_u long (sprite pixels, handle end to tip) and `scale` times its
// 640x480 size; the shape's proportions and then the plastic's colour come from rng.
Sprite MakeToolSprite(cv::RNG& rng, ToolKind kind, Distance distance, double tip_u, double scale);

// Diffuse and specular shading of base under the scene's light, for unit normal n (x across,
// y along, z toward the camera); each channel at most 255.
cv::Vec3d Shade(const cv::Vec3d& base, const cv::Vec3d& n, double ambient, double shininess,
                double specular);

// Over-composites a premultiplied BGRA patch onto an 8-bit BGR image region.
void CompositeOver(const cv::Mat& bgra, cv::Mat& bgr_roi);

}  // namespace fs::clipgen::internal
