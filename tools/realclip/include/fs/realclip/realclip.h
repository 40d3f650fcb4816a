// Real footage as a scored clip: a folder of still frames with hand labels of the tool tip,
// played in file-name order and looped into an MJPG AVI, with the bench's truth CSV
// (fs/bench/truth_file.h) from the labels. Made for tests/data/ada-wristcam (17 real wrist-camera
// frames of a feeding robot with a fork held still at the bottom centre), but any folder of
// same-size JPEG or PNG frames with a labels file works.
//
// Labels CSV, one row per frame file (any order), header naming at least these columns:
//
//   file,tip_x,tip_y,in_view
//
// `file` is a bare file name in the frames folder; tip_x, tip_y are pixel coordinates (x right,
// y down, origin at the centre of the top-left pixel); in_view is 1 when the tool is in the
// frame, 0 when not, and then tip_x, tip_y must be -1,-1.
//
// Not real-time, allocates; any thread. Depends on OpenCV (imgcodecs, videoio).
#pragma once

#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/bench/truth_file.h"

namespace fs::realclip {

// One frame's hand label.
struct TipLabel {
  std::string file;  // bare file name in the frames folder
  double tip_x = -1;
  double tip_y = -1;
  bool in_view = false;
};

// Reads a labels CSV. Errors are "FILE:LINE: what (fix)": kNotFound when the file cannot be
// opened, kInvalidArgument for a malformed header or row (a missing column, a number column
// holding text, in_view other than 0 or 1, a tip below 0 while in view or other than -1,-1 while
// out of view, a file named twice or with a folder in it).
Status ReadLabels(const std::string& path, std::vector<TipLabel>& out);

// The same for CSV text already in memory; `origin` stands for the file name in errors.
Status ReadLabelsText(const std::string& text, const std::string& origin,
                      std::vector<TipLabel>& out);

// The frame files of `dir` (*.jpg, *.jpeg, *.png, any case) in file-name order (byte order of
// the names). kNotFound when `dir` is not a readable folder, kInvalidArgument when it holds no
// frame.
Result<std::vector<std::string>> ListFrames(const std::string& dir);

// The labels in the order of `frames` (bare file names): every frame needs exactly one label and
// every label must name one of the frames, else kInvalidArgument naming the file and the fix.
Result<std::vector<TipLabel>> MatchLabels(const std::vector<std::string>& frames,
                                          const std::vector<TipLabel>& labels,
                                          const std::string& labels_path);

// What every row of a real clip's truth says besides the tip.
//
// motion_px is -1 ("not given", truth_file.h) on every row: consecutive frames are different
// scenes (and the loop jumps from the last file back to the first), so the background moves a
// lot between frames but by no measured amount. -1 is what a reader leaves for a column the file
// does not have; a consumer that needs the motion must skip such rows, never read them as still.
inline constexpr double kUnmeasuredMotionPx = -1;

// Frame `frame` of the clip (which shows `label`): tip from the label (-1,-1 when out of view),
// no target (-1,-1,0; targets are not labelled), phase and event "none", motion_px
// kUnmeasuredMotionPx.
bench::TruthRow TruthRowFor(int frame, const TipLabel& label);

struct RealClipSpec {
  std::string frames_dir;   // the folder of frames
  std::string labels_path;  // the labels CSV (often frames_dir/tips.csv)
  int loops = 6;            // the frames are played this many times: frame i shows file i % n
  double fps = 30;
};

// Ok when the numbers are in range (loops 1..10000, fps 1..240), else kInvalidArgument with
// one line naming the field and the range.
Status ValidateSpec(const RealClipSpec& spec);

struct WriteReport {
  int frames = 0;  // frames written: loops x files
  int files = 0;   // distinct frame files
  int width = 0;
  int height = 0;
  int tool_in_view = 0;  // files labelled in view
};

// Reads the labels and every frame, then writes loops x files frames into `video_path`
// (cv::VideoWriter, CAP_OPENCV_MJPEG, quality kMjpegQuality, one stripe) and one truth row per
// frame into `truth_csv_path` (kTruthCsvHeader, FormatTruthRow). Errors, one line naming the
// file and the fix: the spec, the labels or their match with the frames kInvalidArgument; a
// missing folder or labels file kNotFound; a frame that cannot be decoded, or of another size
// than the first, or of an odd width or height (the bench converts to 4:2:0), or a tip outside
// the frame kInvalidArgument; an output that cannot be opened kUnavailable; a write that fails
// part-way kDataLoss.
Result<WriteReport> WriteRealClip(const RealClipSpec& spec, const std::string& video_path,
                                  const std::string& truth_csv_path);

// The frames are already JPEG; the AVI stores each as a second JPEG generation, so at a higher
// quality than the generator's 90 (the tines are 3-5 px wide).
inline constexpr int kMjpegQuality = 95;

}  // namespace fs::realclip
