// Colour target: threshold in YUV straight from the camera, centroid from first moments
// (design §2 step 7; seed 001 eq. 2, seed 003's moment centroid).
//
// The paper's centroid is over every pixel of the target colour. Off our own clips that is wrong
// whenever more than one red thing is in view (a napkin, a tomato, a red lid beside the
// strawberry: the centroid lands between them) or when the hand holds something red (it sits in
// the frame for seconds, and the ring would guide the tool to itself). So the colour mask is
// cut into pieces (connected components, 8-connectivity), and:
//   - held red is not a target: while the background moves, a piece whose pixels are mostly in
//     the tool tracker's opened mask (stationary, and on the long-term support map when that is
//     on) moves with the hand, not the world (`held`; the firmware passes it in tool mode only);
//   - pieces within group_px of each other are one target (the tool splits a target it covers);
//   - a group larger than max_area is no target: a bite of food at the tool's distance is a few
//     thousand pixels; a red napkin, a plate or a picture on the table is bigger;
//   - a group that fills less than min_fill of its bounding box is no target: a strawberry, a
//     cherry tomato or a piece of food is a compact blob (a disc fills 0.79 of its box, half a
//     disc too, and one cut in two by the tool's shaft still about 0.6), while the red in a
//     photograph, a pattern or a label is ragged, thin or hollow (a target already followed
//     stays followed when it turns ragged: the tool covers part of it at contact);
//   - a target seen on one of the last kTrackFrames frames is followed: the nearest group within
//     gate_px of where it was, unless a second group is almost as near;
//   - otherwise the largest group is the target only when it is `dominance` times the next: two
//     red things, unless one is a speck beside the other, are ambiguous, and the ring reports no
//     target rather than guess.
//     dominance = 0 is the paper's rule: the centroid of every pixel of the colour, no pieces.
//
// The test runs on the 4:2:0 chroma grid (one sample per 2x2 luma pixels, luma taken at the
// top-left of each 2x2), so it costs a quarter of the frame. Results are in full-frame pixels:
// a chroma sample (i, j) stands for the 2x2 block whose centre is (2i + 0.5, 2j + 0.5), and the
// area is 4 pixels per sample.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <span>

#include "fs/vision/components.h"
#include "fs/vision/image.h"
#include "fs/vision/status.h"

namespace fs::vision {

// Inclusive ranges. The default is a red target (BT.601: red has high V, low-to-mid U) that
// excludes skin, wood and the grey checkerboard.
// The colour test's six bounds alone: what the setup page learns at a tapped point and hands to
// the running loop (firmware/web.h), small enough for a fixed queue.
struct ColourRange {
  uint8_t y_min = 0, y_max = 0, u_min = 0, u_max = 0, v_min = 0, v_max = 0;
  bool valid() const { return y_min <= y_max && u_min <= u_max && v_min <= v_max; }
};

struct TargetParams {
  uint8_t y_min = 25;
  uint8_t y_max = 235;
  uint8_t u_min = 0;
  uint8_t u_max = 128;
  uint8_t v_min = 165;
  uint8_t v_max = 255;
  int min_area = 60;  // full-frame pixels at 640x480 (scaled with the frame): below it, no target
  int acquire_area = 400;  // ... below it, a red group is followed but never acquired
  // Choosing among several red things (above). Pixels are for 640x480, scaled with the width.
  int group_px = 24;     // pieces this close (box gap) are one target, 0..kMaxGroupPx
  int gate_px = 120;     // a tracked target moves at most this far between sightings
  int max_area = 12000;  // full-frame px at 640x480: a bigger red region is not a target; 0 off
  // ... and a bigger one is not taken as a new target: a region of a photograph's red more
  // often than food, which is acquired smaller and followed as it grows. 0: max_area.
  int acquire_max_area = 6000;
  // ... and one whose box comes within this many px of the frame's edge is not taken as a new
  // target either: only part of it is in view, so its size and shape say nothing yet, and more
  // often than food it is the edge of a napkin or a dish beside the plate. A target enters,
  // and is acquired once it is clear of the edge; one followed may leave. 0: off.
  int acquire_margin_px = 8;
  // ... and none is taken away from a followed target unseen for fewer frames than this: it
  // went behind the tool or out of the view's edge and may come back, and a red thing the
  // sweeping view brings in meanwhile is more often the photograph's or the table's than the
  // wearer's food. 0: off; at most kTrackFrames (after that a lost target is forgotten).
  int lost_wait_frames = 15;
  // Area ratios, acquired and followed. 8, not 3 and 2: a cherry beside a strawberry, a tomato
  // a third of the target's size, is as likely what the wearer wants (README, How the target is
  // found).
  double dominance = 8.0;  // area ratio over the next group that makes the largest the target
  double min_fill = 0.5;   // share of its bounding box a target covers at least; 0 off
  double follow_dominance = 8.0;  // a followed target's size over any other red's, else none; 0 off
  bool big_competes = true;  // red over max_area is red a newly acquired target must dominate
  bool exclude_held = true;  // red that stays put while the background moves is held, not a target
  // Held red also kept its outline from held_frames ago: share of its run ends on the old mask's
  // border. Red in the opened mask that did not is unsure (a rival, above). 0 frames: off.
  int held_frames = 24;
  double min_held_outline = 0.5;

