// Learning the target's colour from one frame: the person fitting the ring holds the wearer's
// food where the ring aims, and the target thresholds (TargetParams' y/u/v ranges) become that
// food's colour instead of the default broad "red". Off our own clips, most wrong cues come
// from other red things that pass the broad test (a tomato beside a strawberry, red in a
// photograph) while the true target, darker or more orange, fails it.
//
// The region: on the 4:2:0 chroma grid, the samples 4-connected to the seed whose U and V are
// each within `chroma_tol` of the seed's (the median of the 3x3 around it), grown from the seed
// (a flood fill, so a same-coloured thing elsewhere is not part of it). The range: per channel,
// the `keep` central share of the region's values (histograms, 256 bins), widened by a margin
// (chroma: noise and white balance between meals; luma: shading and exposure, wide on purpose).
//
// Refused, with the reason: a seed whose chroma is near grey (nothing coloured is there), a region
// smaller than min_area (too far or not on the target) or larger than max_area (the colour runs
// into the table or a napkin: the range would take the table too).
//
// Not on the hot path: calibration runs once, on the caller's thread, with a scratch buffer the
// caller sizes with BytesNeeded().
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fs/vision/image.h"
#include "fs/vision/target.h"

namespace fs::vision {

struct ColourLearnParams {
  int chroma_tol = 20;      // U, V distance from the seed's that stays in the region
  double keep = 0.96;       // central share of each channel's values the range spans
  int uv_margin = 0;        // added to each side of the U and V ranges
  int y_margin = 30;        // added to each side of the luma range
  int min_area = 60;        // full-frame px at 640x480 (as TargetParams::min_area)
  int max_area = 12000;     // full-frame px at 640x480 (as TargetParams::max_area)
  int min_saturation = 16;  // |U - 128| + |V - 128| of the seed below this: grey, refused
};

enum class ColourLearnError : uint8_t { kNone, kOutside, kGrey, kTooSmall, kTooBig, kScratch };
const char* Describe(ColourLearnError e);

struct LearntColour {
  ColourLearnError error = ColourLearnError::kNone;
  uint8_t y_min = 0, y_max = 0, u_min = 0, u_max = 0, v_min = 0, v_max = 0;
  uint8_t seed_u = 0, seed_v = 0;
  int area = 0;       // full-frame pixels of the region (4 per chroma sample)
  int elsewhere = 0;  // full-frame pixels outside the region that pass the learnt range
  bool ok() const { return error == ColourLearnError::kNone; }
  // The learnt ranges in `params`, everything else kept.
  void ApplyTo(TargetParams& params) const;
  ColourRange range() const { return {y_min, y_max, u_min, u_max, v_min, v_max}; }
};

// Scratch for LearnColour on a width x height frame.
size_t ColourLearnBytesNeeded(int width, int height);

// `at`: full-frame pixels. `scratch`: at least ColourLearnBytesNeeded(width, height) bytes.
LearntColour LearnColour(const YuvView& frame, Point at, const ColourLearnParams& params,
                         std::span<std::byte> scratch);

}  // namespace fs::vision
