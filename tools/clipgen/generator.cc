// ClipGenerator: each frame's desk with motion blur, the tool and the thumb over it, the sensor,
// and the frame's truth.
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "camera.h"
#include "desk.h"
#include "fs/base/frame_size.h"
#include "fs/clipgen/clipgen.h"
#include "held_tool.h"
#include "internal.h"
#include "script.h"
#include "sensor.h"
#include "target.h"

namespace fs::clipgen {
namespace {

using internal::Camera;
using internal::Norm;
using internal::Pose;

// Shutter open for this fraction of the frame interval; the sub-frames spread over it.
constexpr double kExposureFraction = 0.4;
constexpr int kSubFrames = 3;
// Renders are the main cost, so the sub-frames adapt to the spread between the first and the
// last: below kOneRenderPx the blur is invisible (one render); below kTwoRendersPx two renders
// at most 2 px apart look smooth; above, three (see RenderBlurredDesk()).
constexpr double kOneRenderPx = 0.25;
constexpr double kTwoRendersPx = 4;

// The sub-frames of one exposure: times, desk-to-image homographies and target centres.
struct SubFrames {
  std::array<double, kSubFrames> times;
  std::array<cv::Matx33d, kSubFrames> hs;
  std::array<cv::Vec3d, kSubFrames> targets;
  static constexpr int kMid = kSubFrames / 2;
};

// Pixel count and coordinate sums of a mask.
struct Moments {
  int64_t m00 = 0, m10 = 0, m01 = 0;
};

}  // namespace

struct ClipGenerator::Impl {
  explicit Impl(const ClipSpec& s) : spec(s), camera(s.width, s.height) {
    valid = ValidateSpec(spec).ok();
    if (!valid) return;
    const cv::Size size(spec.width, spec.height);
    // Geometry is designed at the 640x480 reference frame and scales with the width.
    const double scale = ReferenceScale(spec.width);
    desk_view.emplace(spec, camera);
    held.emplace(spec, scale);

    cv::RNG camera_rng = internal::MakeRng(spec.seed, internal::Stream::kCamera);
    const cv::Point2d look_at(
        internal::kWorldWidth / 2.0 + internal::Uniform(camera_rng, -60, 60),
        internal::kWorldHeight / 2.0 + internal::Uniform(camera_rng, -40, 40));
    internal::Script::Setup setup;
    setup.spec = &spec;
    setup.camera = camera;
    setup.tip = held->nominal_tip();
    setup.tool_dir = held->direction();
    setup.scale = scale;
    cv::RNG target_rng = internal::MakeRng(spec.seed, internal::Stream::kTarget);
    script.emplace(setup, camera_rng, target_rng, look_at);
    sensor.emplace(spec);

    tool_mask = cv::Mat::zeros(size, CV_8U);
    attached_mask = cv::Mat::zeros(size, CV_8U);
    target_mask = cv::Mat::zeros(size, CV_8U);
    disc = cv::Mat::zeros(size, CV_8U);
  }

  // Desk rendered through one pose (BGRA), with the target drawn on it; at half resolution
  // from the half-resolution desk when `half`.
  void RenderDesk(const Pose& pose, const cv::Vec3d& target_centre, bool half, cv::Mat& out) {
    desk_view->Render(pose, half, out);
    if (script->has_target()) {
      internal::DrawTarget(camera, pose, target_centre, script->target_radius(), half ? 0.5 : 1.0,
                           out);
    }
  }

  SubFrames SubFramesAt(double t) const {
    SubFrames s;
    for (int k = 0; k < kSubFrames; ++k) {
      s.times[k] =
          t + (static_cast<double>(k) / (kSubFrames - 1) - 0.5) * kExposureFraction / spec.fps;
      s.hs[k] = camera.Homography(script->PoseAt(s.times[k]));
      s.targets[k] = script->TargetAt(s.times[k]);
    }
    return s;
  }

