// Ground truth for bench clips against the ring's answers: how far the reported tip and target
// were from where they really were, and the contact verdicts against the labelled events. The
// rows and their CSV (TruthRow, ReadTruth) are in truth_file.h. Bench-side only (allocates);
// called after a run, never from the loop.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fs/bench/truth_file.h"
#include "fs/firmware/contact.h"
#include "fs/firmware/pipeline.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/ring_geometry.h"

namespace fs::bench {

using firmware::FrameRecord;
using firmware::Motion;

// Tip error against ground truth.
struct TipAccuracy {
  int frames = 0;    // frames compared (after the mean window filled, with a true tip)
  int detected = 0;  // of those, frames reporting a tip (seen or held)
  int wrong = 0;     // reported tips farther than kWrongTipPx from the truth
  double mean_px = 0;
  double median_px = 0;
  double std_px = 0;
  // The spread a mean and std hide on a two-humped error (the sweep's box plot): 10th, 25th,
  // 75th and 90th percentiles.
  double p10_px = 0;
  double q1_px = 0;
  double q3_px = 0;
  double p90_px = 0;
  static constexpr double kWrongTipPx = 50;
};

// Per-frame tip error in pixels, one entry per record: the distance from the reported tip (seen
// or held) to the true tip on frames from `warmup` on where both exist, else -1.
std::vector<double> TipErrors(const std::vector<FrameRecord>& records,
                              const std::vector<TruthRow>& truth, int warmup);

// Compares records with truth frame by frame, skipping the first `warmup` frames. The errors are
// exactly TipErrors()' non-negative entries.
TipAccuracy CompareTips(const std::vector<FrameRecord>& records, const std::vector<TruthRow>& truth,
                        int warmup);

// Target centroid against ground truth, over every frame (the colour test needs no warm-up).
struct TargetAccuracy {
  int frames = 0;      // frames whose truth shows a target (target_area > 0)
  int detected = 0;    // of those, frames where the ring found one
  int false_seen = 0;  // frames where the ring found a target the truth does not show
  double mean_px = 0;  // centroid distance over the frames where both have one
  double median_px = 0;
};
TargetAccuracy CompareTargets(const std::vector<FrameRecord>& records,
                              const std::vector<TruthRow>& truth);

// The contact verdicts against the labelled events. Each run of consecutive truth rows with the
// same `event` (anything but "none" or empty) is one event, starting at its first frame. Its
// verdict is the first record with a motion in [start, start + window_frames]; none there
// counts in the "none" column. Verdicts that fall in no event's window are `unmatched`.
struct MotionConfusion {
  static constexpr int kWindowFrames = 15;  // 0.5 s at 30 fps: the corrective cue is still useful
  // Columns: the ring's verdict.
  // "unsure" is a verdict that is never correct: the ring said it did not know.
  static constexpr std::array<Motion, 5> kVerdicts = {
      Motion::kMiss, Motion::kBump, Motion::kRollLeft, Motion::kRollRight, Motion::kUnsure};
  static constexpr size_t kNoneColumn = kVerdicts.size();
  struct Row {
    std::string event;                               // truth label ("miss", "bump", ...)
    std::array<int, kVerdicts.size() + 1> counts{};  // per verdict column, then "none"
  };
  int window_frames = kWindowFrames;
  std::vector<Row> rows;  // miss, bump, roll_left, roll_right, then any other label in the truth
  int events = 0;
  int correct = 0;  // verdicts named like their event (MotionName == event label)
  int unsure = 0;   // events whose verdict was "unsure" (no sequence played)
  int unmatched = 0;
  // Sequences the wearer felt that were wrong: a verdict of another class in an event's window,
  // or a verdict (not "unsure") outside every window.
  int wrong_sequences = 0;
  double accuracy() const { return events > 0 ? static_cast<double>(correct) / events : 0.0; }
};
MotionConfusion CompareMotions(const std::vector<FrameRecord>& records,
                               const std::vector<TruthRow>& truth,
                               int window_frames = MotionConfusion::kWindowFrames);

// The metric that matters to the wearer: did each direction cue send the hand the right way?
// A cue is judged on its frame against the true error e = true target - true tip (reach mode:
// true target - aim point). It is wrong when its direction (mounting undone, in the image)
// has no positive component of e, when the other axis of e is `hysteresis` times larger (the
// policy itself would have switched axis on the true tip), or when the truth has no tip or no
// target on that frame (a cue from a guess). Clips whose truth labels no target anywhere (the
// ADA frames) cannot judge cues: `judged` is 0 and the rate is undefined.
struct CueJudge {
  firmware::Mounting mounting;
  double hysteresis = 1.3;
  bool reach = false;  // e from the aim point, not the tip
  double aim_x = 0;    // reach mode: the aim point in image pixels
  double aim_y = 0;
};
// The judge for a run with these guidance parameters on a width x height clip.
CueJudge CueJudgeFor(const firmware::GuidanceParams& guidance, int width, int height);

struct CueAccuracy {
  int cues = 0;      // direction cues the ring started
  int judged = 0;    // of those, on clips whose truth labels targets
  int wrong = 0;     // of the judged
  int no_truth = 0;  // of the wrong: no true tip or no true target on the cue's frame
  bool has_rate() const { return judged > 0; }
  double wrong_rate() const { return judged > 0 ? static_cast<double>(wrong) / judged : 0.0; }
};
CueAccuracy CompareCues(const std::vector<FrameRecord>& records, const std::vector<TruthRow>& truth,
                        const CueJudge& judge);

// Everything --truth adds to the summary, the report and the CSV.
struct TruthComparison {
  TipAccuracy tip;
  TargetAccuracy target;
  MotionConfusion motion;
  CueAccuracy cues;
  std::vector<double> err_px;  // TipErrors(), one per record
};
TruthComparison CompareWithTruth(const std::vector<FrameRecord>& records,
                                 const std::vector<TruthRow>& truth, int warmup,
                                 const CueJudge& judge = {});

}  // namespace fs::bench
