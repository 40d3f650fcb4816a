// Placing the tool in the hand corner, the thumb on it, and drawing both each frame.
#include "held_tool.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fs::clipgen::internal {

HeldTool::HeldTool(const ClipSpec& spec, double scale) {
  SetUpTool(spec, scale);
  SetUpThumb(spec, scale);
}

void HeldTool::SetUpTool(const ClipSpec& spec, double scale) {
  cv::RNG rng = MakeRng(spec.seed, Stream::kTool);
  const bool right = spec.hand == Hand::kRight;
  corner_ = cv::Point2d(right ? spec.width - 1 : 0, spec.height - 1);
  const cv::Point2d centre((spec.width - 1) * 0.5, (spec.height - 1) * 0.5);
  const cv::Point2d to_centre = centre - corner_;
  const double turn = Uniform(rng, -7, 7) * kDeg;
  const cv::Point2d d = to_centre / Norm(to_centre);
  dir_ = cv::Point2d(d.x * std::cos(turn) - d.y * std::sin(turn),
                     d.x * std::sin(turn) + d.y * std::cos(turn));
  perp_ = cv::Point2d(-dir_.y, dir_.x);
  const bool near = spec.distance == Distance::kNear;
  tip_distance_ = (near ? Uniform(rng, 0.45, 0.55) : Uniform(rng, 0.36, 0.42)) * Norm(to_centre);
  // The handle runs 40 px past the corner, off the frame, and crosses the border near it.
  const double outside = 40 * scale;
  const double lateral = Uniform(rng, -10, 10) * scale;
  origin_ = corner_ - dir_ * outside + perp_ * lateral;
  sprite_ = MakeToolSprite(rng, spec.tool, spec.distance, tip_distance_ + outside, scale);
  // Grip wobble: the tool shifts ~0.5 px and turns ~0.2 degrees in the hand.
  wobble_x_ = MakeWaves(rng, 0.4 * scale, {1.0, 0.5, 0.3}, 0.2, 0.45);
  wobble_y_ = MakeWaves(rng, 0.4 * scale, {1.0, 0.5, 0.3}, 0.2, 0.45);
  wobble_angle_ = MakeWaves(rng, 0.15 * kDeg, {1.0, 0.5, 0.3}, 0.15, 0.35);
}

// The thumb tip pressing the handle, at the very corner of the view: a shaded ellipse along the
// tool, 4x4 supersampled.
void HeldTool::SetUpThumb(const ClipSpec& spec, double scale) {
  const cv::Point2d centre = corner_ + dir_ * (6 * scale) + perp_ * (32 * scale);
  const double along = 50 * scale, across = 25 * scale;
  const double reach = along + 2;
  thumb_roi_ = cv::Rect(static_cast<int>(centre.x - reach), static_cast<int>(centre.y - reach),
                        static_cast<int>(2 * reach), static_cast<int>(2 * reach)) &
               cv::Rect(0, 0, spec.width, spec.height);
  thumb_ = cv::Mat(thumb_roi_.size(), CV_32FC4, cv::Scalar::all(0));
  static const cv::Vec3d kSkin(132, 156, 198);
  constexpr int kSs = 4;
  for (int y = 0; y < thumb_.rows; ++y) {
    cv::Vec4f* row = thumb_.ptr<cv::Vec4f>(y);
    for (int x = 0; x < thumb_.cols; ++x) {
      cv::Vec3d sum(0, 0, 0);
      int hits = 0;
      for (int sy = 0; sy < kSs; ++sy) {
        for (int sx = 0; sx < kSs; ++sx) {
          const cv::Point2d p(thumb_roi_.x + x + (sx + 0.5) / kSs - 0.5,
                              thumb_roi_.y + y + (sy + 0.5) / kSs - 0.5);
          const cv::Point2d q = p - centre;
          const double a = q.dot(dir_) / along, b = q.dot(perp_) / across;
          const double r2 = a * a + b * b;
          if (r2 > 1) continue;
          sum +=
              Shade(kSkin, cv::normalize(cv::Vec3d(b, a, std::sqrt(1 - r2) + 0.3)), 0.5, 12, 0.12);
          ++hits;
        }
      }
      const double total = kSs * kSs;
      row[x] = cv::Vec4f(static_cast<float>(sum[0] / total), static_cast<float>(sum[1] / total),
                         static_cast<float>(sum[2] / total), static_cast<float>(hits / total));
    }
  }
}

