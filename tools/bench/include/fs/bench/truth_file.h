// The ground-truth CSV of generated clips: one row per frame with where the tool tip and the
// target really were, the contact phase and event, and the background motion. tools/clipgen
// writes it (FormatTruthRow), the bench, the sweep and the tests read it (ReadTruth). Depends on
// fs/base only, so the generator writes it without the runtime. Allocates; any thread.
//
//   frame,tip_x,tip_y,target_x,target_y,target_area,phase,event,motion_px
//
// Pixel coordinates have x right, y down, origin at the centre of the top-left pixel.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fs/base/status.h"

namespace fs::bench {

// One frame. The defaults are what a reader leaves for a column the file does not have.
struct TruthRow {
  int frame = 0;
  double tip_x = -1;  // the tool-mask pixel farthest from the hand corner (before any blur)
  double tip_y = -1;
  double target_x = -1;  // centroid of the visible target pixels; -1 when none are visible
  double target_y = -1;
  double target_area = 0;  // visible target pixels (the tool and finger hide what they cover)
  std::string phase;       // approach | contact | after in contact and demo clips, else "none"
  std::string event;       // miss | bump | roll_left | roll_right on contact frames, else "none"
  // Background displacement at the image centre since the previous frame (the generator writes
  // 0 on frame 0); -1 when not given.
  double motion_px = -1;
};

// The header line the generator writes (without the newline).
inline constexpr std::string_view kTruthCsvHeader =
    "frame,tip_x,tip_y,target_x,target_y,target_area,phase,event,motion_px";

// The CSV line for a row, in kTruthCsvHeader's columns, without the newline: coordinates with
// one decimal, the area as a whole number of pixels, motion with two decimals.
std::string FormatTruthRow(const TruthRow& row);

// Reads a CSV whose header names at least frame, tip_x and tip_y (extra columns are fine).
// Errors are "FILE:LINE: what (fix)": kNotFound when the file cannot be opened,
// kInvalidArgument for a malformed header or row.
Status ReadTruth(const std::string& path, std::vector<TruthRow>& out);

// The same for CSV text already in memory; `origin` stands for the file name in errors.
Status ReadTruthText(const std::string& text, const std::string& origin,
                     std::vector<TruthRow>& out);

// The truth must be the clip's: rows up to its last frame and none past it (`clip_frames` <= 0,
// unknown, is not checked). The error names `path`, both counts and the fix.
Status CheckTruthCoversClip(const std::string& path, const std::vector<TruthRow>& truth,
                            int64_t clip_frames);

// Truth labelled on a file_width x file_height clip, for its frames scaled on input to width x
// height: coordinates scaled about pixel centres (the origin is the top-left pixel's centre),
// areas by the ratio of the areas; -1 (none) stays -1.
void ScaleTruth(std::vector<TruthRow>& rows, int file_width, int file_height, int width,
                int height);

}  // namespace fs::bench
