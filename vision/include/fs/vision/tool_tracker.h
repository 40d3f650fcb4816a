// The mean-frame tool detector with its reliability gate (design §2 steps 1-6).
//
// One Process() per frame: push the luma into the mean window, mask the stationary pixels, open
// the mask, take the tool blob and its tip, then decide whether to believe it.
//
// The paper takes the largest blob. Two additions (both can be turned off to get the paper's
// method exactly): the tool blob must be anchored at the hand (touch the bottom row or the
// hand-side edge low in the frame: a low-texture patch of desk elsewhere is stationary too, and
// can be larger), and components just beyond the tip are joined across gaps of up to
// merge_gap_px (the opening cuts a neck thinner than k; the bowl beyond it is the real tip).
// Then the gate:
//   - the background must move: at least min_moving_blocks of the block x block tiles must have
//     more than half their pixels changed (seed 000). A plain surface or a still hand fails this,
//     because then everything is "stationary";
//   - the blob must not fill the frame (max_blob_fraction), and must reach min_blob_area;
//   - the tip must lie inside the view: a "tip" on the top row or on the column away from the
//     hand belongs to a low-texture patch of background that runs out of the frame (a wooden
//     desk top looks stationary while it slides), not to a tool whose end the camera sees;
//   - the tip's own outline must stay put over the last frames (min_tip_persist): a plain
//     region that joined the blob has a border that moves with the world;
//   - the tip must agree with the median of the last `history` raw tips within jump_px: a
//     momentary jump is rejected (the paper's "clustering over recent tips"), a real change of
//     grip is accepted once it persists for half the history.
// A believed tip is reported only once the history has seen it in that place confirm_frames times.
// When the frame is not believed, the last accepted tip is reported as held for hold_ms: the tool
// does not move relative to the camera, so it is still where it was. After that, no tool. With
// the walk along the tines on, the tip reported on a believed frame, and then held, is the
// farthest one of the history ahead along the tool (HeldTipFor): a fork's walk finds its tines
// on some frames and stops at its head on others. raw_tip stays this frame's own.
// Every reported tip carries a confidence (0..1): a seen tip its outline's edge support (1 with
// the gate off), a held one that of the tip it holds, falling linearly to 0 over hold_ms. Below
// min_confidence the ring reports no tool: a stale guess is not a tip.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fs/vision/components.h"
#include "fs/vision/edges.h"
#include "fs/vision/exposure.h"
#include "fs/vision/image.h"
#include "fs/vision/mean_window.h"
#include "fs/vision/morphology.h"
#include "fs/vision/status.h"
#include "fs/vision/support_map.h"