// Places the tool sprite for time t, composites it and fills tool_mask with the whole tool.
void HeldTool::DrawTool(double t, cv::Mat& img, cv::Mat& tool_mask) {
  const double angle = Eval(wobble_angle_, t);
  const cv::Point2d shift(Eval(wobble_x_, t), Eval(wobble_y_, t));
  const double ca = std::cos(angle), sa = std::sin(angle);
  auto turn = [&](cv::Point2d v) { return cv::Point2d(ca * v.x - sa * v.y, sa * v.x + ca * v.y); };
  const cv::Point2d du = turn(dir_), dv = turn(perp_);
  const cv::Point2d origin =
      corner_ + shift +
      turn(origin_ + dir_ * (0.5 - sprite_.pad) + perp_ * (0.5 - sprite_.half_v) - corner_);
  cv::Rect2d box(origin, origin);
  for (const cv::Point2d c : {cv::Point2d(sprite_.bgra.cols, 0), cv::Point2d(0, sprite_.bgra.rows),
                              cv::Point2d(sprite_.bgra.cols, sprite_.bgra.rows)}) {
    box |= cv::Rect2d(origin + du * c.x + dv * c.y, cv::Size2d(1, 1));
  }
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::floor(box.x)) - 2, static_cast<int>(std::floor(box.y)) - 2,
               static_cast<int>(box.width) + 5, static_cast<int>(box.height) + 5) &
      cv::Rect(0, 0, img.cols, img.rows);
  tool_mask.setTo(0);
  tool_roi_ = roi;
  if (roi.area() == 0) return;
  const cv::Matx23d m(du.x, dv.x, origin.x - roi.x, du.y, dv.y, origin.y - roi.y);
  cv::warpAffine(sprite_.bgra, patch_, m, roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                 cv::Scalar::all(0));
  cv::Mat img_roi = img(roi);
  CompositeOver(patch_, img_roi);
  cv::Mat mask_roi = tool_mask(roi);
  for (int y = 0; y < roi.height; ++y) {
    const cv::Vec4f* s = patch_.ptr<cv::Vec4f>(y);
    uchar* d = mask_roi.ptr<uchar>(y);
    for (int x = 0; x < roi.width; ++x) d[x] = s[x][3] >= 0.5f ? 255 : 0;
  }
}

void HeldTool::Draw(double t, cv::Mat& img, cv::Mat& tool_mask, cv::Mat& attached_mask) {
  DrawTool(t, img, tool_mask);
  cv::Mat img_thumb = img(thumb_roi_);
  CompositeOver(thumb_, img_thumb);

  attached_mask.setTo(0);
  cv::Mat attached_roi = attached_mask(thumb_roi_);
  for (int y = 0; y < thumb_.rows; ++y) {
    const cv::Vec4f* f = thumb_.ptr<cv::Vec4f>(y);
    uchar* a = attached_roi.ptr<uchar>(y);
    for (int x = 0; x < thumb_.cols; ++x) a[x] = f[x][3] >= 0.5f ? 255 : 0;
  }
  // The thumb is in front of the tool.
  cv::Mat tool_under_thumb = tool_mask(thumb_roi_);
  tool_under_thumb.setTo(0, attached_roi);
  cv::bitwise_or(attached_mask, tool_mask, attached_mask);
}

cv::Point2d HeldTool::Tip(const cv::Mat& tool_mask) const {
  double best = -1;
  cv::Point2d tip(-1, -1);
  for (int y = tool_roi_.y; y < tool_roi_.y + tool_roi_.height; ++y) {
    const uchar* m = tool_mask.ptr<uchar>(y);
    for (int x = tool_roi_.x; x < tool_roi_.x + tool_roi_.width; ++x) {
      if (!m[x]) continue;
      const double d = std::pow(x - corner_.x, 2) + std::pow(y - corner_.y, 2);
      if (d > best) {
        best = d;
        tip = cv::Point2d(x, y);
      }
    }
  }
  return tip;
}

}  // namespace fs::clipgen::internal
