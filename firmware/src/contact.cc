#include "fs/firmware/contact.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "fs/base/frame_size.h"

namespace fs::firmware {

const char* MotionName(Motion motion) {
  switch (motion) {
    case Motion::kNone:
      return "none";
    case Motion::kMiss:
      return "miss";
    case Motion::kBump:
      return "bump";
    case Motion::kRollLeft:
      return "roll_left";
    case Motion::kRollRight:
      return "roll_right";
    case Motion::kUnsure:
      return "unsure";
  }
  return "none";
}

ContactClassifier::ContactClassifier(const ContactParams& params, ToolOrigin origin, int width,
                                     int height)
    : params_(params),
      corner_x_(origin.TwiceX(width) / 2.0),
      corner_y_(height - 1),
      move_px_(params.move_px * ReferenceScale(width)),
      hold_radius_(2.0 * params.radius_px * ReferenceScale(width)) {
  if (params_.window_frames < 1) params_.window_frames = 1;
  if (params_.window_frames > ContactParams::kMaxWindow - 1) {
    params_.window_frames = ContactParams::kMaxWindow - 1;
  }
}

Motion ContactClassifier::Vote(vision::Point tip) const {
  const int span = count_ - 1 < params_.window_frames ? count_ - 1 : params_.window_frames;
  if (span < 1) return Motion::kNone;
  const size_t now = Last();
  const size_t then =
      (now + ContactParams::kMaxWindow - static_cast<size_t>(span)) % ContactParams::kMaxWindow;
  const Sample& a = samples_[then];
  const Sample& b = samples_[now];
  const double dx = b.cx - a.cx, dy = b.cy - a.cy;
  const double moved = std::hypot(dx, dy);
  if (moved < move_px_) return Motion::kNone;
  const double shrink = a.area > 0 ? static_cast<double>(b.area) / a.area : 1.0;
  // The tool points from the hand corner through the tip: "ahead" for a bump.
  double fx = tip.x - corner_x_, fy = tip.y - corner_y_;
  const double fn = std::hypot(fx, fy);
  if (fn > 0) {
    fx /= fn;
    fy /= fn;
  } else {
    fy = -1;
  }
  const double ux = dx / moved, uy = dy / moved;
  double hand = 0;
  for (int i = 0; i <= span; ++i) {
    hand = std::max(hand, samples_[(now + ContactParams::kMaxWindow - static_cast<size_t>(i)) %
                                   ContactParams::kMaxWindow]
                              .hand_motion);
  }
  if (hand >= params_.hand_moving) {
    // The whole view moved: the hand carried the tool on. A target that went ahead of the tool
    // was pushed (bump); one that went back with the view was passed (miss). Across the tool
    // it is neither clearly.
    const double along = ux * fx + uy * fy;
    // Still the approach: the target comes back with the view, but its centre is still ahead
    // of the tip along the tool. The tool has passed nothing yet.
    const double ahead = (b.cx - tip.x) * fx + (b.cy - tip.y) * fy;
    if (along < 0 && ahead > 0) return Motion::kNone;
    if (std::abs(along) < params_.unsure_along) return Motion::kUnsure;
    return along > 0 ? Motion::kBump : Motion::kMiss;
  }
  const double miss = uy + (shrink >= 1.0 ? 0.2 : 0.0);
  const double right = ux;
  const double left = -ux;
  const double bump = ux * fx + uy * fy + (shrink <= 1.0 - params_.bump_shrink ? 0.3 : 0.0);
  const std::array<std::pair<Motion, double>, 4> scores = {{{Motion::kMiss, miss},
                                                            {Motion::kRollRight, right},
                                                            {Motion::kRollLeft, left},
                                                            {Motion::kBump, bump}}};
  Motion best = Motion::kNone;
  double first = -1e9, second = -1e9;
  for (const auto& [motion, score] : scores) {
    if (score > first) {
      second = first;
      first = score;
      best = motion;
    } else if (score > second) {
      second = score;
    }
  }
  // Not sure: the motion is far from every prototype, or two fit it almost equally.
  if (first < params_.unsure_score || first - second < params_.unsure_margin) {
    return Motion::kUnsure;
  }
  return best;
}

Motion ContactClassifier::Update(bool imminent, bool visible, vision::Point tip,
                                 const vision::QuadrantSums& q, double cx, double cy, int area,
                                 double hand_motion, int64_t t_us) {
  if (!in_contact_) {
    if (!imminent || !visible || t_us < quiet_until_us_) return Motion::kNone;
    in_contact_ = true;
    count_ = 0;
  }
  Motion verdict = Motion::kNone;
  if (!visible) {
    // Gone from view: judge the motion that took it away; if it was too slow to judge but the
    // target was growing, the camera passed over it.
    verdict = Vote(tip);
    if (verdict == Motion::kNone && count_ >= 2) {
      const Sample& last = samples_[Last()];
      const Sample& before =
          samples_[(Last() + ContactParams::kMaxWindow - 1) % ContactParams::kMaxWindow];
      if (last.area > before.area) verdict = Motion::kMiss;
    }
    in_contact_ = false;
  } else {
    const int64_t total = q.Total();
    Sample s;
    if (total > 0) {
      s.lx = static_cast<double>((q.q1 + q.q4) - (q.q2 + q.q3)) / static_cast<double>(total);
      s.ly = static_cast<double>((q.q3 + q.q4) - (q.q1 + q.q2)) / static_cast<double>(total);
    }
    s.cx = cx;
    s.cy = cy;
    s.area = area;
    s.hand_motion = hand_motion;
    samples_[next_] = s;
    next_ = (next_ + 1) % ContactParams::kMaxWindow;
    ++count_;
    if (count_ > params_.window_frames) verdict = Vote(tip);
    const bool near = std::hypot(cx - tip.x, cy - tip.y) <= hold_radius_;
    if (verdict != Motion::kNone || !near) in_contact_ = false;
  }
  if (verdict != Motion::kNone) quiet_until_us_ = t_us + int64_t{params_.refractory_ms} * 1000;
  return verdict;
}

}  // namespace fs::firmware
