// The script of a clip (private to tools/clipgen): the camera pose, the target's place on the
// desk and the truth labels over time, for waving, slowing, still and contact clips.
#pragma once

#include <opencv2/core.hpp>
#include <string_view>

#include "camera.h"
#include "fs/base/frame_size.h"

namespace fs::clipgen::internal {

// The shortest contact clip that still has an approach, the event and time after it.
inline constexpr int kMinContactFrames = 20;

class Script {
 public:
  struct Setup {
    const ClipSpec* spec = nullptr;
    Camera camera{kReferenceWidthPx, kReferenceHeightPx};
    cv::Point2d tip;       // nominal tool tip (no wobble)
    cv::Point2d tool_dir;  // unit, from the hand corner toward the tip
    double scale = 1;      // ReferenceScale(frame width)
  };

  // The path draws from camera_rng, the target from rng; look_at is the desk point the base
  // pose sees at the image centre.
  Script(const Setup& setup, cv::RNG& camera_rng, cv::RNG& rng, cv::Point2d look_at);

  bool has_target() const { return has_target_; }
  double target_radius() const { return target_radius_; }

  // The camera at time t (seconds from the first frame).
  Pose PoseAt(double t) const;
  // The target's centre on the desk at time t (it rests at -radius, on the desk).
  cv::Vec3d TargetAt(double t) const;

  // The truth labels: "approach" | "contact" | "after" and the event name on contact frames of
  // contact and demo clips, "none" otherwise.
  std::string_view Phase(int frame) const;
  std::string_view EventAt(int frame) const;

 private:
  enum class Event { kMiss, kBump, kRollLeft, kRollRight };
  static std::string_view EventName(Event e);

  double SlowedTime(double t) const;
  double Ease(double s) const;
  Pose ApproachPose(double t) const;
  Pose Steadied(const Pose& w, double damping) const;
  Pose MissPose(double t) const;
  Pose Coast(double t, double t0, bool from_miss) const;

  void SetUpContact(const Setup& setup, cv::RNG& rng);
  void SetUpTimeline(int frames);
  void PlaceTarget(const Setup& setup, cv::RNG& rng);
  void SetUpEvent(const Setup& setup, cv::RNG& rng);
  static double DistanceToLeave(cv::Point2d p, cv::Point2d dir, int w, int h);

  static constexpr double kResidual = 0.3;  // approach speed at contact / mean approach speed
  static constexpr double kDescent = 0.3;   // the camera ends 30 % lower (the target grows)
  static constexpr double kHuntHz = 0.7;    // side-to-side corrections while approaching
  static constexpr double kBumpLift = 0.08;

  ClipType type_;
  Camera camera_;
  double fps_;
  WavingPath waving_;
  double duration_ = 0;
  bool has_target_ = false;
  double target_radius_ = 0;
  cv::Vec3d target_base_{0, 0, 0};
  Event event_ = Event::kRollLeft;
  // Frames and times where the approach, the contact and the time after it start.
  int f_a_ = 0, f_c_ = 0, f_e_ = 0;
  double t_a_ = 0, t_c_ = 0, t_e_ = 0, blend_ = 0.4;
  double height_a_ = 0;
  double hunt_amp_ = 0;
  cv::Point2d goal_, p_a_;
  cv::Point2d miss_dir_;
  double miss_len_ = 0;
  cv::Point2d roll_dir_;
  double roll_len_ = 0;
};

}  // namespace fs::clipgen::internal
