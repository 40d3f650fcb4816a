#include "fs/firmware/contact.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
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
      world_px_(params.world_px * ReferenceScale(width)),
      hold_radius_(2.0 * params.radius_px * ReferenceScale(width)) {
  if (params_.window_frames < 1) params_.window_frames = 1;
  if (params_.window_frames > ContactParams::kMaxWindow - 1) {
    params_.window_frames = ContactParams::kMaxWindow - 1;
  }
}

namespace {
// The hand's travel before contact is known once it averages this much a frame (px).
constexpr double kMinApproachPx = 0.5;
// The weight of each measured frame in that average (one in Policy::kApproachEvery is): about
// the last two, 8 frames.
constexpr double kApproachWeight = 0.5;
}  // namespace

bool ContactClassifier::OwnMotion(size_t then, size_t now, double& wx, double& wy) const {
  wx = samples_[now].cx - samples_[then].cx;
  wy = samples_[now].cy - samples_[then].cy;
  for (size_t i = now; i != then;
       i = (i + ContactParams::kMaxWindow - 1) % ContactParams::kMaxWindow) {
    const Sample& s = samples_[i];
    if (s.world.known) {
      wx -= s.world.dx;
      wy -= s.world.dy;
    } else if (s.hand_motion >= params_.hand_moving) {
      return false;  // the hand moved and the world showed nothing: cannot tell
    }
  }
  return true;
}

Motion ContactClassifier::Prototypes(double ux, double uy, double fx, double fy, double bx,
                                     double by, double shrink) const {
  const double miss = ux * bx + uy * by + (shrink >= 1.0 ? 0.2 : 0.0);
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
  double hand = 0;
  for (int i = 0; i <= span; ++i) {
    hand = std::max(hand, samples_[(now + ContactParams::kMaxWindow - static_cast<size_t>(i)) %
                                   ContactParams::kMaxWindow]
                              .hand_motion);
  }
  double wx = 0, wy = 0;
  // The world's shift shows a slow drift of the hand that leaves too few tiles moving for the
  // block test: over half of world_px in the window counts as the hand moving.
  const bool own_known = world_px_ > 0 && OwnMotion(then, now, wx, wy);
  const double drift = std::hypot(dx - wx, dy - wy);
  if (own_known && (hand >= params_.hand_moving || drift >= 0.5 * world_px_)) {
    // Rule 0a: the target's own motion on the table, ahead being the hand's travel.
    const double an = std::hypot(approach_x_, approach_y_);
    const double hx = an >= kMinApproachPx ? approach_x_ / an : fx;
    const double hy = an >= kMinApproachPx ? approach_y_ / an : fy;
    const double own = std::hypot(wx, wy);
    if (own >= world_px_) return Prototypes(wx / own, wy / own, hx, hy, -hx, -hy, shrink);
    // It lay where it was while the hand went on: passed once all of it is behind the tip. (A
    // ball knocked aside falls behind the tip too, but moves on its own meanwhile.)
    if (moved < move_px_) return Motion::kNone;
    const double ahead = (b.cx - tip.x) * hx + (b.cy - tip.y) * hy;
    const double radius = std::sqrt(b.area / std::numbers::pi);
    return ahead > -radius ? Motion::kNone : Motion::kMiss;
  }
  if (moved < move_px_) return Motion::kNone;
  const double ux = dx / moved, uy = dy / moved;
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
  return Prototypes(ux, uy, fx, fy, 0, 1, shrink);
}

Motion ContactClassifier::Update(bool imminent, bool visible, vision::Point tip,
                                 const vision::QuadrantSums& q, double cx, double cy, int area,
                                 double hand_motion, int64_t t_us,
                                 const vision::WorldShift& world) {
  // The hand's travel as it comes: only before a contact (the hand may stop or turn after).
  if (!in_contact_ && world.known) {
    approach_x_ += kApproachWeight * (-world.dx - approach_x_);
    approach_y_ += kApproachWeight * (-world.dy - approach_y_);
  }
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
      // Only by the tip: a target that grew as it left the view far from it was the hand
      // turning, not passing over it.
      const bool by_tip = std::hypot(last.cx - tip.x, last.cy - tip.y) <= hold_radius_ / 2;
      if (last.area > before.area && by_tip) verdict = Motion::kMiss;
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
    s.world = world;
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