namespace fs::vision {

struct ToolParams {
  int n = 10;  // frames in the mean window, 1..MeanWindow::kMaxN
  int h = 13;  // stationary threshold on |I - M|, 0..255
  int k = 11;  // opening square, odd, 1..Morphology::kMaxK
  Hand hand = Hand::kRight;
  Entry entry = Entry::kCorner;  // where the tool enters: the hand's corner or the bottom centre
  // Pixel quantities below are for 640x480 and scale with the frame width.
  int block = 40;                   // motion-test tile size, kMinBlock..kMaxBlock
  double min_moving_blocks = 0.30;  // fraction of tiles that must move, 0..1
  double max_blob_fraction = 0.40;  // blob area / frame area above which it is not a tool, 0..1
  int min_blob_area = 400;          // pixels (scaled with the frame area)
  int jump_px = 60;                 // tip distance from the recent median counted as a jump
  int history = 5;                  // raw tips in the median, 1..kMaxHistory
  int hold_ms = 2000;               // how long a held tip stays valid, >= 0
  // A seen tip is reported (and becomes the one held) only when at least this many of the last
  // `history` believable raw tips, its own among them, lie within jump_px of it: a plain region
  // that passes every test on a frame or two is not a tip (without this it was held for
  // hold_ms). Agreement, not a run of frames: on a slow hand the believable frames are sparse
  // (a run of 3 halved the right cues on scenegen's diagnostic seeds). 1: off. 1..kMaxHistory.
  int confirm_frames = 3;
  // While a tip is held, a new one more than jump_px away that is less sure of itself than the
  // held one (faded) is refused as a jump. false: any believed tip replaces the held one.
  // Off by default: no change on the tuning seeds, a little worse on scenegen's contact clips;
  // it keeps the ADA fork's tines over the gripper's top (the steel-tool settings).
  bool keep_surer = false;
  bool hold_still = false;  // a frame with a still background does not age the held tip
  bool anchored = true;             // tool blob must touch the hand side (false: the largest)
  int merge_gap_px = 24;  // join components beyond the tip across this gap, 0 (off)..kMaxMergeGapPx
  int merge_min_area = 60;  // smallest component worth joining (px)
  // Thin parts (fork tines, a thin neck) that the k opening erases: pixels stationary on each
  // of the last persist_frames frames, opened with a thin_k square, are added to the opened
  // mask. Persistence is what keeps background specks out. thin_k = 0: off (the paper's mask).
  int thin_k = 3;
  int persist_frames = 4;  // 1..kMaxPersist
  // Tines the wobble of the grip keeps out of the thin parts (a 1-2 px wobble of a 3-4 px tine
  // leaves a core of a pixel or two, which the thin_k opening erases). From the tip, the tracker
  // walks ahead along the tool's axis, one cross-section a pixel, while the cross-section holds at
  // least two thin runs of pixels that stayed within tine_h of the mean on each of the last
  // persist_frames frames, in line with the runs before (a fork's tines over a moving world); a
  // plain region is all still across and ends the walk, and so does a lone run (a speck, the
  // rim of a plain patch). A cross-section with too few thin runs at tine_h is read again at
  // tine_h / 2: over a dark world of little contrast the gaps between soft tines stay within
  // tine_h as well, and the tines are then the deepest valleys of the deviation; each run there
  // needs a core within tine_h / 3 (stop 37). The tip moves to the walked run end farthest from
  // the hand if that is at least 8 px farther out. At most tine_px (0: off, ..kMaxTinePx).
  // Chosen on scenegen's photo seeds 39-54 and clipgen's tuning seeds (docs/eval/scoring.md,
  // "Stop 33"); the second reading on photo fork 55-74 and clipgen's 11-30 ("Stop 37").
  int tine_px = 50;
  int tine_h = 26;  // 0..255, looser than h: a tine's core mixes with the world behind it
  // Persistent edges (edges.h): pixels that are an edge (a step of edge_step), give or take a
  // pixel, on each of the last edge_frames frames are added to the opened mask. A steel tool
  // mirrors each new scene and fails |I - M| <= h, but its outline stays put. false: off.
  // Off by default: on the scoring seeds it lifts scenegen's wrong tips from 2-13 % to 15-20 %
  // (textured photos keep edges still for a few frames); on the real ADA fork it is what finds
  // the tines (docs/eval/scoring.md, "A steel tool on a gripper").
  bool edge_persist = false;
  int edge_frames = 4;  // 1..kMaxPersist
  // More persistent-edge pixels than this share of the frame: the background hardly moved (a
  // slow drift over texture keeps its edges too), so none of them count that frame. 0..1.
  double edge_max_fraction = 0.05;
  // The long-term support map (support_map.h): only cells the tool has covered on most of the
  // last ~2 s of moving frames can hold the blob. false: the mean-frame mask alone.
  bool support = true;
  // "I don't know": the blob's outline must be an edge of the frame on at least this share of
  // its run ends (Components::EdgeSupportOf); below it the frame is not believed. 0: off.
  // 0.5 from clipgen's tuning seeds (tools/eval): 0.3 left photo wrong tips at 11 %, 0.7
  // halved the frames with a tip and missed contact events.
  double min_edge_support = 0.5;
  int edge_step = 12;  // luma step that counts as an edge, 1..255
  // Or the tip's own outline: of the run ends within tip_radius_px of the tip (the blob and
  // the parts joined across gaps), at least this share on an edge or a persistent edge. A
  // steel fork on a dark gripper: the gripper is plain, the tines are outline. 0: off (the
  // default; 0.75 with edge_persist for a steel tool).
  double min_tip_support = 0;
  int tip_radius_px = 32;  // 1..kMaxTipRadiusPx
  // And the tip must be where the tool's outline stays put: of those run ends near the tip, at
  // least this share an edge (give or take 2 px) on each of the last edge_frames frames of the
  // window (n of them if n is fewer). The held tool's silhouette is the same edge frame after
  // frame; the border of a plain cloth or plate that joined the blob while the hand drifted moves
  // with the world. Read from the frames the mean window keeps, at the tip only (no full-frame
  // pass). 0: off. 0.15 from clipgen's tuning seeds and scenegen's photo seeds 23-38
  // (docs/eval/scoring.md, "Stop 31"): 0.15 to 0.3 leave no wrong tip on scenegen's spoon, fork and
  // dark clips of seeds 23-30, but 0.2 and up lose the tuning suite's roll_right event (a tool's
  // outline is an edge only where the world behind it contrasts, so a frame's refresh of the held
  // tip is missed before the contact).
  double min_tip_persist = 0.15;
  // A tip below it is no tip, 0 (hold for hold_ms)..1. 0.15 keeps a held tip through the hand's
  // stop at contact on the tuning clips (0.3 lost it a frame before the event).
  double min_confidence = 0.15;
  // Divide out the camera's exposure changes before the mean window (exposure.h). false: the
  // frames as they come (the paper's).
  bool exposure = true;

