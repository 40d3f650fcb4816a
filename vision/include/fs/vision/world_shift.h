// How far the world moved in the image near a point between two frames: the contact
// classifier's way to tell the target's own motion on the table from the hand's.
//
// The camera rides on the hand, so a target's image motion is its motion on the table plus the
// hand's. The hand's part is what the background around the target did: a world point at q in
// the older frame is at q + (dx, dy) in the newer one. Measured by block matching (least sum of
// absolute differences) over sample points in a square around the target, leaving out a disc
// on the target itself (it moves on its own) and the pixels `skip` marks (the tool and fingers,
// which ride with the camera). First every fourth sample at every other offset, then all samples
// around the best one, then a parabola through the neighbours for the fraction of a pixel.
//
// Plain world shows no motion, so it is no evidence: without enough texture, or when the best
// match is not clearly better than the best one away from it, the shift is unknown rather than
// zero. A region whose usable samples are mostly skipped (the hand still: everything is
// stationary) is unknown too; the caller knows from the block test whether the hand moved.
// Allocation-free; at most about 0.25 M sample differences at the default sizes.
#pragma once

#include "fs/vision/image.h"

namespace fs::vision {

struct WorldShiftParams {
  int outer_px = 64;     // half side of the square sampled around the centre (px, scaled by caller)
  int max_px = 20;       // largest shift searched, each axis (px)
  int min_samples = 48;  // textured samples needed for an answer
  int min_gradient = 6;  // |dx| + |dy| of a sample's grey level that counts as texture
  // The best match must beat the best one at least 3 px from it by this factor (SAD ratio).
  double max_ambiguity = 0.8;
};

struct WorldShift {
  double dx = 0;
  double dy = 0;
  bool known = false;
  int samples = 0;  // textured samples used
};

// `then` and `now`: the same size. `skip`: pixels not to use (may be nullptr), in `then`'s frame.
// `inner_px`: radius of the disc around `centre` left out.
WorldShift MeasureWorldShift(ImageView then, ImageView now, const BitImage* skip, Point centre,
                             int inner_px, const WorldShiftParams& params);

}  // namespace fs::vision
