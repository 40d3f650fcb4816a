// The script: waving, slowing and still paths, and the contact timeline with its approach, miss,
// bump and rolls.
#include "script.h"

#include <algorithm>
#include <cmath>

#include "target.h"

namespace fs::clipgen::internal {
namespace {

// Contact timeline in seconds (16, 54 and 75 frames at 30 fps); waving fills the rest.
constexpr double kContactSeconds = 0.53;
constexpr double kAfterSeconds = 1.8;
constexpr double kApproachSeconds = 2.5;

}  // namespace

Script::Script(const Setup& setup, cv::RNG& camera_rng, cv::RNG& rng, cv::Point2d look_at)
    : type_(setup.spec->type), camera_(setup.camera), fps_(setup.spec->fps) {
  const ClipSpec& spec = *setup.spec;
  const cv::Point2d centre((spec.width - 1) * 0.5, (spec.height - 1) * 0.5);
  waving_ = WavingPath(camera_rng, camera_, look_at, centre);
  duration_ = spec.frames / fps_;
  has_target_ = spec.target || IsContact(type_);
  // A cherry a little smaller than a checker square: ~16 px radius at mid-frame, growing to
  // ~25 px as the camera descends onto it.
  target_radius_ = Uniform(rng, 18, 22);
  if (IsContact(type_)) {
    SetUpContact(setup, rng);
  } else if (has_target_) {
    // Somewhere in the upper part of the first frame, away from the tool.
    const cv::Point2d p(Uniform(rng, 0.25, 0.75) * spec.width,
                        Uniform(rng, 0.2, 0.5) * spec.height);
    target_base_ = camera_.BackProject(PoseAt(0), p, -target_radius_);
  }
}

Pose Script::PoseAt(double t) const {
  switch (type_) {
    case ClipType::kStatic:
      return waving_.At(0);
    case ClipType::kSlowing:
      return waving_.At(SlowedTime(t));
    case ClipType::kChecker:
    case ClipType::kPhoto:
    case ClipType::kPlain:
      return waving_.At(t);
    default:
      break;
  }
  if (t < t_a_) return waving_.At(t);
  if (t < t_c_) return ApproachPose(t);
  if (event_ == Event::kMiss) return t < t_e_ ? MissPose(t) : Coast(t, t_e_, true);
  Pose p = Coast(t, t_c_, false);
  // A bump startles: the hand stops and lifts a little, which helps the target shrink.
  if (event_ == Event::kBump) p.height *= 1 + kBumpLift * Smoothstep((t - t_c_) / (t_e_ - t_c_));
  return p;
}

cv::Vec3d Script::TargetAt(double t) const {
  if (!IsContact(type_) || event_ == Event::kMiss || t <= t_c_) return target_base_;
  const double se = Clamp01((t - t_c_) / (t_e_ - t_c_));
  const double d = roll_len_ * (1 - (1 - se) * (1 - se));  // a push, then rolling friction
  return target_base_ + cv::Vec3d(roll_dir_.x * d, roll_dir_.y * d, 0);
}

std::string_view Script::Phase(int frame) const {
  if (!IsContact(type_)) return "none";
  if (frame < f_c_) return "approach";
  return frame < f_e_ ? "contact" : "after";
}

std::string_view Script::EventAt(int frame) const {
  if (!IsContact(type_) || frame < f_c_ || frame >= f_e_) return "none";
  return EventName(event_);
}

std::string_view Script::EventName(Event e) {
  switch (e) {
    case Event::kMiss:
      return "miss";
    case Event::kBump:
      return "bump";
    case Event::kRollLeft:
      return "roll_left";
    case Event::kRollRight:
      return "roll_right";
  }
  return "none";
}

// The hand waves for the first 40 %, then slows smoothly to rest at 70 % of the clip.
double Script::SlowedTime(double t) const {
  const double t1 = 0.4 * duration_, t2 = 0.7 * duration_;
  if (t <= t1) return t;
  const double u = Clamp01((t - t1) / (t2 - t1));
  return t1 + (t2 - t1) / 2 * (u + std::sin(kPi * u) / kPi);
}

// Approach progress: fast at first, slowing near the target but not stopping (the wearer
// keeps moving in the last cued direction), continued linearly past 1.
double Script::Ease(double s) const {
  if (s >= 1) return 1 + kResidual * (s - 1);
  return (1 - kResidual) * (1 - (1 - s) * (1 - s)) + kResidual * s;
}

// The hand steadies (waving angles damped), descends, and the target's image position glides
// from where waving left it to just beyond the tool tip, hunting from side to side less and
// less as it closes in.
Pose Script::ApproachPose(double t) const {
  const Pose w = waving_.At(t);
  const double b = Smoothstep((t - t_a_) / blend_);
  const double s = (t - t_a_) / (t_c_ - t_a_);
  Pose p = Steadied(w, b * (0.4 + 0.4 * std::min(s, 1.0)));
  p.height = Lerp(w.height, height_a_ * (1 - kDescent * Ease(s)), b);
  double depth = 0;
  const cv::Point2d seen = camera_.Project(w, target_base_, &depth);
  const cv::Point2d along = (goal_ - p_a_) / Norm(goal_ - p_a_);
  const cv::Point2d across(-along.y, along.x);
  const double hunt = hunt_amp_ * std::max(0.0, 1 - s) * std::sin(2 * kPi * kHuntHz * (t - t_a_));
  const cv::Point2d glide = goal_ + (p_a_ - goal_) * (1 - Ease(s)) + across * hunt;
  return camera_.Aim(p, target_base_, Lerp(seen, glide, b));
}

// Waving angles kept at (1 - damping) of their swing around the base pose.
Pose Script::Steadied(const Pose& w, double damping) const {
  const Pose& base = waving_.base();
  const double keep = 1 - damping;
  Pose p = w;
  p.heading = base.heading + (w.heading - base.heading) * keep;
  p.pitch = base.pitch + (w.pitch - base.pitch) * keep;
  p.roll = base.roll + (w.roll - base.roll) * keep;
  return p;
}

// Miss: the hand keeps going and speeds up; the target slides past the tip, beside the tool,
// and out of the frame behind it.
Pose Script::MissPose(double t) const {
  const double s = (t - t_a_) / (t_c_ - t_a_);
  const double se = (t - t_c_) / (t_e_ - t_c_);
  Pose p = Steadied(waving_.At(t), 0.8);
  p.height = height_a_ * (1 - kDescent * Ease(s));
  const cv::Point2d end_velocity = (goal_ - p_a_) * (kResidual / (t_c_ - t_a_));
  const cv::Point2d at = goal_ + end_velocity * (t - t_c_) + miss_dir_ * (miss_len_ * se * se);
  return camera_.Aim(p, target_base_, at);
}

// After contact (or the miss) the hand stops: velocity decays exponentially, and only the
// steadied angular sway goes on.
Pose Script::Coast(double t, double t0, bool from_miss) const {
  constexpr double kDt = 1e-3;
  const Pose p0 = from_miss ? MissPose(t0) : ApproachPose(t0);
  const Pose p1 = from_miss ? MissPose(t0 - kDt) : ApproachPose(t0 - kDt);
  const double tau = from_miss ? 0.15 : 0.1;
  const double k = tau * (1 - std::exp(-(t - t0) / tau)) / kDt;
  Pose p = Combine(p0, p1, [k](double a, double b) { return a + (a - b) * k; });
  const Pose sway = Combine(Steadied(waving_.At(t), 0.8), Steadied(waving_.At(t0), 0.8),
                            [](double a, double b) { return a - b; });
  p.heading += sway.heading;
  p.pitch += sway.pitch;
  p.roll += sway.roll;
  return p;
}

void Script::SetUpContact(const Setup& setup, cv::RNG& rng) {
  event_ = type_ == ClipType::kContactMiss        ? Event::kMiss
           : type_ == ClipType::kContactBump      ? Event::kBump
           : type_ == ClipType::kContactRollRight ? Event::kRollRight
                                                  : Event::kRollLeft;  // and the demo
  SetUpTimeline(setup.spec->frames);
  PlaceTarget(setup, rng);
  SetUpEvent(setup, rng);
}

// Approach, contact and after at the end of the clip; waving before them.
void Script::SetUpTimeline(int frames) {
  int contact_n = std::max(1, static_cast<int>(std::lround(kContactSeconds * fps_)));
  int after_n = static_cast<int>(std::lround(kAfterSeconds * fps_));
  int approach_n = static_cast<int>(std::lround(kApproachSeconds * fps_));
  const int needed = contact_n + after_n + approach_n;
  if (frames < needed) {  // short clips keep the proportions, without waving
    const double shrink = static_cast<double>(frames) / needed;
    approach_n = std::max(2, static_cast<int>(std::lround(approach_n * shrink)));
    contact_n = std::max(1, static_cast<int>(std::lround(contact_n * shrink)));
    after_n = frames - approach_n - contact_n;
  }
  f_a_ = frames - approach_n - contact_n - after_n;
  f_c_ = f_a_ + approach_n;
  f_e_ = f_c_ + contact_n;
  t_a_ = f_a_ / fps_;
  t_c_ = f_c_ / fps_;
  t_e_ = f_e_ / fps_;
  blend_ = std::min(0.4, 0.3 * (t_c_ - t_a_));
}

// Where the target rests on the desk, where it shows when the approach starts (p_a_) and where
// the approach brings it (goal_, just beyond the tip).
void Script::PlaceTarget(const Setup& setup, cv::RNG& rng) {
  const ClipSpec& spec = *setup.spec;
  // Where waving leaves the target when the approach starts: 230-300 px from the tip, on the
  // far side of it, inside the frame.
  const double k = setup.scale;
  const cv::Point2d dir = setup.tool_dir;
  goal_ = setup.tip + dir * (0.8 * 30 * k);
  p_a_ = goal_ + dir * (150 * k);
  const double margin = 60 * k;
  for (int attempt = 0; attempt < 64; ++attempt) {
    const double a = std::atan2(dir.y, dir.x) + Uniform(rng, -75, 75) * kDeg;
    const cv::Point2d p =
        goal_ + cv::Point2d(std::cos(a), std::sin(a)) * (Uniform(rng, 230, 300) * k);
    if (p.x > margin && p.y > margin && p.x < spec.width - margin && p.y < spec.height - margin) {
      p_a_ = p;
      break;
    }
  }
  hunt_amp_ = Uniform(rng, 20, 35) * k;
  const Pose at_a = waving_.At(t_a_);
  height_a_ = at_a.height;
  target_base_ = camera_.BackProject(at_a, p_a_, -target_radius_);

  // The tip touches the near side of the target: aim its centre 0.8 radii beyond the tip.
  for (int i = 0; i < 3; ++i) {
    const TargetDraw td = ProjectTarget(camera_, ApproachPose(t_c_), target_base_, target_radius_);
    goal_ = setup.tip + dir * (0.8 * td.radius);
  }
}

// Where the miss takes the target in the image, and which way a bump or roll moves it on the
// desk.
void Script::SetUpEvent(const Setup& setup, cv::RNG& rng) {
  const ClipSpec& spec = *setup.spec;
  const cv::Point2d dir = setup.tool_dir;
  const TargetDraw at_contact =
      ProjectTarget(camera_, ApproachPose(t_c_), target_base_, target_radius_);

  // Miss: out past the tool on a seeded side, far enough to leave the frame.
  const double side = rng.uniform(0, 2) == 0 ? -1 : 1;
  const double turn = side * 35 * kDeg;
  miss_dir_ = cv::Point2d(-dir.x * std::cos(turn) + dir.y * std::sin(turn),
                          -dir.x * std::sin(turn) - dir.y * std::cos(turn));
  miss_len_ = DistanceToLeave(goal_, miss_dir_, spec.width, spec.height) + 3 * at_contact.radius;

  // Bump and roll: the desk direction that shows as the tool direction (bump) or as image
  // left / right (rolls) at the contact point.
  cv::Point2d image_dir = dir;
  if (event_ == Event::kRollLeft) image_dir = {-1, 0};
  if (event_ == Event::kRollRight) image_dir = {1, 0};
  const Pose at_c = ApproachPose(t_c_);
  const cv::Vec3d w0 = camera_.BackProject(at_c, goal_, -target_radius_);
  const cv::Vec3d w1 = camera_.BackProject(at_c, goal_ + image_dir * 10.0, -target_radius_);
  const cv::Point2d d(w1[0] - w0[0], w1[1] - w0[1]);
  roll_dir_ = d / Norm(d);
  roll_len_ = (event_ == Event::kBump ? 7.0 : 3.5) * target_radius_;
}

// Image distance along dir from p to the frame border.
double Script::DistanceToLeave(cv::Point2d p, cv::Point2d dir, int w, int h) {
  double best = 1e9;
  if (dir.x > 1e-9) best = std::min(best, (w - 1 - p.x) / dir.x);
  if (dir.x < -1e-9) best = std::min(best, -p.x / dir.x);
  if (dir.y > 1e-9) best = std::min(best, (h - 1 - p.y) / dir.y);
  if (dir.y < -1e-9) best = std::min(best, -p.y / dir.y);
  return best;
}

}  // namespace fs::clipgen::internal
