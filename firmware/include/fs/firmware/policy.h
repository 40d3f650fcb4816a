// The guidance policy: from what vision saw to what the wearer feels (design §2 steps 8-11, §3).
//
// Per frame it decides at most one cue:
//   - guidance: one tactor for the dominant axis of e = target - tip (tool mode) or target - aim
//     point (reach mode), after rotating e by the camera's mounting on the ring. Inside the
//     on-target radius, nothing. The axis changes only when the other axis is `hysteresis` times
//     larger, so |ex| ~ |ey| does not flip back and forth. Repeats every repeat_ms while the error
//     persists (faster in nearer proximity bands when proximity coding is on). A new direction
//     is cued only once it has held for confirm_frames frames in a row, and in tool mode only
//     from a confirmed tip: one seen (not held) on confirm_frames frames in a row, each within
//     kConfirmPx of the one before. A tip that flashes up once on a plate and is then held, or
//     a target that one frame puts elsewhere, is "I don't know", not a cue;
//   - out-of-view alert: the target (or, in tool mode, the tool) has been missing for lost_ms;
//   - contact: when the target is big and close to the tip, the quadrant motion classifier runs on
//     every pair of frames (ContactClassifier) and its verdict triggers the Table I sequence.
// The policy is pure logic on fixed state: no clock, no allocation, no I/O.
#pragma once

#include <cstdint>

#include "fs/base/frame_size.h"
#include "fs/base/ring.h"
#include "fs/firmware/contact.h"
#include "fs/firmware/scheduler.h"
#include "fs/vision/analyzer.h"

namespace fs::firmware {

enum class Mode : uint8_t { kTool, kReach };

// Cue ids, as the CSV and the edge log write them.
enum class Cue : uint8_t {
  kNone,
  kUp,
  kRight,
  kDown,
  kLeft,
  kOutOfView,
  kMiss,
  kBump,
  kRollLeft,
  kRollRight,
  // The ring's own states (ring_state.h), never chosen by the policy.
  kReady,
  kCameraLost,
  kCameraBack,
  kToolFound,
  kToolLost,
  kPaused,
  kResumed,
  kModeTool,
  kModeReach,
  kFault,
};
inline constexpr int kCueCount = static_cast<int>(Cue::kFault) + 1;
const char* CueName(Cue cue);

// The tactor line a direction cue drives (fs::Tactor's value); -1 for every other cue.
int LineOf(Cue cue);
// The direction cue of a tactor.
Cue CueOf(Tactor tactor);

// The out-of-view alert's pulses (fast alternation, shorter than any guidance pulse).
inline constexpr uint32_t kAlertPulseUs = 40'000;
inline constexpr uint32_t kAlertGapUs = 30'000;

struct GuidanceParams {
  Mode mode = Mode::kTool;
  // Pixel values are for 640x480 and scale with the frame width.
  int on_target_px = 24;
  double hysteresis = 1.3;
  int repeat_ms = 500;
  int pulse_ms = 90;  // the wearer's duration (profile)
  int gap_ms = 50;    // between pulses of one sequence
  int rotation = 0;   // camera mounting on the ring, degrees clockwise: 0, 90, 180, 270
  bool mirror = false;
  int aim_dx = 0;  // reach mode: the wearer's calibrated aim offset from the image centre
  int aim_dy = 0;
  int lost_ms = 600;  // missing this long before the out-of-view alert
  int alert_repeat_ms = 1500;
  bool proximity = false;  // pulse-train rate by target size band
  int near_area = 12000;   // px: near band from here (repeat_ms / 4)
  int mid_area = 3000;     // px: mid band from here (repeat_ms / 2)
  int confirm_frames = 3;  // a new direction, and a new tip, hold this many frames (1: at once)
};

// How far a seen tip may move between frames and still be the same tip being confirmed (px at
// 640x480; the hand's fastest sweep moves the tip about 25 px a frame at 30 fps).
inline constexpr int kConfirmPx = 40;

// Reach mode's aim point in a width x height image: the centre plus the wearer's offset (given at
// 640 px wide, scaled). The policy guides it to the target; bench --truth judges cues from it.
vision::Point AimPoint(const GuidanceParams& guidance, int width, int height);

struct Decision {
  Cue cue = Cue::kNone;  // a cue started this frame
  Pattern pattern;       // what to submit when cue != kNone
  // The direction guidance stands by on this frame, cued now or earlier and not yet due again;
  // kNone when it stands by none (not sure, on target, no target, a contact). A direction cue
  // held back while a state pattern plays is played only if this still names it.
  Cue standing = Cue::kNone;
  bool contact = false;  // contact imminent this frame
  Motion motion = Motion::kNone;
};

class Policy {
 public:
  Policy(const GuidanceParams& guidance, const ContactParams& contact, ToolOrigin origin, int width,
         int height);

