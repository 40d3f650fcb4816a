// The camera over the desk and how the hand moves it (private to tools/clipgen). World: x right,
// y toward the wearer, z down into the desk (the desk is z = 0, the camera at z = -height).
// Angles in radians.
#pragma once

#include <opencv2/core.hpp>

#include "internal.h"

namespace fs::clipgen::internal {

struct Pose {
  double cx = 0;
  double cy = 0;
  double height = 0;
  double heading = 0;  // about the vertical
  double pitch = 0;    // from straight down toward -y (the far side of the desk)
  double roll = 0;     // about the optical axis
};

// f applied field by field.
template <class F>
Pose Combine(const Pose& a, const Pose& b, F f) {
  return {f(a.cx, b.cx),           f(a.cy, b.cy),       f(a.height, b.height),
          f(a.heading, b.heading), f(a.pitch, b.pitch), f(a.roll, b.roll)};
}

// A pinhole with a 60-degree horizontal field, principal point at the image centre.
class Camera {
 public:
  Camera(int width, int height)
      : f_(kFocalPerWidth * width), ppx_((width - 1) * 0.5), ppy_((height - 1) * 0.5) {}

  double focal() const { return f_; }

  cv::Matx33d Rotation(const Pose& p) const;

  // Desk plane (z = 0) to image.
  cv::Matx33d Homography(const Pose& p) const;

  // Image position of a world point; *depth <= 0 means behind the camera.
  cv::Point2d Project(const Pose& p, const cv::Vec3d& world, double* depth) const;

  // Where the ray through an image point meets the plane z = plane_z.
  cv::Vec3d BackProject(const Pose& p, cv::Point2d image, double plane_z) const;

  // Slides the camera over the desk (height and angles kept) until world lands on image.
  Pose Aim(Pose p, const cv::Vec3d& world, cv::Point2d image) const;

 private:
  double f_;
  double ppx_;
  double ppy_;
};

// A point through a homography.
inline cv::Point2d Apply(const cv::Matx33d& h, cv::Point2d p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

// "Spontaneous, smooth" waving (seed 001 §2.2.1): translation, heading, pitch, roll and height
// each follow a sum of sinusoids.
class WavingPath {
 public:
  WavingPath() = default;
  // Draws from rng; the base pose sees look_at (on the desk) at image_centre.
  WavingPath(cv::RNG& rng, const Camera& camera, cv::Point2d look_at, cv::Point2d image_centre);

  Pose At(double t) const;
  const Pose& base() const { return base_; }

 private:
  Pose base_;
  Waves x_, y_, heading_, pitch_, roll_, height_;
};

}  // namespace fs::clipgen::internal