  // The limits the kernels are built for. The config's key table takes its ranges for these
  // fields from here; the other fields' ranges are the key table's alone.
  static constexpr int kMaxHistory = 15;
  static constexpr int kMinBlock = 8;  // tiles are whole multiples of 8 px
  static constexpr int kMaxBlock = 320;
  static constexpr int kMaxMergeGapPx = 200;
  static constexpr int kMaxPersist = 8;
  static constexpr int kMaxTipRadiusPx = 200;
  static constexpr int kMaxTinePx = 200;
};

// The ToolParams field CheckToolParams found outside what the kernels can run with.
enum class ToolField : uint8_t {
  kNone,
  kN,
  kH,
  kK,
  kBlock,
  kMinMovingBlocks,
  kMaxBlobFraction,
  kMinBlobArea,
  kJumpPx,
  kHistory,
  kHoldMs,
  kMergeGapPx,
  kMergeMinArea,
  kThinK,
  kPersistFrames,
  kMinEdgeSupport,
  kEdgeStep,
  kMinConfidence,
  kMinTipSupport,
  kTipRadiusPx,
  kEdgeFrames,
  kEdgeMaxFraction,
  kConfirmFrames,
  kMinTipPersist,
  kTinePx,
  kTineH,
};

// The field's name as in ToolParams ("n", "merge_gap_px"); "" for kNone.
const char* FieldName(ToolField field);

enum class ToolState : uint8_t {
  kNone,      // no tool to report
  kTracking,  // the tip was seen this frame
  kHeld,      // this frame was not reliable; the tip is the last reliable one
};

// Why the current frame was (not) believed. kOk goes with kTracking.
enum class ToolReason : uint8_t {
  kOk,
  kWarmingUp,        // fewer than n frames in the window
  kStillBackground,  // too few moving tiles: plain surface, or the hand is still
  kBlobFillsFrame,
  kNoBlob,  // nothing big enough survived the opening
  kTipJump,
  kTipOnBorder,  // the "tip" is on the far edge of the view: a background region running out
  kWeakOutline,  // the blob's outline is mostly not an edge of the frame: a plain region
  kLooseTip,     // the outline near the tip moved over the last frames: the world's, not the tool's
  kUnconfirmed,  // believable, but not yet seen in the same place on confirm_frames frames
};

const char* Describe(ToolReason reason);

struct ToolEstimate {
  ToolState state = ToolState::kNone;
  ToolReason reason = ToolReason::kWarmingUp;
  Point tip;      // reported tip (seen or held); {-1, -1} with kNone
  Point raw_tip;  // this frame's farthest blob pixel, believed or not; {-1, -1} without a blob
  Blob blob;      // this frame's tool blob (largest anchored, or largest)
  int largest_area = 0;  // the largest blob of all, for the fills-the-frame test
  int moving_blocks = 0;
  int total_blocks = 0;
  float edge_support = 0;  // the blob's share of run ends on an edge of the frame (0..1)
  float tip_support = 0;   // the same near the tip (0..1)
  float tip_persist = 0;   // the tip's run ends on an edge on each of the last frames (0..1)
  float confidence = 0;    // of the reported tip (0 without one); see the top of this file

