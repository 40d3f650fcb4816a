#include "painter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "fs/base/frame_size.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/ring_geometry.h"

namespace fs::annotate {
namespace {

using firmware::Cue;
using firmware::FrameRecord;
using firmware::LineOf;
using firmware::Motion;
using vision::ToolReason;
using vision::ToolState;

const cv::Scalar kBlack{0, 0, 0};
const cv::Scalar kWhite{255, 255, 255};
const cv::Scalar kGrey{150, 150, 150};

// The image direction a ring-frame cue stands for: the policy's mounting, undone.
cv::Point2d ImageVector(Cue c, const firmware::GuidanceParams& g) {
  const firmware::Vec2 v = firmware::RingToImage(
      firmware::TactorVector(static_cast<Tactor>(LineOf(c))), {g.rotation, g.mirror});
  return {v.x, v.y};
}

// A tactor's direction on the ring diagram.
cv::Point2d RingVector(Cue c) {
  const firmware::Vec2 v = firmware::TactorVector(static_cast<Tactor>(LineOf(c)));
  return {v.x, v.y};
}

const char* Maneuver(Motion m) {
  switch (m) {
    case Motion::kMiss:
      return "move hand back";
    case Motion::kBump:
      return "move hand forward";
    case Motion::kRollLeft:
      return "twist hand left";
    case Motion::kRollRight:
      return "twist hand right";
    case Motion::kUnsure:
      return "not sure: no sequence";
    case Motion::kNone:
      break;
  }
  return "";
}

const char* ShortCue(Cue c) {
  switch (c) {
    case Cue::kOutOfView:
      return "lost";
    case Cue::kMiss:
      return "miss";
    case Cue::kBump:
      return "bump";
    case Cue::kRollLeft:
      return "roll L";
    case Cue::kRollRight:
      return "roll R";
    default:
      return firmware::CueName(c);
  }
}

// Text with a dark outline, readable on any background.
void Text(cv::Mat& img, const std::string& text, cv::Point org, double scale, const cv::Scalar& c,
          int thickness = 1) {
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, thickness + 2, cv::LINE_AA);
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, c, thickness, cv::LINE_AA);
}

void Darken(cv::Mat& img, cv::Rect r, double keep) {
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() <= 0) return;
  cv::Mat roi = img(r);
  roi *= keep;
}

void Arrow(cv::Mat& img, cv::Point2d from, cv::Point2d to, const cv::Scalar& c, int thickness) {
  cv::arrowedLine(img, from, to, kBlack, thickness + 2, cv::LINE_AA, 0, 0.3);
  cv::arrowedLine(img, from, to, c, thickness, cv::LINE_AA, 0, 0.3);
}

}  // namespace

bool IsDirection(Cue c) { return LineOf(c) >= 0; }  // the cues that drive one tactor

Painter::Painter(cv::Size size, const firmware::Config& config)
    : size_(size),
      scale_(ReferenceScale(size.width)),
      layout_(HudLayout(size, config.vision.tool.hand)),
      guidance_(config.guidance),
      hand_(config.vision.tool.hand),
      blob_mask_(size, CV_8U) {}

void Painter::Draw(cv::Mat& img, const FrameRecord* record, const FrameExtras& x) {
  if (record != nullptr) {
    DrawVision(img, x);
    if (x.reference) DrawQuadrants(img, *x.reference, *x.target);
    if (record->target) DrawTarget(img, *record);
    const bool has_tip = record->tool != ToolState::kNone;
    if (has_tip && record->target) {
      cv::line(img, Pt(record->tip), cv::Point2d(record->target_x, record->target_y), kGrey, 1,
               cv::LINE_AA);
    }
    const vision::Point ref = x.reference.value_or(record->tip);
    if (IsDirection(x.active_cue) && ref.x >= 0) {
      const cv::Point2d d = ImageVector(x.active_cue, guidance_) * (70 * scale_);
      Arrow(img, Pt(ref), cv::Point2d(Pt(ref)) + d, kCueColour, Px(3));
    }
    if (has_tip) DrawTip(img, *record);
    if (x.recent_motion != Motion::kNone) DrawMotion(img, x.recent_motion);
  }
  DrawTopBar(img, record, x);
  DrawLegend(img);
  DrawTactors(img, x);
}

