// Contact and the quadrant motion classification (design §2 steps 9-10, seed 001 §2.2.2).
#pragma once

#include <array>
#include <cstdint>

#include "fs/vision/components.h"
#include "fs/vision/image.h"
#include "fs/vision/target.h"
#include "fs/vision/world_shift.h"

namespace fs::firmware {

// kUnsure: the target moved like an event but like none of the four clearly enough to say which;
// the ring plays no sequence (a wrong one sends the hand the wrong way).
enum class Motion : uint8_t { kNone, kMiss, kBump, kRollLeft, kRollRight, kUnsure };
const char* MotionName(Motion motion);

// Checked on clipgen's tuning seeds 30-60 (124 events; the whole-run tests assert on the suite
// from scoring seeds 5101-5116), one at a time: these values name all 124 with no "unsure" and
// no wrong sequence, and each neighbour tried does no better (move_px 24 / 40, hand_moving 0.10
// / 0.30, window_frames 4: 122-123 right, 1-2 wrong sequences; bump_shrink 0.10 / 0.20 and
// window_frames 6: the same 124).
struct ContactParams {
  // Pixel values are for 640x480 and scale with the frame.
  int area = 1000;            // px: target at least this big ...
  int radius_px = 110;        // ... with its centre this close to the tip: contact imminent
  int window_frames = 5;      // frames the motion is summed over (1..kMaxWindow)
  int move_px = 32;           // target centre displacement over the window that is an event
  double bump_shrink = 0.15;  // area drop over the window that favours bump in the vote
  int refractory_ms = 1500;   // after a verdict, no new contact for this long
  double hand_moving = 0.20;  // share of moving background tiles that means the hand moved
  // "Not sure" (Motion::kUnsure, no sequence), below which a verdict is not given:
  double unsure_score = 0.4;    // best prototype score (a cosine, plus the area bonus)
  double unsure_margin = 0.05;  // best minus second best (both from clipgen tuning seeds)
  double unsure_along = 0.25;   // |cos| of the motion to the tool when the hand moved
  // The target's own motion on the table over the window (its image motion less the world's
  // shift around it) that makes a hand-moving window an event of the target's own; 0: off (the
  // hand-moving rule then reads the image motion only, as before).
  int world_px = 20;

  static constexpr int kMaxWindow = 16;
};

// Where the target is around the tip and what it just did.
//
// Every frame of a contact the quadrant sums around the tip give the paper's location vector
//   L = ((A1+A4)-(A2+A3), (A3+A4)-(A1+A2)) / (A1+A2+A3+A4)   (x right, y down),
// kept for the record (lx(), ly()), and the target's first moments give its centre c and area A.
// L saturates at +-1 once the target is off the tip, so the motion is read from c: over the last
// window_frames pairs of frames, dc = c_now - c_then and s = A_now / A_then.
// The rule (thresholds in ContactParams):
//   0. |dc| >= move_px is an event (slower drift is the hand still approaching), and so is the
//      target's own motion on the table (0a) reaching move_px. If the hand moved during the
//      window (the block test saw at least hand_moving of the background tiles move on some
//      frame of it), the camera's motion is in dc:
//      a. with the world's shift around the target known on every frame of the window
//         (vision/world_shift.h; a frame the block test saw still counts as no shift), the
//         target's own motion is w = dc - the world's shifts summed over the window. (A world
//         drift of half of world_px or more in the window counts as the hand moving here, even
//         with few tiles moving: a slow drift moves too few of them.) From world_px on, it moved
//         on its own: rule 1's vote on w, "ahead" being the way the hand travelled as it came
//         (the world's shift reversed, averaged over the frames before contact; the tool's
//         direction if the hand did not move then), and "behind" its opposite. A tool that
//         meets a ball pushes it along the hand's travel or off to a side; the tool pointing
//         elsewhere does not change that. Under world_px, the target lay where it was and the
//         hand went on: a miss once all of it is behind the tip (its centre past the tip, along
//         the hand's travel, by its radius from its area: a ball knocked aside falls behind the
//         tip too, but moves on its own meanwhile), else still the approach (no verdict);
//      b. otherwise (some shift unknown: plain world, or world_px 0) the image motion is read as
//         the hand's: the tool went past the target (miss), unless it moved ahead of the tool,
//         against the view (bump, pushed on the way).
//      On generated clips the split is wide: 0.38-0.73 at a miss, at most 0.06 at the others,
//      where the hand stops at contact and only the target moves. A target that comes back
//      with the view while its centre is still ahead of the tip (along the tool) has not been
//      passed: that is the approach, and no verdict yet (scenegen's hands arrive faster than
//      clipgen's, so their approach alone moves the target move_px in a window);
//   1. otherwise (the hand still, the target moving on its own) the verdict is the class
//      whose direction is nearest to dc, among four prototypes in image coordinates:
//        miss        (0, +1)  the target slid down past the tip, behind it;
//        roll_right  (+1, 0)  it rolled off to the right of the tip;
//        roll_left   (-1, 0)  to the left;
//        bump        the tool's pointing direction (hand corner to tip): pushed ahead.
//      Score = cos(dc, prototype), plus 0.3 for bump when s <= 1 - bump_shrink (pushed away, it
//      shrinks) and plus 0.2 for miss when s >= 1 (passing over it, it grows);
//   2. the target left the view while moving fast, or while growing within the contact radius
//      of the tip: the same vote on the last window, else miss.
// "Not sure" instead of a verdict: in rule 1 when the best score is below unsure_score (the
// motion is more than ~60 degrees from every prototype) or within unsure_margin of the second
// (two classes fit alike); in rule 0 when the motion runs across the tool (|cos| < unsure_along).
// The ring then plays no sequence: a wrong correction is worse than none.
// Area alone is not a verdict: the tool hides part of a target that slides under it, so a
// shrinking target may be passing behind the tip, not pushed ahead.
// Contact starts when the contact test passes and lasts while the target stays visible within
// twice the contact radius (it may be partly hidden by the tool as it moves). One verdict per
// contact, then refractory_ms of quiet. A contact whose tip is lost while the target is still
// in view is abandoned (Abandon(): the policy calls it), with no verdict.
class ContactClassifier {
 public:
  ContactClassifier(const ContactParams& params, ToolOrigin origin, int width, int height);