  bool has_tool() const { return state != ToolState::kNone; }
};

// Whether the frame's stationary mask tells the tool from the world: not during warm-up (no
// mask yet), not on a still frame (everything is "stationary" then).
inline bool BackgroundMoved(const ToolEstimate& e) {
  return e.reason != ToolReason::kWarmingUp && e.reason != ToolReason::kStillBackground;
}

// Checks every range documented on ToolParams; returns kNone when all are valid, else the first
// bad field. Vision names fields, not config keys: the caller knows which key set it.
ToolField CheckToolParams(const ToolParams& params);

class ToolTracker {
 public:
  static size_t BytesNeeded(int width, int height, const ToolParams& params);
  // Fails on a bad size, a bad parameter (CheckToolParams) or a short arena.
  [[nodiscard]] InitError Init(int width, int height, const ToolParams& params, Arena& arena);

  // `luma` is the configured size; `t_us` is the frame time (monotonic, any origin).
  ToolEstimate Process(ImageView luma, int64_t t_us);

  // Forgets the window, the history and the held tip (camera restarted, clip looped).
  void Reset();

  // The stages of Process(), in the order it enters them, for a profiler: the probe, when set,
  // is called as each stage begins and with kDone as Process() returns (tools/perf puts an
  // instruction-counting marker in it). The default, nullptr, costs a test and a branch a stage.
  enum class Stage : uint8_t {
    kExposure,     // ExposureCompensator::Apply
    kMeanMask,     // the mean window and stationary mask
    kOpening,      // the opening
    kThinParts,    // the persistent mask and its thin opening
    kBlockMotion,  // the moving-tile count
    kEdges,        // the persistent edges (edge_persist)
    kSupport,      // the support map's update and mask
    kComponents,   // labelling, the anchored blob, the tip across gaps
    kTines,        // the walk out along the tines (AlongTines)
    kOutline,      // the blob's and the tip's edge support (the outline gate)
    kTipOutline,   // the tip's outline over the last frames (the loose-tip gate)
    kDecision,     // the history, the held tip, the confidence
    kDone,
  };
  using StageProbe = void (*)(Stage);
  void set_stage_probe(StageProbe probe) { probe_ = probe; }

  // Intermediate images of the last Process(), for drawing and tests.
  const BitImage& stationary() const { return stationary_; }
  const BitImage& opened() const { return opened_; }
  // What the hand holds, for the target's held-red test (target.h), given the last Process()'s
  // estimate: the opened mask when the background moved past it, else nullptr.
  const BitImage* Held(const ToolEstimate& e) const {
    return BackgroundMoved(e) ? &opened_ : nullptr;
  }
  const BitImage& persistent_edges() const { return edge_persistent_; }
  // The luma pushed `age` frames ago (0: this one), as the mean window keeps it; age < frames().
  ImageView Frame(int age) const { return window_.Frame(age); }
  int frames() const { return window_.count(); }
  const Components& components() const { return components_; }
  const ToolParams& params() const { return params_; }
  const SupportMap& support() const { return support_; }
  const ExposureCompensator& exposure() const { return exposure_; }
  ToolOrigin origin() const { return {params_.hand, params_.entry}; }