  // The six bounds of the colour test from `colour`, everything else kept.
  void SetColour(const ColourRange& colour) {
    y_min = colour.y_min;
    y_max = colour.y_max;
    u_min = colour.u_min;
    u_max = colour.u_max;
    v_min = colour.v_min;
    v_max = colour.v_max;
  }

  static constexpr int kMaxGroupPx = 200;
  static constexpr int kTrackFrames = 15;  // 0.5 s at 30 fps: longer unseen, acquire afresh
  static constexpr int kMaxPieces = 16;    // the largest pieces considered; the rest are specks
  // The red masks kept for held_frames: one every kSnapEvery frames, the last kSnapshots.
  static constexpr int kSnapEvery = 8;
  static constexpr int kSnapshots = 5;
  static constexpr int kMaxHeldFrames = kSnapEvery * (kSnapshots - 1);
};

struct Moments {
  int64_t m00 = 0;  // chroma samples that pass
  int64_t m10 = 0;  // sum of i (chroma column)
  int64_t m01 = 0;  // sum of j (chroma row)
};

struct TargetEstimate {
  bool found = false;
  double x = -1;  // full-frame pixels
  double y = -1;
  int area = 0;  // full-frame pixels (4 per chroma sample) of the chosen target
  Moments moments;
  bool ambiguous = false;  // several red things of a size and none tracked: no target
  int groups = 0;          // candidate targets (groups of at least min_area, at most max_area)
  int too_big = 0;         // red groups left out as larger than max_area
  int too_big_area = 0;    // full-frame pixels of the largest of them
  int ragged = 0;          // red groups filling less than min_fill of their box (not acquired)
  int at_edge = 0;         // red groups at the frame's edge (not acquired)
  int held_area = 0;       // full-frame pixels of red left out as held by the hand
  int unsure_area = 0;     // ... as stationary, but with an outline that moved (a rival)
};

// Sums of c(x, y) over the four quadrants around a point (seed 001 §2.2.2), in chroma samples:
// q1 upper-right, q2 upper-left, q3 lower-left, q4 lower-right. A sample on the dividing row or
// column belongs to the right / lower side.
struct QuadrantSums {
  int64_t q1 = 0;
  int64_t q2 = 0;
  int64_t q3 = 0;
  int64_t q4 = 0;
  int64_t Total() const { return q1 + q2 + q3 + q4; }
  // Adds one row's samples left and right of the dividing column, above or below the centre.
  void AddRow(bool above, int64_t left, int64_t right) {
    if (above) {
      q2 += left;
      q1 += right;
    } else {
      q3 += left;
      q4 += right;
    }
  }
};

class TargetFinder {
 public:
  static size_t BytesNeeded(int width, int height);
  [[nodiscard]] InitError Init(int width, int height, const TargetParams& params, Arena& arena);

