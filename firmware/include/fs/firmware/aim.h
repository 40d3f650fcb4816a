// The aim calibration's arithmetic (design §6; seed 004's pointing calibration, adapted), shared
// by `fingersight calibrate` (a recorded gesture or the camera, tools/calibrate) and the setup
// page (the running loop's published frames, web.h). The wearer points the ring's finger at a
// colour target straight ahead; where the target shows up relative to the image centre is how
// this wearer's pointing differs from the camera's axis. Over the frames in which the target is
// found, the offset (target centroid - image centre) is averaged with an interquartile mean per
// axis (the middle half: a half-hidden target or a reflection cannot pull it, and it keeps
// sub-pixel precision), converted to pixels at 640x480 (the unit of the guidance keys), zeroed
// when shorter than a deadband and clamped to a maximum length with its direction kept (a bad
// session must not send the wearer far off). Nothing here is on the hot path.
#pragma once

#include <string>
#include <vector>

#include "fs/base/status.h"

namespace fs::firmware {

struct AimParams {
  int deadband_px = 8;  // offsets shorter than this become 0 (px at 640x480)
  int max_px = 120;     // longer offsets are shortened to this, direction kept
  int min_frames = 15;  // frames with the target needed for a result
  // An offset whose interquartile range (the larger axis, px at 640x480) is above this is
  // refused, not averaged: a target rolling away gives a mean of nowhere in particular. The
  // hand's tremor spreads it by a few pixels.
  int max_spread_px = 16;
};

struct AimMeasure {
  int used = 0;          // offsets averaged
  double dx = 0;         // interquartile mean of target - centre, px at 640x480
  double dy = 0;
  double spread_px = 0;  // interquartile range, the larger axis, px at 640x480
  int aim_dx = 0;        // the profile's values, after the deadband and the clamp
  int aim_dy = 0;
  bool zeroed = false;   // |(dx, dy)| < deadband_px
  bool clamped = false;  // |(dx, dy)| > max_px
  bool too_few = false;  // used < min_frames: no result
  bool moved = false;    // spread_px > max_spread_px: no result
  bool ok() const { return !too_few && !moved; }
};

// From the per-frame offsets of the target from the image centre (xs, ys: source pixels of a
// source `width` wide; the aim point is (width / 2, height / 2) in whole pixels). Fills every
// figure it can; too_few or moved say why there is no result (the caller words the fix).
AimMeasure MeasureAim(const std::vector<double>& xs, const std::vector<double>& ys, int width,
                      const AimParams& params);

// The mean of the middle half of `values` (after sorting, the first and last quarter dropped,
// rounded down; all of them when fewer than 4). 0 for none.
double InterquartileMean(std::vector<double> values);
// The third quartile minus the first (the elements at size / 4 and size * 3 / 4 once sorted);
// 0 for fewer than 4 values.
double InterquartileRange(std::vector<double> values);
// Applies the deadband and the clamp to m.dx / dy and fills aim_dx, aim_dy, zeroed, clamped.
void FinishAim(int deadband_px, int max_px, AimMeasure& m);

// Writes [guidance] aim_dx and aim_dy into the TOML profile at `path` (UpdateWearerProfile:
// every other key and the leading comments kept, durably), with a comment line saying where
// they came from (`note`, may be empty). Errors name the file and the fix.
Status WriteAimProfile(const std::string& path, int aim_dx, int aim_dy,
                       const std::string& note = {});

}  // namespace fs::firmware
