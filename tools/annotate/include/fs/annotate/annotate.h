// The bench's annotated video: the clip the ring saw, with what it made of every frame drawn on
// top, for a person to watch (`fingersight bench --annotate OUT.mp4`, `--annotate-png`).
//
// A second pass after the run, off the hot path: the clip is decoded again (the bench may have
// streamed it) and vision re-run on it for the images the records do not keep (the stationary
// mask, the tool blob, the quadrant sums). What the ring decided (tip, target, contact, cue,
// verdict) is drawn from the run's records, and which tactor is on from its edge log, so the
// picture shows that run, not a re-enactment of it. Allocates freely; one thread.
#pragma once

#include <atomic>
#include <functional>
#include <opencv2/core.hpp>
#include <span>
#include <string>

#include "fs/base/status.h"
#include "fs/bench/bench.h"
#include "fs/drivers/tactors.h"
#include "fs/firmware/config.h"
#include "fs/firmware/pipeline.h"

namespace fs::annotate {

// What the run did. Edge times are clip time (or, after --realtime, time since the run began,
// which is clip time give or take the pacing error).
struct RunLog {
  std::span<const firmware::FrameRecord> records;  // frames past the end (a stopped run): HUD only
  std::span<const drivers::Edge> edges;
};

struct AnnotateOptions {
  std::string video = {};  // the clip the bench replayed
  // The annotated clip, every frame at the clip's fps: .mp4 (H.264 'avc1', else MPEG-4 'mp4v';
  // with neither encoder, an .avi beside it and a note) or .avi (MJPG, always available).
  // Empty: no video.
  std::string out = {};
  std::string png = {};  // one annotated frame as a PNG (lossless); empty: none
  int png_frame = -1;    // which one; -1: InterestingFrame() of the run
  // Sees every frame in order, before and after drawing (tests, previews). May be empty.
  std::function<void(int frame, const cv::Mat& plain, const cv::Mat& annotated)> on_frame = {};
  bench::ProgressBar* progress = nullptr;
  // When set (a signal's flag), ends the pass after the current frame with an error saying so.
  const std::atomic<bool>* stop = nullptr;
};

struct AnnotateResult {
  int frames = 0;
  double fps = 0;
  std::string video;  // the file written (an .avi when no MP4 encoder was found)
  std::string codec;  // "avc1", "mp4v" or "MJPG"
  int png_frame = -1;
  std::string note;  // one line for the person when something was substituted, else empty
  // Frames where the re-run vision's tip differs from the record's (0 unless the run was
  // --realtime, whose hold timing follows the real clock).
  int mismatched_frames = 0;
};

// Errors are one line naming the file and the fix (unreadable clip, unknown extension, missing
// directory, frame out of range, encoder failure).
Status Annotate(const AnnotateOptions& options, const firmware::Config& config, const RunLog& run,
                AnnotateResult* result = nullptr);

// A frame worth a still: the first contact verdict (quadrants, verdict label and the first pulse
// of its sequence), else the first frame with a seen tip, a target and a cue, else the first with
// a tip, else the middle of the clip.
int InterestingFrame(std::span<const firmware::FrameRecord> records);

// Where the overlays go and what colour they are (BGR), for tests and legends. Everything outside
// the HUD rectangles is the picture unless the ring saw something there. The panels sit in the
// bottom corner away from the hand, where the tool is not.
struct Layout {
  cv::Rect top_bar;         // frame number, clip time, tool / target / cue state (every frame)
  cv::Rect legend;          // under the top bar: what each colour and mark means (every frame)
  cv::Rect tactor_panel;    // the four tactors, lit while on; the active cue (every frame)
  cv::Rect quadrant_panel;  // the quadrant sums as shares, laid out as the quadrants (contact)
};
Layout HudLayout(cv::Size frame, Hand hand = Hand::kRight);
// Centre and radius of tactor `line` (0 up, 1 right, 2 down, 3 left) in the tactor panel.
cv::Point TactorCentre(const Layout& layout, int line);
int TactorRadius(const Layout& layout);

inline const cv::Scalar kStationaryTint{255, 80, 0};  // blended at kTintAlpha
inline constexpr double kTintAlpha = 0.35;
inline const cv::Scalar kBlobBelieved{0, 220, 0};
inline const cv::Scalar kBlobRejected{0, 140, 255};
inline const cv::Scalar kTipColour{0, 255, 255};  // filled disc when seen, ring and cross when held
inline const cv::Scalar kTargetColour{255, 0, 255};
inline const cv::Scalar kQuadrantColour{255, 255, 0};
inline const cv::Scalar kCueColour{255, 255, 255};
inline const cv::Scalar kTactorOn{0, 0, 255};
inline const cv::Scalar kMotionColour{0, 255, 255};

}  // namespace fs::annotate