// The stationary mask tinted and the tool blob outlined, when the frame's mask means something:
// while the window fills, or when the background does not move (everything is "stationary"),
// the top bar says so instead of tinting the whole picture.
void Painter::DrawVision(cv::Mat& img, const FrameExtras& x) {
  const vision::ToolEstimate& e = *x.tool;
  if (!vision::BackgroundMoved(e)) return;
  const vision::BitImage& mask = x.tracker->stationary();
  const double a = kTintAlpha;
  const cv::Vec3d tint(kStationaryTint[0], kStationaryTint[1], kStationaryTint[2]);
  for (int y = 0; y < mask.height; ++y) {
    const uint64_t* words = mask.Row(y);
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int w = 0; w < mask.words_per_row; ++w) {
      for (uint64_t bits = words[w]; bits != 0; bits &= bits - 1) {
        const int px = w * 64 + std::countr_zero(bits);
        cv::Vec3b& p = row[px];
        for (int c = 0; c < 3; ++c) {
          p[c] = cv::saturate_cast<uint8_t>((1 - a) * p[c] + a * tint[c]);
        }
      }
    }
  }
  if (e.blob.area <= 0 || e.reason == ToolReason::kBlobFillsFrame) return;
  x.tracker->components().Render(e.blob, {blob_mask_.data, blob_mask_.cols, blob_mask_.rows,
                                          static_cast<int>(blob_mask_.step)});
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(blob_mask_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(img, contours, -1, e.reason == ToolReason::kOk ? kBlobBelieved : kBlobRejected,
                   Px(2), cv::LINE_AA);
}

// The cross through the reference point and the paper's location vector L on the picture; the
// shares of c(x, y) per quadrant in a panel laid out like the quadrants.
void Painter::DrawQuadrants(cv::Mat& img, vision::Point ref, const vision::TargetFinder& target) {
  const cv::Point c = Pt(ref);
  cv::line(img, {0, c.y}, {size_.width - 1, c.y}, kQuadrantColour, 1, cv::LINE_AA);
  cv::line(img, {c.x, layout_.legend.br().y}, {c.x, size_.height - 1}, kQuadrantColour, 1,
           cv::LINE_AA);
  const vision::QuadrantSums q = target.Quadrants(ref);
  const int64_t total = q.Total();
  const cv::Rect p = layout_.quadrant_panel;
  Darken(img, p, 0.35);
  const cv::Point mid(p.x + p.width / 2, p.y + p.width / 2);
  cv::line(img, {p.x + Px(4), mid.y}, {p.br().x - Px(4), mid.y}, kQuadrantColour, 1);
  cv::line(img, {mid.x, p.y + Px(4)}, {mid.x, p.y + p.width - Px(4)}, kQuadrantColour, 1);
  const auto share = [total](int64_t v) {
    if (total <= 0) return std::string("-");
    return std::to_string(
        static_cast<int>(std::lround(100.0 * static_cast<double>(v) / static_cast<double>(total))));
  };
  const double s = 0.38 * scale_;
  const auto cell = [&](const char* name, int64_t v, int col, int row) {
    const int x0 = p.x + col * p.width / 2 + Px(4);
    const int y0 = p.y + row * p.width / 2;
    Text(img, name, {x0, y0 + Px(15)}, s, kQuadrantColour);
    Text(img, share(v) + "%", {x0, y0 + Px(32)}, s, kWhite);
  };
  cell("Q2", q.q2, 0, 0);
  cell("Q1", q.q1, 1, 0);
  cell("Q3", q.q3, 0, 1);
  cell("Q4", q.q4, 1, 1);
  int baseline = 0;
  const cv::Size ts = cv::getTextSize("quadrants", cv::FONT_HERSHEY_SIMPLEX, s, 1, &baseline);
  Text(img, "quadrants", {p.x + (p.width - ts.width) / 2, p.y + p.height - Px(6)}, s, kGrey);
  if (total <= 0) return;
  const double t = static_cast<double>(total);
  const cv::Point2d l(static_cast<double>((q.q1 + q.q4) - (q.q2 + q.q3)) / t,
                      static_cast<double>((q.q3 + q.q4) - (q.q1 + q.q2)) / t);
  if (std::hypot(l.x, l.y) > 0.05) {
    Arrow(img, c, cv::Point2d(c) + l * (50 * scale_), kQuadrantColour, Px(2));
  }
}

