// `fingersight calibrate`: the wearer's aim offset (seed 004's pointing calibration, adapted;
// design §6). The wearer points the ring's finger at a colour target straight ahead; where the
// target shows up relative to the image centre is how this wearer's pointing differs from the
// camera's axis. Over the frames in which the target is found, the offset (target centroid -
// image centre) is averaged with an interquartile mean per axis (the mean of the middle half:
// a frame where the target is half hidden or a reflection passes the colour test cannot pull
// it, and it keeps sub-pixel precision), converted to pixels at 640x480 (the unit of the
// guidance keys; the runtime scales them by width / 640 on both axes), zeroed when shorter than
// a deadband (the wearer points well enough), and clamped to a maximum length with its
// direction kept (a bad session must not send the wearer far off). The result is the
// guidance.aim_dx / aim_dy of reach mode, written into the wearer's profile.
//
// Seed 004 applies its minimum and maximum to each frame's offset before averaging; here they
// apply to the averaged offset (design §6), and the robust mean does the outlier rejection.
//
// Everything runs on the caller's thread; nothing here is on the hot path.
#pragma once

#include <atomic>
#include <cstdio>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/frame_source.h"
#include "fs/firmware/config.h"
#include "fs/vision/colour_learn.h"

namespace fs::calibrate {

struct CalibrateOptions {
  std::string video;    // the clip RunCalibrate(options, out, result) reads
  int deadband_px = 8;  // offsets shorter than this become 0 (px at 640x480)
  int max_px = 120;     // longer offsets are shortened to this, direction kept
  int min_frames = 15;  // frames with the target needed for a result
  // The target must hold still: an offset whose interquartile range (the larger axis, px at
  // 640x480) is above this is refused, not averaged (a target rolling away gives a mean of
  // nowhere in particular). The hand's tremor spreads it by a few pixels.
  int max_spread_px = 16;
  std::string profile_out;  // wearer profile (TOML) to write or update; empty: not written
  int frames = 0;  // frames to read: 0 reads to the end of the source (a clip); a live camera
                   // needs a count (90 is 3 s at 30 fps)
  // The runtime's configuration, built by firmware::LoadConfig (target.* colour ranges, ...).
  firmware::Config config;
};

struct CalibrateResult {
  int frames = 0;  // frames read
  int used = 0;    // of those, frames where the target was found
  int width = 0;   // frame size of the source
  int height = 0;
  double dx = 0;  // raw offset: interquartile mean of target - centre, px at 640x480
  double dy = 0;
  double spread_px = 0;  // interquartile range of the offsets, the larger axis, px at 640x480
  int aim_dx = 0;        // what goes into the profile, after the deadband and the clamp
  int aim_dy = 0;
  bool zeroed = false;   // |(dx, dy)| < deadband_px
  bool clamped = false;  // |(dx, dy)| > max_px
};

// Calibrates from options.video (the bench: a recorded calibration gesture), prints a summary
// to `out` (nullptr: quiet) and writes the profile when options.profile_out is set.
// Errors, one line naming the thing and the fix: bad options or --set, a video that cannot be
// opened or decoded, the target found in fewer than min_frames frames, a target that moved (its
// spread above max_spread_px, the figure in the message; nothing is written), a profile that
// cannot be parsed or written.
Status RunCalibrate(const CalibrateOptions& options, std::FILE* out, CalibrateResult& result);

// The same on any frame source (a live camera; options.video is ignored). Reads options.frames
// frames, or to the end of the source when 0; `stop` (a signal's flag), when set, ends the
// reading early and the frames so far are used. A timeout or a read error is an error.
Status RunCalibrate(const CalibrateOptions& options, drivers::FrameSource& source, std::FILE* out,
                    CalibrateResult& result, const std::atomic<bool>* stop = nullptr);

// The arithmetic (interquartile mean and range, deadband, clamp) and the profile writer are
// firmware/aim.h's, shared with the setup page.

// `fingersight calibrate --colour`: the target's colour (vision/colour_learn.h). The person
// fitting the ring holds the wearer's food where the ring looks (the image centre, or --at on a
// recorded clip); on each frame read the colour there is learnt, and the median of each bound
// over the frames that gave one is written into the wearer profile's [target] table (y_min ..
// v_max), so the runtime looks for this food's colour instead of the default broad red.
struct ColourOptions {
  std::string video;  // the clip RunColourCalibrate(options, out, result) reads
  int frames = 0;     // frames to read (0: to the end of a clip; a camera needs a count)
  int frame = -1;     // a clip: learn on this frame only (-1: on every frame read)
  int at_x = -1;      // where the target is, frame pixels (-1: the image centre)
  int at_y = -1;
  std::string profile_out;  // wearer profile to write or update; empty: not written
  vision::ColourLearnParams learn;
  firmware::Config config;  // target.min_area and max_area bound the region
};

struct ColourResult {
  int frames = 0;  // read
  int used = 0;    // frames the colour was learnt on
  int width = 0;
  int height = 0;
  vision::LearntColour colour;  // the median bounds; area and elsewhere are the medians too
  vision::ColourLearnError last_refusal = vision::ColourLearnError::kNone;
};

// Errors, one line naming the thing and the fix: bad options, a clip that cannot be read, no
// frame the colour could be learnt on (with the reason of the last refusal), a profile that
// cannot be written.
Status RunColourCalibrate(const ColourOptions& options, std::FILE* out, ColourResult& result);
Status RunColourCalibrate(const ColourOptions& options, drivers::FrameSource& source,
                          std::FILE* out, ColourResult& result,
                          const std::atomic<bool>* stop = nullptr);

}  // namespace fs::calibrate