  // One frame. `imminent`: the contact test passed. `visible`: the target was found.
  // `tip`: the reference point; `q`: quadrant sums around it (valid when visible).
  // `hand_motion`: the share of background tiles that moved this frame (the block test, 0..1).
  // `world`: the world's shift around the target since the last frame (unknown when not
  // measured).
  Motion Update(bool imminent, bool visible, vision::Point tip, const vision::QuadrantSums& q,
                double cx, double cy, int area, double hand_motion, int64_t t_us,
                const vision::WorldShift& world = {});
  // Radius within which a started contact lasts (px, scaled): twice the contact radius.
  double hold_radius() const { return hold_radius_; }

  // Ends a contact without a verdict (no refractory time: nothing was said).
  void Abandon() { in_contact_ = false; }

  bool in_contact() const { return in_contact_; }
  // The latest location vector (for drawing and logs).
  double lx() const { return samples_[Last()].lx; }
  double ly() const { return samples_[Last()].ly; }

 private:
  struct Sample {
    double lx = 0, ly = 0, cx = 0, cy = 0;
    int area = 0;
    double hand_motion = 0;
    vision::WorldShift world;
  };
  size_t Last() const {
    return (next_ + ContactParams::kMaxWindow - 1) % ContactParams::kMaxWindow;
  }
  // The vote on the last window; kNone when the target moved less than move_px.
  Motion Vote(vision::Point tip) const;
  // Rule 1's vote on a unit motion (ux, uy): bump along (fx, fy), miss along (bx, by).
  Motion Prototypes(double ux, double uy, double fx, double fy, double bx, double by,
                    double shrink) const;
  // Rule 0a: the target's own motion on the table over samples (then, now], or false when the
  // world's shift is unknown on one of them.
  bool OwnMotion(size_t then, size_t now, double& wx, double& wy) const;

  ContactParams params_;
  double corner_x_ = 0;  // the tool's origin (base/ring.h)
  double corner_y_ = 0;
  double move_px_ = 0;
  double world_px_ = 0;
  double hold_radius_ = 0;
  // The hand's travel before contact, px a frame (the world's shift reversed, averaged).
  double approach_x_ = 0;
  double approach_y_ = 0;
  bool in_contact_ = false;
  std::array<Sample, ContactParams::kMaxWindow> samples_{};
  size_t next_ = 0;
  int count_ = 0;
  int64_t quiet_until_us_ = 0;
};

}  // namespace fs::firmware