void Painter::DrawTarget(cv::Mat& img, const FrameRecord& r) {
  const cv::Point2d c(r.target_x, r.target_y);
  const double radius = std::sqrt(std::max(r.target_area, 1) / std::numbers::pi);
  cv::circle(img, c, static_cast<int>(std::lround(radius)), kTargetColour, Px(2), cv::LINE_AA);
  const int arm = Px(6);
  cv::line(img, c - cv::Point2d(arm, 0), c + cv::Point2d(arm, 0), kTargetColour, 1, cv::LINE_AA);
  cv::line(img, c - cv::Point2d(0, arm), c + cv::Point2d(0, arm), kTargetColour, 1, cv::LINE_AA);
  // The area on the side away from the hand, where the tool is not.
  const std::string label = std::to_string(r.target_area) + " px";
  const double ts = 0.45 * scale_;
  int baseline = 0;
  const int w = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, ts, 1, &baseline).width;
  const int gap = Px(5);
  const int x = hand_ == Hand::kRight ? static_cast<int>(c.x - radius) - gap - w
                                      : static_cast<int>(c.x + radius) + gap;
  Text(img, label, {x, static_cast<int>(c.y) + Px(5)}, ts, kTargetColour);
}

void Painter::DrawTip(cv::Mat& img, const FrameRecord& r) {
  const cv::Point c = Pt(r.tip);
  const int radius = Px(6);
  if (r.tool == ToolState::kTracking) {
    cv::circle(img, c, radius + 1, kBlack, 2, cv::LINE_AA);
    cv::circle(img, c, radius, kTipColour, cv::FILLED, cv::LINE_8);
  } else {  // held: where the tip was, not seen now
    cv::circle(img, c, radius + Px(2), kTipColour, Px(2), cv::LINE_AA);
    const int arm = radius + Px(5);
    cv::line(img, c - cv::Point(arm, 0), c + cv::Point(arm, 0), kTipColour, 1, cv::LINE_8);
    cv::line(img, c - cv::Point(0, arm), c + cv::Point(0, arm), kTipColour, 1, cv::LINE_8);
  }
}

void Painter::DrawMotion(cv::Mat& img, Motion m) {
  const std::string text =
      std::string("contact: ") + firmware::MotionName(m) + " -> " + Maneuver(m);
  const double s = 0.7 * scale_;
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, s, 2, &baseline);
  const cv::Point org((size_.width - ts.width) / 2, layout_.legend.br().y + Px(12) + ts.height);
  Darken(img, {org.x - Px(6), org.y - ts.height - Px(6), ts.width + Px(12), ts.height + Px(14)},
         0.4);
  Text(img, text, org, s, kMotionColour, 2);
}

void Painter::DrawTopBar(cv::Mat& img, const FrameRecord* r, const FrameExtras& x) {
  Darken(img, layout_.top_bar, 0.35);
  char head[64];
  std::snprintf(head, sizeof head, "frame %d  %.2f s", x.frame,
                static_cast<double>(x.frame) / x.fps);
  std::string text = head;
  if (r == nullptr) {
    text += "  | not run";
  } else {
    if (r->tool == ToolState::kTracking) {
      text += "  | tip seen";
    } else if (r->tool == ToolState::kHeld) {
      text += std::string("  | tip held (") + vision::Describe(r->reason) + ")";
    } else {
      text += std::string("  | no tool (") + vision::Describe(r->reason) + ")";
    }
    text += r->target ? "  | target " + std::to_string(r->target_area) + " px" : "  | no target";
    if (r->contact) text += "  | contact";
    if (x.active_cue != Cue::kNone) text += std::string("  | cue ") + CueName(x.active_cue);
  }
  // Fit the line to the bar.
  double s = 0.45 * scale_;
  int baseline = 0;
  const int room = layout_.top_bar.width - Px(12);
  const int width = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, s, 1, &baseline).width;
  if (width > room) s *= static_cast<double>(room) / width;
  Text(img, text, {layout_.top_bar.x + Px(6), layout_.top_bar.y + layout_.top_bar.height - Px(7)},
       s, kWhite);
}

