// Drawing the target and its exact disc.
#include "target.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "tool.h"

namespace fs::clipgen::internal {
namespace {

using ShadowRing = std::array<cv::Point2d, 16>;

// The outline of the contact shadow on the desk (image pixels at `scale`). Returns false when
// part of it is behind the camera.
bool ProjectShadow(const Camera& camera, const Pose& pose, const cv::Vec3d& centre,
                   double world_radius, double scale, ShadowRing& ring) {
  for (size_t i = 0; i < ring.size(); ++i) {
    const double a = 2 * kPi * static_cast<double>(i) / ring.size();
    const cv::Vec3d g(centre[0] + world_radius * (0.25 + 0.95 * std::cos(a)),
                      centre[1] + world_radius * (0.2 + 0.95 * std::sin(a)), 0);
    double depth = 0;
    // Pixel centres are at integers at both resolutions.
    ring[i] =
        (camera.Project(pose, g, &depth) + cv::Point2d(0.5, 0.5)) * scale - cv::Point2d(0.5, 0.5);
    if (depth <= 0) return false;
  }
  return true;
}

// Darkens the desk inside the ring, blurred by a third of the sphere's image radius.
void DrawShadow(const ShadowRing& ring, double radius, cv::Mat& img) {
  cv::Rect2d box(ring[0], ring[0]);
  for (const cv::Point2d& p : ring) box |= cv::Rect2d(p, cv::Size2d(1, 1));
  const double blur = std::max(1.0, 0.3 * radius);
  const cv::Rect shadow_roi =
      cv::Rect(static_cast<int>(box.x - 3 * blur), static_cast<int>(box.y - 3 * blur),
               static_cast<int>(box.width + 6 * blur), static_cast<int>(box.height + 6 * blur)) &
      cv::Rect(0, 0, img.cols, img.rows);
  if (shadow_roi.area() <= 0) return;
  cv::Mat mask(shadow_roi.size(), CV_32F, cv::Scalar(0));
  std::array<cv::Point, 16> pts;
  for (size_t i = 0; i < ring.size(); ++i) {
    pts[i] = cv::Point(static_cast<int>(std::lround((ring[i].x - shadow_roi.x) * 16)),
                       static_cast<int>(std::lround((ring[i].y - shadow_roi.y) * 16)));
  }
  cv::fillConvexPoly(mask, pts.data(), static_cast<int>(pts.size()), cv::Scalar(1), cv::LINE_AA, 4);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), blur);
  cv::Mat roi = img(shadow_roi);
  for (int y = 0; y < roi.rows; ++y) {
    const float* m = mask.ptr<float>(y);
    cv::Vec4b* d = roi.ptr<cv::Vec4b>(y);
    for (int x = 0; x < roi.cols; ++x) {
      const float k = 1 - 0.45f * m[x];
      for (int c = 0; c < 3; ++c) d[x][c] = cv::saturate_cast<uchar>(d[x][c] * k);
    }
  }
}

// The shaded sphere with an analytically anti-aliased edge.
void DrawSphere(const TargetDraw& t, cv::Mat& img) {
  // Brightest diffuse colour ~ BGR (42, 35, 225); the rim falls to dark red.
  static const cv::Vec3d kRed(38, 32, 205);
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::floor(t.centre.x - t.radius - 2)),
               static_cast<int>(std::floor(t.centre.y - t.radius - 2)),
               static_cast<int>(2 * t.radius + 5), static_cast<int>(2 * t.radius + 5)) &
      cv::Rect(0, 0, img.cols, img.rows);
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    cv::Vec4b* d = img.ptr<cv::Vec4b>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double dx = (x - t.centre.x) / t.radius;
      const double dy = (y - t.centre.y) / t.radius;
      const double dist = std::hypot(dx, dy);
      const double cover = Clamp01((1 - dist) * t.radius + 0.5);  // analytic edge coverage
      if (cover <= 0) continue;
      const double nz = std::sqrt(std::max(0.0, 1 - dist * dist));
      const cv::Vec3d c = Shade(kRed, cv::Vec3d(dx, dy, nz), 0.25, 40, 0.45);
      for (int ch = 0; ch < 3; ++ch) {
        d[x][ch] = cv::saturate_cast<uchar>(Lerp(d[x][ch], c[ch], cover));
      }
    }
  }
}

}  // namespace

TargetDraw ProjectTarget(const Camera& camera, const Pose& pose, const cv::Vec3d& centre,
                         double world_radius) {
  double depth = 0;
  const cv::Point2d p = camera.Project(pose, centre, &depth);
  if (depth <= world_radius) return {};
  return {p, camera.focal() * world_radius / depth};
}

void DrawTarget(const Camera& camera, const Pose& pose, const cv::Vec3d& centre,
                double world_radius, double scale, cv::Mat& img) {
  TargetDraw t = ProjectTarget(camera, pose, centre, world_radius);
  // Pixel centres are at integers at both resolutions.
  t.centre = (t.centre + cv::Point2d(0.5, 0.5)) * scale - cv::Point2d(0.5, 0.5);
  t.radius *= scale;
  // Far outside the frame (where pixel coordinates could overflow an int) there is no
  // sphere and no shadow to draw.
  const double reach = 3 * t.radius;
  if (t.radius <= 0.5 || t.centre.x < -reach || t.centre.y < -reach ||
      t.centre.x > img.cols + reach || t.centre.y > img.rows + reach) {
    return;
  }
  ShadowRing ring;
  if (!ProjectShadow(camera, pose, centre, world_radius, scale, ring)) return;
  DrawShadow(ring, t.radius, img);
  DrawSphere(t, img);
}

cv::Rect TargetDisc(const TargetDraw& t, cv::Mat& mask) {
  mask.setTo(0);
  if (t.radius <= 0.5 || t.centre.x < -t.radius || t.centre.y < -t.radius ||
      t.centre.x > mask.cols + t.radius || t.centre.y > mask.rows + t.radius) {
    return {};
  }
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::floor(t.centre.x - t.radius - 1)),
               static_cast<int>(std::floor(t.centre.y - t.radius - 1)),
               static_cast<int>(2 * t.radius + 3), static_cast<int>(2 * t.radius + 3)) &
      cv::Rect(0, 0, mask.cols, mask.rows);
  const double r2 = t.radius * t.radius;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    uchar* m = mask.ptr<uchar>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double dx = x - t.centre.x, dy = y - t.centre.y;
      if (dx * dx + dy * dy <= r2) m[x] = 255;
    }
  }
  return roi;
}

}  // namespace fs::clipgen::internal