  // `held`: the tool tracker's opened mask (full frame) on a frame whose background moved, in
  // tool mode; nullptr otherwise (then no red is taken for held).
  TargetEstimate Process(const YuvView& frame, const BitImage* held = nullptr);

  // Forgets the tracked target (camera restarted, clip looped).
  void Reset() {
    since_seen_ = TargetParams::kTrackFrames + 1;
    frames_seen_ = 0;
    std::fill(std::begin(snapshot_frame_), std::end(snapshot_frame_), 0);
  }
  // Whether red held with the tool is set aside (TargetParams::exclude_held), changed between
  // frames when the wearer switches what is guided.
  void set_exclude_held(bool on) { params_.exclude_held = on; }
  // The colour test's bounds, changed between frames (a colour learnt on the setup page). The
  // test reads them per pixel, so nothing is rebuilt; the caller checks `colour.valid()`.
  void set_colour(const ColourRange& colour) { params_.SetColour(colour); }

  // Quadrant sums of the last Process() target's pixels around `center` (full-frame pixels).
  QuadrantSums Quadrants(Point center) const;

  // c(x, y) of the last Process() on the chroma grid: 1 where the colour passes, else 0.
  ImageView mask() const { return {mask_.data(), chroma_width_, chroma_height_, chroma_width_}; }
  const TargetParams& params() const { return params_; }

 private:
  TargetParams params_;
  int width_ = 0;
  int height_ = 0;
  int chroma_width_ = 0;
  int chroma_height_ = 0;
  int min_samples_ = 1;
  int acquire_samples_ = 1;
  int64_t acquire_max_samples_ = 0;  // 0: no bound
  int acquire_margin_ = 0;           // chroma samples from the frame's edge; 0: no margin
  struct Group {
    Moments m;             // of its pieces, chroma grid
    Box box;               // of its pieces, chroma grid
    uint16_t members = 0;  // bit k: pieces_[k] belongs to it
    bool ragged = false;   // fills less than min_fill of its box: followed, never acquired
    bool at_edge = false;  // its box within acquire_margin of the frame's edge: not acquired
    double cx() const { return static_cast<double>(m.m10) / static_cast<double>(m.m00); }
    double cy() const { return static_cast<double>(m.m01) / static_cast<double>(m.m00); }
  };
  TargetEstimate PaperCentroid(const Moments& all);
  int Groups(int pieces, Group* groups, TargetEstimate& t) const;
  QuadrantSums MaskQuadrants(int ci, int cj) const;  // over the whole mask (the paper's)
  // `rival`: the largest red (samples) that is no target but may hide one.
  int Choose(const Group* groups, int count, int64_t rival, TargetEstimate& t) const;
  void Remember();  // keeps this frame's mask in the ring every kSnapEvery frames
  // Whether component `root` kept its outline over the last held_frames (min_held_outline).
  bool OutlineKept(int root) const;
  // Share of component `root`'s run ends that lie on `old`'s border.
  double OutlineShare(int root, const BitImage& old) const;
  // Whether the followed group (at its remembered `size`) is follow_dominance times every other.
  bool Dominates(const Group* groups, int count, int followed, double size) const;
  int64_t max_samples_ = 0;  // max_area in chroma samples; 0: no limit

  std::span<uint8_t> mask_;
  BitImage bits_;  // mask_ packed, for the labelling
  BitImage snapshots_[TargetParams::kSnapshots];
  int64_t snapshot_frame_[TargetParams::kSnapshots] = {};  // its frame's index + 1; 0: empty
  int64_t frames_seen_ = 0;
  Components components_;
  Components::Piece pieces_[TargetParams::kMaxPieces];
  uint16_t chosen_ = 0;  // pieces_ of the last target (bit k)
  int piece_count_ = 0;
  int group_gap_ = 0;  // chroma samples
  int64_t gate2_ = 0;  // chroma samples squared
  double last_cx_ = 0, last_cy_ = 0;
  double followed_samples_ = 0;  // the followed target's size, fading slowly (occlusion at contact)
  int since_seen_ = TargetParams::kTrackFrames + 1;
};

}  // namespace fs::vision