void Painter::DrawLegend(cv::Mat& img) {
  const cv::Rect band = layout_.legend & cv::Rect(0, 0, img.cols, img.rows);
  if (band.area() <= 0) return;
  Darken(img, band, 0.35);
  // Drawn on the band alone: outlines and descenders are clipped to it, the picture kept.
  cv::Mat strip = img(band);
  const double s = 0.36 * scale_;
  const int mid_y = band.height / 2;
  const int r = Px(4);
  int x = Px(6);
  // A mark drawn at (x + r, mid_y), then its name; items spaced by what they take.
  const auto item = [&](const char* name, auto&& mark) {
    mark(cv::Point(x + r, mid_y));
    x += 2 * r + Px(4);
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, s, 1, &baseline);
    Text(strip, name, {x, mid_y + ts.height / 2}, s, kWhite);
    x += ts.width + Px(10);
  };
  item("still", [&](cv::Point c) {
    cv::Mat swatch =
        strip(cv::Rect(c.x - r, c.y - r, 2 * r, 2 * r) & cv::Rect(0, 0, strip.cols, strip.rows));
    swatch = swatch * (1 - kTintAlpha) + kStationaryTint * kTintAlpha;
  });
  item("tool", [&](cv::Point c) {
    cv::rectangle(strip, {c.x - r, c.y - r}, {c.x + r, c.y + r}, kBlobBelieved, Px(2));
  });
  item("rejected", [&](cv::Point c) {
    cv::rectangle(strip, {c.x - r, c.y - r}, {c.x + r, c.y + r}, kBlobRejected, Px(2));
  });
  item("tip", [&](cv::Point c) { cv::circle(strip, c, r, kTipColour, cv::FILLED, cv::LINE_AA); });
  item("held", [&](cv::Point c) { cv::circle(strip, c, r, kTipColour, 1, cv::LINE_AA); });
  item("target", [&](cv::Point c) { cv::circle(strip, c, r, kTargetColour, Px(2), cv::LINE_AA); });
  item("cue", [&](cv::Point c) {
    Arrow(strip, cv::Point2d(c.x - r, c.y), cv::Point2d(c.x + r, c.y), kCueColour, 1);
  });
  item("quadrants", [&](cv::Point c) {
    cv::line(strip, {c.x - r, c.y}, {c.x + r, c.y}, kQuadrantColour, 1, cv::LINE_AA);
    cv::line(strip, {c.x, c.y - r}, {c.x, c.y + r}, kQuadrantColour, 1, cv::LINE_AA);
  });
  item("tactor on",
       [&](cv::Point c) { cv::circle(strip, c, r, kTactorOn, cv::FILLED, cv::LINE_8); });
}

void Painter::DrawTactors(cv::Mat& img, const FrameExtras& x) {
  const cv::Rect p = layout_.tactor_panel;
  Darken(img, p, 0.35);
  const cv::Point2d centre(p.x + p.width / 2.0, p.y + p.width / 2.0);
  const int radius = TactorRadius(layout_);
  for (int line = 0; line < kTactorCount; ++line) {
    const cv::Point at = TactorCentre(layout_, line);
    if (x.tactors[static_cast<size_t>(line)]) {
      cv::circle(img, at, radius, kTactorOn, cv::FILLED, cv::LINE_8);
      cv::circle(img, at, radius, kWhite, 1, cv::LINE_AA);
    } else {
      cv::circle(img, at, radius, kGrey, 1, cv::LINE_AA);
    }
  }
  if (IsDirection(x.active_cue)) {
    const cv::Point2d tip = centre + RingVector(x.active_cue) * (p.width * 0.32 - radius - 2);
    Arrow(img, centre, tip, kCueColour, Px(2));
  }
  const std::string label =
      x.active_cue == Cue::kNone ? std::string("tactors") : ShortCue(x.active_cue);
  const double s = 0.4 * scale_;
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, s, 1, &baseline);
  Text(img, label, {p.x + (p.width - ts.width) / 2, p.y + p.height - Px(6)}, s,
       x.active_cue == Cue::kNone ? kGrey : kWhite);
}

}  // namespace fs::annotate
