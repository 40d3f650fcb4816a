#include "camera.h"

#include <cmath>

#include "fs/base/frame_size.h"

namespace fs::clipgen::internal {
namespace {

// Image pixels per desk pixel at the image centre for the base pose (a 65 px checker square
// shows as ~52 px).
constexpr double kCentreScale = 0.8;
// The camera looks along the finger, tilted from straight down toward the far side of the desk.
constexpr double kBasePitch = 30 * kDeg;
// RMS background speed at the image centre from translation alone (image px per second at
// 640x480); rotations add to it. About 13 px/frame at 30 fps, so most frames fall in the
// 5-25 px/frame range the detector needs.
constexpr double kWaveSpeed = 400;

}  // namespace

cv::Matx33d Camera::Rotation(const Pose& p) const {
  const double ch = std::cos(p.heading), sh = std::sin(p.heading);
  const double cp = std::cos(p.pitch), sp = std::sin(p.pitch);
  const double cr = std::cos(p.roll), sr = std::sin(p.roll);
  const cv::Matx33d heading(ch, sh, 0, -sh, ch, 0, 0, 0, 1);
  const cv::Matx33d pitch(1, 0, 0, 0, cp, sp, 0, -sp, cp);
  const cv::Matx33d roll(cr, sr, 0, -sr, cr, 0, 0, 0, 1);
  return roll * pitch * heading;
}

cv::Matx33d Camera::Homography(const Pose& p) const {
  const cv::Matx33d k(f_, 0, ppx_, 0, f_, ppy_, 0, 0, 1);
  const cv::Matx33d m(1, 0, -p.cx, 0, 1, -p.cy, 0, 0, p.height);
  return k * Rotation(p) * m;
}

cv::Point2d Camera::Project(const Pose& p, const cv::Vec3d& world, double* depth) const {
  const cv::Vec3d c = Rotation(p) * (world - cv::Vec3d(p.cx, p.cy, -p.height));
  *depth = c[2];
  if (c[2] <= 1e-9) return {-1e9, -1e9};
  return {f_ * c[0] / c[2] + ppx_, f_ * c[1] / c[2] + ppy_};
}

cv::Vec3d Camera::BackProject(const Pose& p, cv::Point2d image, double plane_z) const {
  const cv::Vec3d ray =
      Rotation(p).t() * cv::Vec3d((image.x - ppx_) / f_, (image.y - ppy_) / f_, 1);
  const double lambda = (plane_z + p.height) / ray[2];
  return cv::Vec3d(p.cx, p.cy, -p.height) + lambda * ray;
}

Pose Camera::Aim(Pose p, const cv::Vec3d& world, cv::Point2d image) const {
  const cv::Vec3d ray =
      Rotation(p).t() * cv::Vec3d((image.x - ppx_) / f_, (image.y - ppy_) / f_, 1);
  const double lambda = (world[2] + p.height) / ray[2];
  p.cx = world[0] - lambda * ray[0];
  p.cy = world[1] - lambda * ray[1];
  return p;
}

WavingPath::WavingPath(cv::RNG& rng, const Camera& camera, cv::Point2d look_at,
                       cv::Point2d image_centre) {
  // Distance along the optical axis to the desk at the image centre.
  const double axis_depth = kFocalPerWidth * kReferenceWidthPx / kCentreScale;
  base_.pitch = kBasePitch + Uniform(rng, -3, 3) * kDeg;
  base_.heading = Uniform(rng, -10, 10) * kDeg;
  base_.height = axis_depth * std::cos(base_.pitch);
  base_ = camera.Aim(base_, cv::Vec3d(look_at.x, look_at.y, 0), image_centre);

  x_ = MakeWaves(rng, 1, {1.0, 0.5, 0.25}, 0.30, 0.55);
  y_ = MakeWaves(rng, 1, {0.8, 0.45, 0.2}, 0.28, 0.50);
  // Scale translation so its RMS image speed at the centre is kWaveSpeed.
  const double world_speed = kWaveSpeed * axis_depth / (kFocalPerWidth * kReferenceWidthPx);
  const double gain = world_speed / std::sqrt(MeanSquareRate(x_) + MeanSquareRate(y_));
  for (Wave& w : x_) w.amp *= gain;
  for (Wave& w : y_) w.amp *= gain;
  heading_ = MakeWaves(rng, 5 * kDeg, {1.0, 0.4, 0.2}, 0.20, 0.40);
  pitch_ = MakeWaves(rng, 3 * kDeg, {1.0, 0.4, 0.2}, 0.25, 0.45);
  roll_ = MakeWaves(rng, 5 * kDeg, {1.0, 0.4, 0.2}, 0.20, 0.40);
  height_ = MakeWaves(rng, 0.05 * base_.height, {1.0, 0.4, 0.2}, 0.15, 0.35);
}

Pose WavingPath::At(double t) const {
  Pose p = base_;
  p.cx += Eval(x_, t);
  p.cy += Eval(y_, t);
  p.height += Eval(height_, t);
  p.heading += Eval(heading_, t);
  p.pitch += Eval(pitch_, t);
  p.roll += Eval(roll_, t);
  return p;
}

}  // namespace fs::clipgen::internal