  // One frame. `q` is the quadrant sums around the tip (tool mode) or aim point (reach mode),
  // valid when `have_quadrants`; `world`, the world's shift around the target since the last
  // frame (measured when `have_quadrants`, else unknown), for the contact classifier.
  Decision Update(const vision::FrameAnalysis& a, const vision::QuadrantSums& q,
                  bool have_quadrants, int64_t t_us, const vision::WorldShift& world = {});

  // Whether this frame may be near contact, so the loop should compute the quadrant sums
  // around Reference() (a full pass over the target mask; skipped when the target is small).
  bool WantsQuadrants(const vision::FrameAnalysis& a) const;
  // Whether the contact classifier uses the world's shift around the target this frame
  // (vision::WorldShiftAroundTarget, up to ~0.25 M sample differences): as for the quadrants, then
  // every frame of a contact and, before one, every kApproachEvery-th frame with the target
  // within twice the contact radius of the tip (the hand's travel as it comes).
  bool WantsWorldShift(const vision::FrameAnalysis& a) const;
  static constexpr int kApproachEvery = 8;
  // The point the error is measured from this frame (tip or aim point), {-1,-1} if none.
  vision::Point Reference(const vision::FrameAnalysis& a) const;
  Cue last_direction() const { return last_direction_; }
  // The direction cue for an image error e (target - reference), one axis at a time: e turned
  // into the ring's frame by the camera's mounting (ring_geometry.h), the dominant axis kept
  // until the other is guidance.hysteresis times larger. Update() calls it; it keeps that axis.
  Cue Direction(double ex, double ey);

 private:
  // Tool mode: counts the frames the tip has been seen in a row at about one place.
  void TrackTip(const vision::FrameAnalysis& a);
  bool TipConfirmed() const { return g_.mode == Mode::kReach || tip_run_ >= g_.confirm_frames; }
  Pattern Pulse(Cue direction) const;
  Pattern Corrective(Motion motion) const;
  int64_t RepeatUs(int area) const;

  GuidanceParams g_;
  ContactClassifier classifier_;
  uint32_t frames_ = 0;  // Update() calls, for WantsWorldShift's turn
  ContactParams contact_;
  double scale_ = 1.0;
  int width_ = kReferenceWidthPx;
  int height_ = 480;
  int axis_ = -1;  // 0 x, 1 y, -1 none yet
  Cue last_direction_ = Cue::kNone;
  Cue current_ = Cue::kNone;
  int64_t last_guidance_us_ = -1'000'000'000;
  int64_t last_alert_us_ = -1'000'000'000;
  int64_t seen_us_ = 0;  // last time everything needed was visible
  bool ever_seen_ = false;
  int64_t busy_until_us_ = 0;  // a corrective sequence is playing
  int tip_run_ = 0;            // frames in a row the tip was seen near the last seen one
  vision::Point last_seen_tip_{-1, -1};
  Cue pending_ = Cue::kNone;  // the direction of the frames in a row, not yet cued
  int pending_run_ = 0;
};

}  // namespace fs::firmware