  // Motion blur: the desk (BGR) averaged over sub-frames spread over the exposure, fewer when
  // they would nearly coincide; and the exact target disc of the middle one.
  void RenderBlurredDesk(const SubFrames& s) {
    constexpr int kMid = SubFrames::kMid;
    const std::array<double, kSubFrames>& times = s.times;
    const double spread =
        std::max(Spread(s.hs), Norm(TargetImageShift(times.front(), times.back(), s.targets)));
    if (spread < kOneRenderPx) {
      RenderDesk(script->PoseAt(times[kMid]), s.targets[kMid], false, render);
    } else if (spread < kTwoRendersPx) {
      // Two renders a quarter of the exposure either side of the middle.
      for (int k = 0; k < 2; ++k) {
        const double tk = (times[kMid] + times[k == 0 ? 0 : kSubFrames - 1]) / 2;
        RenderDesk(script->PoseAt(tk), script->TargetAt(tk), false, k == 0 ? render : other);
      }
      cv::addWeighted(render, 0.5, other, 0.5, 0, render);
    } else {
      // Fast motion: the middle sub-frame at full resolution, the two ends at half. The ends
      // are smeared by the motion anyway, and this costs well under three full renders.
      RenderDesk(script->PoseAt(times[kMid]), s.targets[kMid], false, render);
      RenderDesk(script->PoseAt(times[0]), s.targets[0], true, half_a);
      RenderDesk(script->PoseAt(times[kSubFrames - 1]), s.targets[kSubFrames - 1], true, half_b);
      cv::addWeighted(half_a, 0.5, half_b, 0.5, 0, half_a);
      cv::resize(half_a, other, render.size(), 0, 0, cv::INTER_LINEAR);
      cv::addWeighted(render, 1.0 / 3, other, 2.0 / 3, 0, render);
    }
    cv::cvtColor(render, desk, cv::COLOR_BGRA2BGR);
    disc_roi = internal::TargetDisc(
        script->has_target() ? internal::ProjectTarget(camera, script->PoseAt(times[kMid]),
                                                       s.targets[kMid], script->target_radius())
                             : internal::TargetDraw{},
        disc);
  }

  // The visible target: its disc minus whatever the tool and thumb cover, into target_mask.
  Moments VisibleTarget() {
    target_mask.setTo(0);
    Moments m;
    for (int y = disc_roi.y; y < disc_roi.y + disc_roi.height; ++y) {
      const uchar* d = disc.ptr<uchar>(y);
      const uchar* a = attached_mask.ptr<uchar>(y);
      uchar* t = target_mask.ptr<uchar>(y);
      for (int x = disc_roi.x; x < disc_roi.x + disc_roi.width; ++x) {
        if (!d[x] || a[x]) continue;
        t[x] = 255;
        ++m.m00;
        m.m10 += x;
        m.m01 += y;
      }
    }
    return m;
  }

  // Background displacement at the image centre since the previous frame; 0 on frame 0.
  double MotionPx(double t) const {
    if (frame == 0) return 0;
    const cv::Point2d centre((spec.width - 1) * 0.5, (spec.height - 1) * 0.5);
    const cv::Matx33d now = camera.Homography(script->PoseAt(t));
    const cv::Matx33d before = camera.Homography(script->PoseAt(t - 1 / spec.fps));
    // Exactly 0 for a still camera, not the rounding left by before * now^-1.
    return now == before ? 0 : Norm(internal::Apply(before * now.inv(), centre) - centre);
  }

