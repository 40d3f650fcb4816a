#include "fs/firmware/policy.h"

#include <cmath>
#include <cstdlib>

#include "fs/firmware/ring_geometry.h"

namespace fs::firmware {
namespace {

constexpr int kUp = LineOf(Tactor::kUp), kRight = LineOf(Tactor::kRight),
              kDown = LineOf(Tactor::kDown), kLeft = LineOf(Tactor::kLeft);

Cue Opposite(Cue c) {
  switch (c) {
    case Cue::kUp:
      return Cue::kDown;
    case Cue::kDown:
      return Cue::kUp;
    case Cue::kLeft:
      return Cue::kRight;
    case Cue::kRight:
      return Cue::kLeft;
    default:
      return Cue::kNone;
  }
}

}  // namespace

int LineOf(Cue cue) {
  switch (cue) {
    case Cue::kUp:
      return kUp;
    case Cue::kRight:
      return kRight;
    case Cue::kDown:
      return kDown;
    case Cue::kLeft:
      return kLeft;
    default:
      return -1;
  }
}

Cue CueOf(Tactor tactor) {
  switch (tactor) {
    case Tactor::kUp:
      return Cue::kUp;
    case Tactor::kRight:
      return Cue::kRight;
    case Tactor::kDown:
      return Cue::kDown;
    case Tactor::kLeft:
      return Cue::kLeft;
  }
  return Cue::kNone;
}

const char* CueName(Cue cue) {
  switch (cue) {
    case Cue::kNone:
      return "none";
    case Cue::kUp:
      return "up";
    case Cue::kRight:
      return "right";
    case Cue::kDown:
      return "down";
    case Cue::kLeft:
      return "left";
    case Cue::kOutOfView:
      return "out_of_view";
    case Cue::kMiss:
      return "miss";
    case Cue::kBump:
      return "bump";
    case Cue::kRollLeft:
      return "roll_left";
    case Cue::kRollRight:
      return "roll_right";
    case Cue::kReady:
      return "ready";
    case Cue::kCameraLost:
      return "camera_lost";
    case Cue::kCameraBack:
      return "camera_back";
    case Cue::kToolFound:
      return "tool_found";
    case Cue::kToolLost:
      return "tool_lost";
    case Cue::kPaused:
      return "paused";
    case Cue::kResumed:
      return "resumed";
    case Cue::kModeTool:
      return "mode_tool";
    case Cue::kModeReach:
      return "mode_reach";
    case Cue::kFault:
      return "fault";
  }
  return "none";
}

// ---- policy ----

Policy::Policy(const GuidanceParams& guidance, const ContactParams& contact, ToolOrigin origin,
               int width, int height)
    : g_(guidance),
      classifier_(contact, origin, width, height),
      contact_(contact),
      width_(width),
      height_(height) {
  scale_ = ReferenceScale(width);
}

vision::Point AimPoint(const GuidanceParams& guidance, int width, int height) {
  const double scale = ReferenceScale(width);
  return {width / 2 + static_cast<int>(std::lround(guidance.aim_dx * scale)),
          height / 2 + static_cast<int>(std::lround(guidance.aim_dy * scale))};
}

vision::Point Policy::Reference(const vision::FrameAnalysis& a) const {
  if (g_.mode == Mode::kTool) return a.tool.has_tool() ? a.tool.tip : vision::Point{};
  return AimPoint(g_, width_, height_);
}

Cue Policy::Direction(double ex, double ey) {
  // The camera's mounting on the ring: turn e into the ring's frame (ring_geometry.h).
  const Vec2 ring = ImageToRing({ex, ey}, {g_.rotation, g_.mirror});
  const double x = ring.x, y = ring.y;
  const double ax = std::abs(x), ay = std::abs(y);
  if (axis_ == 0 && ay > g_.hysteresis * ax) {
    axis_ = 1;
  } else if (axis_ == 1 && ax > g_.hysteresis * ay) {
    axis_ = 0;
  } else if (axis_ < 0) {
    axis_ = ax >= ay ? 0 : 1;
  }
  if (axis_ == 0) return x > 0 ? Cue::kRight : Cue::kLeft;
  return y > 0 ? Cue::kDown : Cue::kUp;
}

Pattern Policy::Pulse(Cue direction) const {
  return Pattern::Sequence({LineOf(direction)}, static_cast<uint32_t>(g_.pulse_ms) * 1000,
                           static_cast<uint32_t>(g_.gap_ms) * 1000, CuePriority::kGuidance,
                           static_cast<uint8_t>(direction));
}

bool Policy::WantsQuadrants(const vision::FrameAnalysis& a) const {
  return a.target.found && Reference(a).x >= 0 &&
         a.target.area >= contact_.area * scale_ * scale_ / 2;
}

bool Policy::WantsWorldShift(const vision::FrameAnalysis& a) const {
  if (contact_.world_px <= 0 || !WantsQuadrants(a)) return false;
  if (classifier_.in_contact()) return true;  // every frame of a contact's window
  const vision::Point ref = Reference(a);
  // Before a contact only the hand's travel is wanted: one frame in kApproachEvery does.
  return frames_ % kApproachEvery == 0 &&
         std::hypot(a.target.x - ref.x, a.target.y - ref.y) <= classifier_.hold_radius();
}

Pattern Policy::Corrective(Motion motion) const {
  const uint32_t on = static_cast<uint32_t>(g_.pulse_ms) * 1000;
  const uint32_t gap = static_cast<uint32_t>(g_.gap_ms) * 1000;
  // With no direction suggested yet, "forward" is up (the tool points away from the hand).
  const Cue last = last_direction_ == Cue::kNone ? Cue::kUp : last_direction_;
  Pattern p;
  switch (motion) {
    case Motion::kMiss: {  // move the hand back: the tactor opposite the last direction, twice
      const int line = LineOf(Opposite(last));
      p = Pattern::Sequence({line, line}, on, gap, CuePriority::kCorrective, 0);
      p.cue = static_cast<uint8_t>(Cue::kMiss);
      break;
    }
    case Motion::kBump: {  // move forward: the last direction, twice
      const int line = LineOf(last);
      p = Pattern::Sequence({line, line}, on, gap, CuePriority::kCorrective, 0);
      p.cue = static_cast<uint8_t>(Cue::kBump);
      break;
    }
    case Motion::kRollRight:  // twist right: clockwise
      p = Pattern::Sequence({kUp, kRight, kDown, kLeft}, on, gap, CuePriority::kCorrective, 0);
      p.cue = static_cast<uint8_t>(Cue::kRollRight);
      break;
    case Motion::kRollLeft:  // twist left: counter-clockwise
      p = Pattern::Sequence({kUp, kLeft, kDown, kRight}, on, gap, CuePriority::kCorrective, 0);
      p.cue = static_cast<uint8_t>(Cue::kRollLeft);
      break;
    case Motion::kNone:
    case Motion::kUnsure:  // "not sure" plays nothing
      break;
  }
  return p;
}

int64_t Policy::RepeatUs(int area) const {
  const int64_t base = int64_t{g_.repeat_ms} * 1000;
  if (!g_.proximity) return base;
  const double area_scale = scale_ * scale_;
  if (area >= g_.near_area * area_scale) return base / 4;
  if (area >= g_.mid_area * area_scale) return base / 2;
  return base;
}

void Policy::TrackTip(const vision::FrameAnalysis& a) {
  if (a.tool.state == vision::ToolState::kNone) {
    tip_run_ = 0;
    return;
  }
  if (a.tool.state != vision::ToolState::kTracking) return;  // held: as sure as the tip it holds
  const double limit = kConfirmPx * scale_;
  const bool near = last_seen_tip_.x >= 0 &&
                    std::hypot(a.tool.tip.x - last_seen_tip_.x, a.tool.tip.y - last_seen_tip_.y) <=
                        limit;
  tip_run_ = near ? tip_run_ + 1 : 1;
  last_seen_tip_ = a.tool.tip;
}

Decision Policy::Update(const vision::FrameAnalysis& a, const vision::QuadrantSums& q,
                        bool have_quadrants, int64_t t_us, const vision::WorldShift& world) {
  Decision d;
  ++frames_;
  TrackTip(a);
  if (!ever_seen_ && seen_us_ == 0) seen_us_ = t_us;  // the alert clock starts with the run
  const vision::Point ref = Reference(a);
  const bool have_ref = ref.x >= 0;
  const bool visible = a.target.found && have_ref;

  const double ex = a.target.x - ref.x;
  const double ey = a.target.y - ref.y;
  const double area_scale = scale_ * scale_;
  const bool imminent = visible && have_quadrants && a.target.area >= contact_.area * area_scale &&
                        std::hypot(ex, ey) <= contact_.radius_px * scale_;
  // The target still in view but no tip to read its motion against (the tracker lost the tool
  // or is not sure of it): the contact cannot be judged. That is not the target leaving the view
  // (the classifier's rule 2), so the contact ends with no verdict.
  if (a.target.found && !have_ref) classifier_.Abandon();
  const Motion motion = classifier_.Update(
      imminent, visible, ref, q, a.target.x, a.target.y, a.target.area,
      a.tool.total_blocks > 0 ? static_cast<double>(a.tool.moving_blocks) / a.tool.total_blocks
                              : 0.0,
      t_us, world);
  d.contact = classifier_.in_contact() || motion != Motion::kNone;
  if (motion == Motion::kUnsure) {
    d.motion = motion;  // recorded; no sequence, and guidance resumes after the contact
    return d;
  }
  if (motion != Motion::kNone) {
    d.motion = motion;
    d.pattern = Corrective(motion);
    d.cue = static_cast<Cue>(d.pattern.cue);
    busy_until_us_ = t_us + d.pattern.DurationUs();
    current_ = Cue::kNone;
    return d;
  }

  if (visible) {
    seen_us_ = t_us;
    ever_seen_ = true;
    if (t_us < busy_until_us_ || classifier_.in_contact()) return d;
    if (std::hypot(ex, ey) <= g_.on_target_px * scale_) {
      current_ = Cue::kNone;
      return d;
    }
    const Cue dir = Direction(ex, ey);
    pending_run_ = dir == pending_ ? pending_run_ + 1 : 1;
    pending_ = dir;
    // Not sure yet (a new tip, or a direction one frame says): nothing, and no alert either.
    if (!TipConfirmed() || (dir != current_ && pending_run_ < g_.confirm_frames)) return d;
    d.standing = dir;
    if (dir != current_ || t_us - last_guidance_us_ >= RepeatUs(a.target.area)) {
      d.cue = dir;
      d.pattern = Pulse(dir);
      last_guidance_us_ = t_us;
      current_ = dir;
      last_direction_ = dir;
    }
    return d;
  }

  current_ = Cue::kNone;
  pending_run_ = 0;
  if (t_us - seen_us_ >= int64_t{g_.lost_ms} * 1000 &&
      t_us - last_alert_us_ >= int64_t{g_.alert_repeat_ms} * 1000) {
    // The most alarming signal: fast alternation, distinct from any direction or sequence.
    d.cue = Cue::kOutOfView;
    d.pattern = Pattern::Sequence({kUp, kDown, kUp, kDown}, kAlertPulseUs, kAlertGapUs,
                                  CuePriority::kAlert, static_cast<uint8_t>(Cue::kOutOfView));
    last_alert_us_ = t_us;
  }
  return d;
}

}  // namespace fs::firmware
