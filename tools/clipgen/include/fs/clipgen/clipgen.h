// Deterministic synthetic FingerSight clips with per-frame ground truth.
//
// A finger-worn camera looks along the finger at a hand-held tool (spoon, fork) while the hand
// waves over a desk (seed 001 §2.2.1). The tool is drawn in camera coordinates, so it stays
// nearly still in the image; the desk (wood, a printed checkerboard, photos or a plain cloth)
// is a world texture seen through a moving perspective camera, so it sweeps past. Contact clips
// add a red target on the desk that the tool tip approaches and then misses, bumps or rolls off
// (seed 001 §2.2.2). Every frame comes with the true tip, the visible target and the background
// motion, so detectors can be scored without hand labels.
//
// Everything is a pure function of the ClipSpec: the same spec (seed included) gives
// byte-identical frames and truth on the same build, independent of OpenCV's thread count.
// Nothing here is real-time or allocation-free; it is a bench and test tool.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fs/base/ring.h"
#include "fs/base/status.h"
#include "fs/bench/truth_file.h"

namespace fs::clipgen {

enum class ClipType {
  kChecker,           // waving over a printed checkerboard on a wooden desk
  kPhoto,             // waving over a desk tiled with real photos (procedural fallback)
  kPlain,             // waving over a low-texture cloth: the mean-frame detector should fail
  kSlowing,           // checkerboard; waving for 40 % of the clip, then the hand comes to rest
  kStatic,            // checkerboard; the camera never moves
  kContactMiss,       // approach a target, then the tool passes it without contact
  kContactBump,       // approach, then the target is pushed forward along the tool
  kContactRollLeft,   // approach, then the target rolls off to the left of the tip
  kContactRollRight,  // approach, then the target rolls off to the right of the tip
  kDemo,              // waving with a target in view, approach, roll off to the left
};
enum class ToolKind { kSpoon, kThinSpoon, kFork };
enum class Distance { kNear, kFar };  // the paper's two holding postures (7 cm and 10.5 cm)
enum class Light { kNormal, kDim, kBright };
// The wearer's hand is fs::Hand (fs/base/ring.h): the tool enters from its corner.

// Where photo clips look for pictures (Debian's opencv-doc package).
inline constexpr std::string_view kDefaultPhotoDir = "/usr/share/doc/opencv-doc/examples/data";

struct ClipSpec {
  std::string name;
  ClipType type = ClipType::kChecker;
  uint32_t seed = 1;
  int frames = 300;
  double fps = 30;
  int width = 640;  // even, 64..4096 (the bench converts to 4:2:0)
  int height = 480;
  ToolKind tool = ToolKind::kSpoon;
  Distance distance = Distance::kNear;
  Light light = Light::kNormal;
  Hand hand = Hand::kRight;
  bool target = false;      // a red target on the desk; contact and demo clips always have one
  std::string description;  // one line, for listings
  std::string photo_dir = std::string(kDefaultPhotoDir);
};

// Ok when the spec can be rendered, otherwise kInvalidArgument with one line naming the bad
// field and the allowed range.
Status ValidateSpec(const ClipSpec& spec);

// Renders a clip frame by frame. Construction builds the world texture and the tool sprite
// (0.1-0.3 s); each Next() renders one frame (a few ms). Not thread-safe; separate instances
// may run on separate threads. A moved-from generator may only be destroyed or assigned to.
class ClipGenerator {
 public:
  // A spec that fails ValidateSpec() gives a generator whose Next() returns false at once.
  explicit ClipGenerator(const ClipSpec& spec);
  ~ClipGenerator();
  ClipGenerator(ClipGenerator&&) noexcept;
  ClipGenerator& operator=(ClipGenerator&&) noexcept;
  ClipGenerator(const ClipGenerator&) = delete;
  ClipGenerator& operator=(const ClipGenerator&) = delete;

  // Renders the next frame (CV_8UC3, BGR, spec size) and its truth (the row the truth CSV
  // holds; phase, event and motion_px always set). Returns false, leaving both untouched, after
  // the last frame.
  bool Next(cv::Mat& bgr, bench::TruthRow& truth);

  // Masks of the frame last returned by Next() (CV_8U, 255 inside), exact geometry before lens
  // blur and noise. tool_mask: visible tool pixels (the tip is its farthest pixel).
  // attached_mask: everything that moves with the camera (tool and finger). target_mask: the
  // visible target pixels. All zero before the first Next(); empty for an invalid spec.
  const cv::Mat& tool_mask() const;
  const cv::Mat& attached_mask() const;
  const cv::Mat& target_mask() const;

  // True when a photo clip found no readable pictures and drew the procedural desk instead.
  bool photo_fallback() const;
  const ClipSpec& spec() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Tuning and scoring seeds. Every default of the runtime was chosen looking at clips made from
// tuning seeds (1..kScoringSeedOffset - 1: the standard suite's 101-116, the eval's 11-15);
// whole-run tests and the evaluation's reported figures use scoring seeds, which no one tunes
// on: the same clips with kScoringSeedOffset added to the seed.
enum class SeedSet { kTuning, kScoring };
inline constexpr uint32_t kScoringSeedOffset = 5000;

// The named clip set the bench and the tests use, with fixed seeds (tuning: 101-116; scoring:
// the same clips from 5101-5116).
std::vector<ClipSpec> StandardSuite(SeedSet seeds = SeedSet::kTuning);
// The suite clip called `name`; kNotFound for a name the suite does not have.
Result<ClipSpec> FindInSuite(std::string_view name);

struct WriteReport {
  int frames = 0;               // frames written
  bool photo_fallback = false;  // see ClipGenerator::photo_fallback()
};

// Renders the clip into video_path (AVI, MJPG from OpenCV's built-in encoder, quality 90, one
// stripe so the bytes do not depend on the thread count) and truth_csv_path (the truth CSV of
// fs/bench/truth_file.h). Errors name the file and the fix: kInvalidArgument for a spec that
// fails ValidateSpec() ("bad clip spec: ..."), kUnavailable when a file cannot be opened for
// writing, kDataLoss when writing fails part-way (the files are then incomplete).
Result<WriteReport> WriteClip(const ClipSpec& spec, const std::string& video_path,
                              const std::string& truth_csv_path);

// Names as the CLI and the CSV spell them ("contact_roll_left", "thin_spoon", ...).
std::string_view ToString(ClipType type);
std::string_view ToString(ToolKind tool);
std::string_view ToString(Distance distance);
std::string_view ToString(Light light);
std::string_view ToString(Hand hand);
std::optional<ClipType> ParseClipType(std::string_view text);
std::optional<ToolKind> ParseToolKind(std::string_view text);
std::optional<Distance> ParseDistance(std::string_view text);
std::optional<Light> ParseLight(std::string_view text);
std::optional<Hand> ParseHand(std::string_view text);

}  // namespace fs::clipgen
