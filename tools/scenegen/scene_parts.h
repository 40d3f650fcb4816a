// Private to tools/scenegen: the pieces scene.cc and contact.cc share (the random numbers, the
// camera pose over the table and its homography, polygon filling).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "fs/scenegen/scenegen.h"

namespace fs::scenegen::detail {

inline constexpr double kPi = std::numbers::pi;
inline constexpr int kTableW = 2800;
inline constexpr int kTableH = 2200;

// mt19937_64 is fully specified by the standard; the distributions are ours, so a seed gives
// the same numbers with any standard library.
class Rng {
 public:
  explicit Rng(uint64_t seed, uint64_t stream) : g_(Mix(seed ^ (stream * 0x9E3779B97F4A7C15ULL))) {}
  double U() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double U(double a, double b) { return a + (b - a) * U(); }
  int I(int a, int b) {  // inclusive
    return a + static_cast<int>(g_() % static_cast<uint64_t>(b - a + 1));
  }
  bool P(double p) { return U() < p; }
  double N() {
    const double u1 = std::max(U(), 1e-300);
    const double u2 = U();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  uint64_t Next() { return g_(); }

 private:
  static uint64_t Mix(uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::mt19937_64 g_;
};

// Camera pose over the table: image centre at world (x, y), roll theta, world px per image px
// s, perspective tilt (ax, ay).
struct Pose {
  double x = 0, y = 0, theta = 0, s = 1.2, ax = 0, ay = 0;
};

// Image -> world homography of a pose (no rolling shutter).
inline cv::Matx33d PoseToWorld(const Pose& p) {
  const double cx = (kWidth - 1) / 2.0;
  const double cy = (kHeight - 1) / 2.0;
  const cv::Matx33d centre(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
  const cv::Matx33d tilt(1, 0, 0, 0, 1, 0, p.ax, p.ay, 1);
  const double c = std::cos(p.theta) * p.s;
  const double s = std::sin(p.theta) * p.s;
  const cv::Matx33d rot(c, -s, p.x, s, c, p.y, 0, 0, 1);
  return rot * tilt * centre;
}

inline cv::Point2d Apply(const cv::Matx33d& h, cv::Point2d p) {
  const cv::Vec3d v = h * cv::Vec3d(p.x, p.y, 1.0);
  return {v[0] / v[2], v[1] / v[2]};
}

using Poly = std::vector<cv::Point2d>;

// Fills each polygon separately (overlaps stay filled), with 4 fractional bits.
inline void FillPolys(cv::Mat& img, const std::vector<Poly>& polys, const cv::Scalar& colour,
                      cv::Point2d offset = {0, 0}, double scale = 1.0) {
  for (const Poly& poly : polys) {
    std::vector<cv::Point> pts;
    pts.reserve(poly.size());
    for (const cv::Point2d& p : poly) {
      pts.emplace_back(static_cast<int>(std::lround(((p.x + offset.x) * scale) * 16.0)),
                       static_cast<int>(std::lround(((p.y + offset.y) * scale) * 16.0)));
    }
    const cv::Point* data = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::fillPoly(img, &data, &n, 1, colour, cv::LINE_8, 4);
  }
}

inline Poly Ellipse(cv::Point2d centre, double a, double b, double angle, int n = 48) {
  Poly poly;
  const double c = std::cos(angle), s = std::sin(angle);
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * kPi * i / n;
    const double x = a * std::cos(t), y = b * std::sin(t);
    poly.emplace_back(centre.x + c * x - s * y, centre.y + s * x + c * y);
  }
  return poly;
}

}  // namespace fs::scenegen::detail