  bool Next(cv::Mat& bgr, bench::TruthRow& truth) {
    if (!valid || frame >= spec.frames) return false;
    const double t = frame / spec.fps;

    // Reuse the last desk when nothing on it moved.
    const SubFrames s = SubFramesAt(t);
    if (!(have_last && s.hs == last_hs && s.targets == last_targets)) {
      RenderBlurredDesk(s);
      last_hs = s.hs;
      last_targets = s.targets;
      have_last = true;
    }
    desk.copyTo(scene);
    held->Draw(t, scene, tool_mask, attached_mask);
    const Moments target = VisibleTarget();
    sensor->Capture(t, scene, bgr);

    truth = bench::TruthRow{};
    truth.frame = frame;
    const cv::Point2d tip = held->Tip(tool_mask);
    truth.tip_x = tip.x;
    truth.tip_y = tip.y;
    if (target.m00 > 0) {
      truth.target_x = static_cast<double>(target.m10) / target.m00;
      truth.target_y = static_cast<double>(target.m01) / target.m00;
      truth.target_area = static_cast<double>(target.m00);
    }
    truth.phase = std::string(script->Phase(frame));
    truth.event = std::string(script->EventAt(frame));
    truth.motion_px = MotionPx(t);
    ++frame;
    return true;
  }

  // How far the target moves in the image between two times (0 without a target).
  cv::Point2d TargetImageShift(double t0, double t1,
                               const std::array<cv::Vec3d, kSubFrames>& targets) const {
    if (!script->has_target() || targets.front() == targets.back()) return {0, 0};
    const double r = script->target_radius();
    const internal::TargetDraw a =
        internal::ProjectTarget(camera, script->PoseAt(t0), targets.front(), r);
    const internal::TargetDraw b =
        internal::ProjectTarget(camera, script->PoseAt(t1), targets.back(), r);
    return b.centre - a.centre;
  }

  // Largest corner displacement between the first and the last sub-frame.
  double Spread(const std::array<cv::Matx33d, kSubFrames>& hs) const {
    const cv::Matx33d between = hs.back() * hs.front().inv();
    double worst = 0;
    for (const cv::Point2d c :
         {cv::Point2d(0, 0), cv::Point2d(spec.width - 1, 0), cv::Point2d(0, spec.height - 1),
          cv::Point2d(spec.width - 1, spec.height - 1)}) {
      worst = std::max(worst, Norm(internal::Apply(between, c) - c));
    }
    return worst;
  }

  ClipSpec spec;
  Camera camera;
  bool valid = false;
  // Set up only for a valid spec.
  std::optional<internal::DeskView> desk_view;
  std::optional<internal::HeldTool> held;
  std::optional<internal::Script> script;
  std::optional<internal::Sensor> sensor;

  int frame = 0;
  cv::Mat render, other;   // full-resolution BGRA sub-frames
  cv::Mat half_a, half_b;  // half-resolution BGRA sub-frames
  cv::Mat desk, scene, disc;
  cv::Rect disc_roi;
  bool have_last = false;
  std::array<cv::Matx33d, kSubFrames> last_hs;
  std::array<cv::Vec3d, kSubFrames> last_targets;
  cv::Mat tool_mask, attached_mask, target_mask;
};

ClipGenerator::ClipGenerator(const ClipSpec& spec) : impl_(std::make_unique<Impl>(spec)) {}
ClipGenerator::~ClipGenerator() = default;
ClipGenerator::ClipGenerator(ClipGenerator&&) noexcept = default;
ClipGenerator& ClipGenerator::operator=(ClipGenerator&&) noexcept = default;

bool ClipGenerator::Next(cv::Mat& bgr, bench::TruthRow& truth) { return impl_->Next(bgr, truth); }
const cv::Mat& ClipGenerator::tool_mask() const { return impl_->tool_mask; }
const cv::Mat& ClipGenerator::attached_mask() const { return impl_->attached_mask; }
const cv::Mat& ClipGenerator::target_mask() const { return impl_->target_mask; }
bool ClipGenerator::photo_fallback() const {
  return impl_->desk_view && impl_->desk_view->photo_fallback();
}
const ClipSpec& ClipGenerator::spec() const { return impl_->spec; }

}  // namespace fs::clipgen