 private:
  bool IsJump(Point raw) const;
  // |a - b| <= jump_px (scaled): the same place, as the jump, confirmation and keep_surer see it.
  bool WithinJump(Point a, Point b) const;
  // opened_ |= thin opening of the pixels stationary on all of the last persist_frames frames.
  void AddThinParts();
  // opened_ |= the pixels near an edge on each of the last edge_frames frames, all of them
  // frames whose background moved.
  void AddPersistentEdges(ImageView luma, bool moving);
  bool OnFarBorder(Point tip) const;
  // The tip moved out along the tines the mask lost (ToolParams::tine_px), or `tip` as it is.
  Point AlongTines(Point tip) const;
  // The tip to report for the believed `raw`, and to hold after it: the history's tip that
  // reaches farthest from the hand among those the walk moved out along tines, 10..tine_px out
  // from `raw` ahead along the tool and agreed with by another history tip, or `raw`.
  Point HeldTipFor(Point raw) const;
  // The largest n * |I - M| of pixel (x, y) over the last persist_frames frames, against the
  // window's mean M; limit + 1 as soon as it passes `limit` (the walk needs no more).
  int TineDeviation(int x, int y, int limit) const;
  // Sets e.edge_support; false when the blob's outline is too little an edge of the frame.
  bool HasOutline(ImageView luma, ToolEstimate& e) const;
  // Sets e.tip_persist; false when too little of the tip's outline stayed put (min_tip_persist).
  bool TipOutlineStill(ToolEstimate& e) const;
  void Remember(Point raw, bool walked);
  // At least confirm_frames history entries (this frame's among them) agree with `raw`.
  bool Confirmed(Point raw) const;
  // The held tip's confidence at t_us, faded over hold_ms; 0 without one or past hold_ms.
  float HeldConfidence(int64_t t_us) const;
  void Enter(Stage stage) const {
    if (probe_ != nullptr) probe_(stage);
  }
  // check() as stage `stage` of the probe; the decision's stage follows it.
  template <class Check>
  bool Gate(Stage stage, Check&& check) const {
    Enter(stage);
    const bool pass = check();
    Enter(Stage::kDecision);
    return pass;
  }

  ToolParams params_;
  int width_ = 0;
  int height_ = 0;
  // Scaled to the frame.
  int block_ = 40;
  int min_area_ = 0;
  int max_area_ = 0;
  int jump_px_ = 0;
  int merge_gap_ = 0;
  int merge_min_area_ = 0;
  int tip_radius_ = 0;
  // AlongTines' lengths, scaled: the walk, the cross-section's half width, the widest run
  // that is a tine, the reach of the axis fit and the least gain that moves the tip.
  int tine_px_ = 0;
  int tine_half_ = 0;
  int tine_run_ = 0;
  int tine_axis_ = 0;
  int tine_gain_ = 0;
  // HeldTipFor's lengths, scaled: the least step out, and how near another tip must agree.
  int held_min_px_ = 0;
  int held_agree_px_ = 0;
  int64_t max_edge_pixels_ = 0;
  Components::Joined joined_;  // the components the tip was found across

  MeanWindow window_;
  Morphology morphology_;
  Components components_;
  BitImage stationary_;
  BitImage opened_;
  // The last persist_frames stationary masks (a ring), their AND, and its thin opening.
  BitImage recent_[ToolParams::kMaxPersist];
  int recent_count_ = 0;
  int recent_next_ = 0;
  BitImage persistent_;
  BitImage thin_;
  // This frame's edges, the last edge_frames dilated edge masks (a ring) and their AND.
  BitImage edges_;
  BitImage edge_recent_[ToolParams::kMaxPersist];
  int edge_count_ = 0;
  int edge_next_ = 0;
  BitImage edge_persistent_;
  bool edges_valid_ = false;  // edge_persistent_ is this frame's evidence
  std::span<uint8_t> edge_row_;
  SupportMap support_;
  ExposureCompensator exposure_;

  Point history_[ToolParams::kMaxHistory];
  bool history_walked_[ToolParams::kMaxHistory] = {};  // the walk moved that tip out
  int history_count_ = 0;
  int history_next_ = 0;
  Point held_tip_;
  int64_t held_since_us_ = 0;
  float held_confidence_ = 0;
  bool have_held_ = false;
  int64_t last_t_us_ = -1;  // the last full-window frame's time (hold_still)
  StageProbe probe_ = nullptr;
};

}  // namespace fs::vision
