#include "fs/vision/tool_tracker.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "bits.h"
#include "fs/base/frame_size.h"

namespace fs::vision {
namespace {

// AlongTines' fixed choices (tuned with tine_px and tine_h, docs/eval/scoring.md "Stop 33").
constexpr int kMaxTineHalf = 64;  // the cross-section's half width at most, px
constexpr int kMinTineRuns = 2;   // a fork has 3-4 tines; one run alone is a speck or a rim
constexpr int kTineDrift = 2;     // px the span's centre (and half its width) may move a step
constexpr int kTineMisses = 3;    // steps without tines before the walk ends
// A cross-section all still at tine_h (a fork over a plain dark world: the gaps between its
// tines blur to within tine_h of their mean too) is looked at again at tine_h / kTineRetry, where
// the tines stand out as the valleys of the deviation they are: on scenegen's photo fork seeds
// 55-64 the tines' cores deviated 1-9 grey levels, the gaps 9-22, the world beside the head 20-40.
// There a tine's run must also hold a core within tine_h / kTineCore: without it, a spoon over
// clipgen's photos took a lucky pair of runs in the world for tines on 1-6 frames a clip.
constexpr int kTineRetry = 2;
constexpr int kTineCore = 3;
// HeldTipFor's choices at 640 px wide (docs/eval/scoring.md "Stop 38"): a farther tip counts
// from 10 px out (a spoon's tip jitters a few px, and the farthest of five jittered tips would
// pull every held spoon outward), needs another history tip within 12 px (one lucky walk into
// the world is not the tines), and must lie within ~26 degrees of the line from the hand
// through `raw` (cos^2 >= 0.8: a place the tool has left since is mostly off that line).
constexpr int kHeldMinPx = 10;
constexpr int kHeldAgreePx = 12;
constexpr double kHeldAxisCos2 = 0.8;

int64_t Distance2(Point a, Point b) {
  const int64_t dx = a.x - b.x;
  const int64_t dy = a.y - b.y;
  return dx * dx + dy * dy;
}

}  // namespace

const char* Describe(ToolReason reason) {
  switch (reason) {
    case ToolReason::kOk:
      return "ok";
    case ToolReason::kWarmingUp:
      return "warming_up";
    case ToolReason::kStillBackground:
      return "still_background";
    case ToolReason::kBlobFillsFrame:
      return "blob_fills_frame";
    case ToolReason::kNoBlob:
      return "no_blob";
    case ToolReason::kTipJump:
      return "tip_jump";
    case ToolReason::kTipOnBorder:
      return "tip_on_border";
    case ToolReason::kWeakOutline:
      return "weak_outline";
    case ToolReason::kLooseTip:
      return "loose_tip";
    case ToolReason::kUnconfirmed:
      return "unconfirmed";
  }
  return "unknown";
}

ToolField CheckToolParams(const ToolParams& p) {
  if (p.n < 1 || p.n > MeanWindow::kMaxN) return ToolField::kN;
  if (p.h < 0 || p.h > 255) return ToolField::kH;
  if (!Morphology::ValidK(p.k)) return ToolField::kK;
  if (p.block < ToolParams::kMinBlock || p.block > ToolParams::kMaxBlock) return ToolField::kBlock;
  if (!(p.min_moving_blocks >= 0.0 && p.min_moving_blocks <= 1.0)) {
    return ToolField::kMinMovingBlocks;
  }
  if (!(p.max_blob_fraction > 0.0 && p.max_blob_fraction <= 1.0)) {
    return ToolField::kMaxBlobFraction;
  }
  if (p.min_blob_area < 0) return ToolField::kMinBlobArea;
  if (p.jump_px < 1) return ToolField::kJumpPx;
  if (p.history < 1 || p.history > ToolParams::kMaxHistory) return ToolField::kHistory;
  if (p.hold_ms < 0) return ToolField::kHoldMs;
  if (p.confirm_frames < 1 || p.confirm_frames > ToolParams::kMaxHistory) {
    return ToolField::kConfirmFrames;
  }
  if (p.merge_gap_px < 0 || p.merge_gap_px > ToolParams::kMaxMergeGapPx) {
    return ToolField::kMergeGapPx;
  }
  if (p.merge_min_area < 0) return ToolField::kMergeMinArea;
  if (p.thin_k != 0 && !Morphology::ValidK(p.thin_k)) return ToolField::kThinK;
  if (p.persist_frames < 1 || p.persist_frames > ToolParams::kMaxPersist) {
    return ToolField::kPersistFrames;
  }
  if (!(p.min_edge_support >= 0.0 && p.min_edge_support <= 1.0)) {
    return ToolField::kMinEdgeSupport;
  }
  if (p.edge_step < 1 || p.edge_step > 255) return ToolField::kEdgeStep;
  if (!(p.min_confidence >= 0.0 && p.min_confidence <= 1.0)) return ToolField::kMinConfidence;
  if (!(p.min_tip_support >= 0.0 && p.min_tip_support <= 1.0)) return ToolField::kMinTipSupport;
  if (!(p.edge_max_fraction >= 0.0 && p.edge_max_fraction <= 1.0)) {
    return ToolField::kEdgeMaxFraction;
  }
  if (p.edge_frames < 1 || p.edge_frames > ToolParams::kMaxPersist) return ToolField::kEdgeFrames;
  if (!(p.min_tip_persist >= 0.0 && p.min_tip_persist <= 1.0)) return ToolField::kMinTipPersist;
  if (p.tine_px < 0 || p.tine_px > ToolParams::kMaxTinePx) return ToolField::kTinePx;
  if (p.tine_h < 0 || p.tine_h > 255) return ToolField::kTineH;
  if (p.tip_radius_px < 1 || p.tip_radius_px > ToolParams::kMaxTipRadiusPx) {
    return ToolField::kTipRadiusPx;
  }
  return ToolField::kNone;
}

const char* FieldName(ToolField field) {
  switch (field) {
    case ToolField::kNone:
      return "";
    case ToolField::kN:
      return "n";
    case ToolField::kH:
      return "h";
    case ToolField::kK:
      return "k";
    case ToolField::kBlock:
      return "block";
    case ToolField::kMinMovingBlocks:
      return "min_moving_blocks";
    case ToolField::kMaxBlobFraction:
      return "max_blob_fraction";
    case ToolField::kMinBlobArea:
      return "min_blob_area";
    case ToolField::kJumpPx:
      return "jump_px";
    case ToolField::kHistory:
      return "history";
    case ToolField::kHoldMs:
      return "hold_ms";
    case ToolField::kMergeGapPx:
      return "merge_gap_px";
    case ToolField::kMergeMinArea:
      return "merge_min_area";
    case ToolField::kThinK:
      return "thin_k";
    case ToolField::kPersistFrames:
      return "persist_frames";
    case ToolField::kMinEdgeSupport:
      return "min_edge_support";
    case ToolField::kEdgeStep:
      return "edge_step";
    case ToolField::kMinConfidence:
      return "min_confidence";
    case ToolField::kMinTipSupport:
      return "min_tip_support";
    case ToolField::kTipRadiusPx:
      return "tip_radius_px";
    case ToolField::kEdgeFrames:
      return "edge_frames";
    case ToolField::kEdgeMaxFraction:
      return "edge_max_fraction";
    case ToolField::kConfirmFrames:
      return "confirm_frames";
    case ToolField::kMinTipPersist:
      return "min_tip_persist";
    case ToolField::kTinePx:
      return "tine_px";
    case ToolField::kTineH:
      return "tine_h";
  }
  return "?";
}

size_t ToolTracker::BytesNeeded(int width, int height, const ToolParams& params) {
  const size_t plane = static_cast<size_t>(BitImage::WordsPerRow(width)) * height;
  return MeanWindow::BytesNeeded(width, height, params.n) + Morphology::BytesNeeded(width, height) +
         Components::BytesNeeded(width, height) +
         (4 + params.persist_frames) * Arena::Need<uint64_t>(plane) +
         (params.edge_persist ? (2 + params.edge_frames) * Arena::Need<uint64_t>(plane) +
                                    Arena::Need<uint8_t>(width)
                              : 0) +
         SupportMap::BytesNeeded(width, height) +
         (params.exposure ? ExposureCompensator::BytesNeeded(width, height) : 0);
}

InitError ToolTracker::Init(int width, int height, const ToolParams& params, Arena& arena) {
  if (CheckToolParams(params) != ToolField::kNone) return InitError::kBadParameter;
  params_ = params;
  width_ = width;
  height_ = height;
  if (InitError e = window_.Init(width, height, params.n, arena); e != InitError::kNone) return e;
  if (InitError e = morphology_.Init(width, height, arena); e != InitError::kNone) return e;
  if (InitError e = components_.Init(width, height, arena); e != InitError::kNone) return e;
  if (InitError e = support_.Init(width, height, arena); e != InitError::kNone) return e;
  if (params.exposure) {
    if (InitError e = exposure_.Init(width, height, arena); e != InitError::kNone) return e;
  }
  const int words = BitImage::WordsPerRow(width);
  const size_t plane = static_cast<size_t>(words) * height;
  stationary_ = {arena.Take<uint64_t>(plane).data(), width, height, words};
  opened_ = {arena.Take<uint64_t>(plane).data(), width, height, words};
  persistent_ = {arena.Take<uint64_t>(plane).data(), width, height, words};
  thin_ = {arena.Take<uint64_t>(plane).data(), width, height, words};
  for (int i = 0; i < params.persist_frames; ++i) {
    recent_[i] = {arena.Take<uint64_t>(plane).data(), width, height, words};
  }
  if (params.edge_persist) {
    edges_ = {arena.Take<uint64_t>(plane).data(), width, height, words};
    edge_persistent_ = {arena.Take<uint64_t>(plane).data(), width, height, words};
    for (int i = 0; i < params.edge_frames; ++i) {
      edge_recent_[i] = {arena.Take<uint64_t>(plane).data(), width, height, words};
    }
    edge_row_ = arena.Take<uint8_t>(width);
  }
  if (arena.failed()) return InitError::kArenaTooSmall;

  const double scale = ReferenceScale(width);
  // Tiles that are a multiple of 8 wide start on byte boundaries: the fast count applies.
  block_ = std::max(8, static_cast<int>(std::lround(params.block * scale / 8.0)) * 8);
  jump_px_ = std::max(1, static_cast<int>(std::lround(params.jump_px * scale)));
  min_area_ = static_cast<int>(std::lround(params.min_blob_area * scale * scale));
  max_area_ = static_cast<int>(params.max_blob_fraction * width * height);
  merge_gap_ = static_cast<int>(std::lround(params.merge_gap_px * scale));
  merge_min_area_ = static_cast<int>(std::lround(params.merge_min_area * scale * scale));
  tip_radius_ = std::max(1, static_cast<int>(std::lround(params.tip_radius_px * scale)));
  tine_px_ = static_cast<int>(std::lround(params.tine_px * scale));
  tine_half_ = std::min(kMaxTineHalf, std::max(2, static_cast<int>(std::lround(14 * scale))));
  tine_run_ = std::max(1, static_cast<int>(std::lround(6 * scale)));
  tine_axis_ = std::max(4, static_cast<int>(std::lround(60 * scale)));
  tine_gain_ = std::max(1, static_cast<int>(std::lround(8 * scale)));
  held_min_px_ = std::max(1, static_cast<int>(std::lround(kHeldMinPx * scale)));
  held_agree_px_ = std::max(1, static_cast<int>(std::lround(kHeldAgreePx * scale)));
  max_edge_pixels_ = static_cast<int64_t>(params.edge_max_fraction * width * height);
  Reset();
  return InitError::kNone;
}

void ToolTracker::Reset() {
  window_.Reset();
  history_count_ = 0;
  history_next_ = 0;
  have_held_ = false;
  last_t_us_ = -1;
  recent_count_ = 0;
  recent_next_ = 0;
  edge_count_ = 0;
  edge_next_ = 0;
  edges_valid_ = false;
  support_.Reset();
}

void ToolTracker::AddThinParts() {
  if (params_.thin_k == 0) return;
  const size_t words = static_cast<size_t>(stationary_.words_per_row) * height_;
  const int slots = params_.persist_frames;
  const int now = recent_next_;
  recent_next_ = (recent_next_ + 1) % slots;
  if (recent_count_ < slots) ++recent_count_;
  const bool ready = recent_count_ == slots;
  std::copy_n(stationary_.words, words, recent_[now].words);  // this frame's mask into the ring
  if (!ready) return;
  const uint64_t* planes[ToolParams::kMaxPersist];
  for (int r = 0; r < slots; ++r) planes[r] = recent_[r].words;
  if (params_.thin_k == 3) {  // the default: the AND, the opening and the OR in one pass
    morphology_.OrOpen3OfAnd(planes, slots, opened_);
    return;
  }
  AndPlanes(planes, slots, persistent_.words, words);
  morphology_.Open(persistent_, thin_, params_.thin_k);
  OrInto(opened_.words, thin_.words, words);
}

void ToolTracker::AddPersistentEdges(ImageView luma, bool moving) {
  if (!params_.edge_persist) return;
  if (!moving) {
    // While the background stands still its edges stay put too: they say nothing about the
    // tool, and must not count on the first frames after the hand moves again.
    edge_count_ = 0;
    edges_valid_ = false;
    return;
  }
  const size_t words = static_cast<size_t>(opened_.words_per_row) * height_;
  const int slots = params_.edge_frames;
  const int now = edge_next_;
  edge_next_ = (edge_next_ + 1) % slots;
  if (edge_count_ < slots) ++edge_count_;
  EdgeMask(luma, params_.edge_step, edges_, edge_row_);
  // A pixel of slack: JPEG and sensor noise move an edge by one pixel from frame to frame.
  morphology_.Dilate(edges_, edge_recent_[now], 3);
  edges_valid_ = false;
  if (edge_count_ < slots) return;
  int64_t count = 0;
  for (size_t i = 0; i < words; ++i) {
    uint64_t still = edge_recent_[0].words[i];
    for (int r = 1; r < slots; ++r) still &= edge_recent_[r].words[i];
    edge_persistent_.words[i] = still;
    count += std::popcount(still);
  }
  // Edges still all over the frame mean the background barely moved between these frames (a
  // slow drift over a textured photo), not that they are the tool's: no evidence this frame.
  if (count > max_edge_pixels_) return;
  edges_valid_ = true;
  for (size_t i = 0; i < words; ++i) opened_.words[i] |= edge_persistent_.words[i];
}

bool ToolTracker::IsJump(Point raw) const {
  // Wait for a few tips before judging: with one or two, the median is the newcomer's peer.
  if (history_count_ < std::min(3, params_.history)) return false;
  int xs[ToolParams::kMaxHistory];
  int ys[ToolParams::kMaxHistory];
  for (int i = 0; i < history_count_; ++i) {
    xs[i] = history_[i].x;
    ys[i] = history_[i].y;
  }
  const int mid = history_count_ / 2;
  std::nth_element(xs, xs + mid, xs + history_count_);
  std::nth_element(ys, ys + mid, ys + history_count_);
  return !WithinJump(raw, {xs[mid], ys[mid]});
}

bool ToolTracker::WithinJump(Point a, Point b) const {
  return Distance2(a, b) <= int64_t{jump_px_} * jump_px_;
}

int ToolTracker::TineDeviation(int x, int y, int limit) const {
  // |I - S/n| as n*|I| against S, the mean window's own test, on each recent frame against
  // today's mean: a pixel that kept near it throughout, not one that passed once.
  const int n = window_.n();
  const int sum = window_.Sum(x, y);
  const int frames = std::min(params_.persist_frames, window_.count());
  int worst = 0;
  for (int age = 0; age < frames; ++age) {
    worst = std::max(worst, std::abs(n * window_.Frame(age).Row(y)[x] - sum));
    if (worst > limit) return limit + 1;  // enough to know it moved: the rest is not needed
  }
  return worst;
}

Point ToolTracker::AlongTines(Point tip) const {
  if (tine_px_ <= 0 || tip.x < 0) return tip;
  // The tool's axis near the tip: the principal direction of the blob's pixels within
  // tine_axis_ of it (second moments), pointed from their centroid toward the tip. The line
  // from the hand's corner is not it: a tool crosses the view at any angle.
  double m0 = 0, mx = 0, my = 0, mxx = 0, myy = 0, mxy = 0;
  for (int r = 0; r < joined_.count; ++r) {
    components_.ForEachRun(joined_.roots[r], [&](int x0, int x1, int y) {
      if (y < tip.y - tine_axis_ || y > tip.y + tine_axis_) return;
      // The run's pixels a..b (relative to the tip) in closed form: a run is one row.
      const int64_t a = std::max(x0, tip.x - tine_axis_) - tip.x;
      const int64_t b = std::min(x1, tip.x + tine_axis_) - tip.x;
      if (a > b) return;
      const int64_t count = b - a + 1;
      const int64_t sum = (a + b) * count / 2;
      const int64_t sum_sq = (b * (b + 1) * (2 * b + 1) - (a - 1) * a * (2 * a - 1)) / 6;
      const int64_t dy = y - tip.y;
      m0 += static_cast<double>(count);
      mx += static_cast<double>(sum);
      my += static_cast<double>(dy * count);
      mxx += static_cast<double>(sum_sq);
      myy += static_cast<double>(dy * dy * count);
      mxy += static_cast<double>(dy * sum);
    });
  }
  if (m0 < 2.0 * tine_axis_) return tip;  // too little blob near the tip to have an axis
  mx /= m0;
  my /= m0;
  const double cxx = mxx / m0 - mx * mx;  // the covariance of the pixels
  const double cyy = myy / m0 - my * my;
  const double cxy = mxy / m0 - mx * my;
  const double theta = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  double ax = std::cos(theta);
  double ay = std::sin(theta);
  const double along = -(mx * ax + my * ay);  // the tip's distance ahead of the centroid
  if (along < 0) {
    ax = -ax;
    ay = -ay;
  }
  const double nx = -ay;
  const double ny = ax;
  // The walk starts on the axis level with the tip (a corner of a wide head is not on it).
  const double ox = tip.x + mx + std::abs(along) * ax;
  const double oy = tip.y + my + std::abs(along) * ay;

  const int half = tine_half_;
  const int64_t tip_reach = components_.Reach(tip.x, tip.y, origin());
  int64_t best_reach = tip_reach;
  Point best = tip;
  int lo = -half;  // the span of the last step's tine runs, across the axis
  int hi = half;
  int first_span = 0;
  double last_mid = 0;
  bool found = false;
  int misses = 0;
  const int limit = window_.n() * params_.tine_h;
  int deviation[2 * kMaxTineHalf + 1];  // TineDeviation across the axis, limit + 1: moved
  for (int d = 1; d <= tine_px_; ++d) {
    const double cx = ox + d * ax;
    const double cy = oy + d * ay;
    const auto at = [&](int o) {
      return Point{static_cast<int>(std::lround(cx + o * nx)),
                   static_cast<int>(std::lround(cy + o * ny))};
    };
    for (int o = -half; o <= half; ++o) {
      const Point p = at(o);
      deviation[o + half] = p.x >= 0 && p.y >= 0 && p.x < width_ && p.y < height_
                                ? TineDeviation(p.x, p.y, limit)
                                : limit + 1;
    }
    int runs = 0;
    int step_lo = 0;
    int step_hi = 0;
    int64_t step_reach = -1;
    Point step_best;
    const auto find_tines = [&](int still_limit, int core_limit) {
      runs = 0;
      step_lo = half + 1;
      step_hi = -half - 1;
      step_reach = -1;
      const auto still = [&](int o) { return deviation[o + half] <= still_limit; };
      for (int o = -half; o <= half;) {
        if (!still(o)) {
          ++o;
          continue;
        }
        int e = o;
        while (e < half && still(e + 1)) ++e;
        // A tine: a narrow run with moving world on both sides, near last step's runs, with a
        // core that kept to the mean (every still pixel is one when the two limits agree).
        bool core = core_limit >= still_limit;
        for (int q = o; q <= e && !core; ++q) core = deviation[q + half] <= core_limit;
        const bool tine = e - o + 1 <= tine_run_ && o > -half && e < half && core;
        if (tine && e >= lo - 2 && o <= hi + 2) {
          ++runs;
          step_lo = std::min(step_lo, o);
          step_hi = std::max(step_hi, e);
          for (const int q : {o, e}) {
            const Point p = at(q);
            if (const int64_t r = components_.Reach(p.x, p.y, origin()); r > step_reach) {
              step_reach = r;
              step_best = p;
            }
          }
        }
        o = e + 1;
      }
    };
    find_tines(limit, limit);
    if (runs < kMinTineRuns) find_tines(limit / kTineRetry, limit / kTineCore);
    // Tines run parallel: the span keeps its centre and its width from step to step.
    const double mid = (step_lo + step_hi) / 2.0;
    const bool in_line = !found || (std::abs(mid - last_mid) <= kTineDrift &&
                                    step_hi - step_lo >= first_span - 2 * kTineDrift);
    if (runs < kMinTineRuns || !in_line) {
      if (++misses > kTineMisses) break;  // a few steps of noise, or the tines' end
      continue;
    }
    misses = 0;
    lo = step_lo;
    hi = step_hi;
    if (!found) first_span = hi - lo;
    found = true;
    last_mid = mid;
    if (step_reach > best_reach) {
      best_reach = step_reach;
      best = step_best;
    }
  }
  if (!found) return tip;
  // Reach is squared distance in quarter pixels from a corner, height from the bottom centre.
  const double gain = origin().entry == Entry::kBottom
                          ? static_cast<double>(tip.y - best.y)
                          : (std::sqrt(static_cast<double>(best_reach)) -
                             std::sqrt(static_cast<double>(tip_reach))) / 2;
  return gain >= tine_gain_ ? best : tip;
}

Point ToolTracker::HeldTipFor(Point raw) const {
  if (tine_px_ <= 0) return raw;
  const int64_t near2 = int64_t{held_min_px_} * held_min_px_;
  const int64_t far2 = int64_t{tine_px_} * tine_px_;
  const int64_t agree2 = int64_t{held_agree_px_} * held_agree_px_;
  Point held = raw;
  int64_t best = components_.Reach(raw.x, raw.y, origin());
  for (int i = 0; i < history_count_; ++i) {
    if (!history_walked_[i]) continue;  // a spoon's tip, or a head's end: no tines out there
    const Point h = history_[i];
    const int64_t d2 = Distance2(h, raw);
    if (d2 < near2 || d2 > far2) continue;
    if (!components_.Ahead(raw, h.x - raw.x, h.y - raw.y, origin(), kHeldAxisCos2)) continue;
    const int64_t reach = components_.Reach(h.x, h.y, origin());
    if (reach <= best) continue;
    bool agreed = false;
    for (int j = 0; j < history_count_ && !agreed; ++j) {
      agreed = j != i && Distance2(history_[j], h) <= agree2;
    }
    if (!agreed) continue;
    best = reach;
    held = h;
  }
  return held;
}

bool ToolTracker::OnFarBorder(Point tip) const {
  // Within the opening's size of the edge: the opening cannot keep a region's pixels closer to
  // the border than half of it, so a region cut by the border ends about there; the thin parts
  // and the joining across gaps reach a few pixels further (a plain plate running off the top of
  // the view ended its "tip" 8 px from it on scenegen's clips, inside the old k / 2).
  const int margin = params_.k;
  const bool left = tip.x <= margin;
  const bool right = tip.x >= width_ - 1 - margin;
  bool far_side = left || right;  // from the bottom centre, both sides are far
  if (params_.entry == Entry::kCorner) far_side = params_.hand == Hand::kRight ? left : right;
  return tip.y <= margin || far_side;
}

bool ToolTracker::TipOutlineStill(ToolEstimate& e) const {
  if (params_.min_tip_persist <= 0) return true;
  // The window holds the frames as they entered it (exposure divided out), the newest first.
  const int frames = std::min(params_.edge_frames, window_.count());
  const int step = params_.edge_step;
  // Two pixels of slack: the opened mask's border sits a pixel or two inside a blurred
  // silhouette, and JPEG and sensor noise move both. With one (at 0.3), clipgen's photo spoon
  // tuning clips had a tip on 65.6 % of frames against 76.5 % without the check; with two (at
  // 0.15-0.2), 75.8-75.9 %.
  constexpr int kSlack = 2;
  const auto still_edge = [&](int x, int y) {
    for (int age = 0; age < frames; ++age) {
      if (!EdgeNear(window_.Frame(age), x, y, step, kSlack)) return false;
    }
    return true;
  };
  e.tip_persist = static_cast<float>(
      components_.EndsNear(joined_, e.raw_tip, tip_radius_, still_edge).fraction());
  return e.tip_persist >= params_.min_tip_persist;
}

bool ToolTracker::HasOutline(ImageView luma, ToolEstimate& e) const {
  if (params_.min_edge_support <= 0) return true;
  const BitImage* outline = edges_valid_ ? &edge_persistent_ : nullptr;
  e.edge_support = static_cast<float>(
      components_.EdgeSupportOf(e.blob, luma, params_.edge_step, outline).fraction());
  if (e.edge_support >= params_.min_edge_support) return true;
  if (params_.min_tip_support <= 0) return false;
  e.tip_support = static_cast<float>(
      components_.EdgeSupportNear(joined_, e.raw_tip, tip_radius_, luma, params_.edge_step, outline)
          .fraction());
  return e.tip_support >= params_.min_tip_support;
}

float ToolTracker::HeldConfidence(int64_t t_us) const {
  if (!have_held_ || t_us - held_since_us_ > int64_t{params_.hold_ms} * 1000) return 0;
  const double age = params_.hold_ms > 0
                         ? static_cast<double>(t_us - held_since_us_) / (1000.0 * params_.hold_ms)
                         : 0.0;
  return static_cast<float>(held_confidence_ * (1.0 - age));
}

bool ToolTracker::Confirmed(Point raw) const {
  // The raw tips of the believable frames in the history (this one among them) that agree
  // with this one: a place seen again and again, if not on consecutive frames.
  int agree = 0;
  for (int i = 0; i < history_count_; ++i) agree += WithinJump(raw, history_[i]);
  return agree >= std::min(params_.confirm_frames, params_.history);
}

void ToolTracker::Remember(Point raw, bool walked) {
  history_[history_next_] = raw;
  history_walked_[history_next_] = walked;
  history_next_ = (history_next_ + 1) % params_.history;
  if (history_count_ < params_.history) ++history_count_;
}

ToolEstimate ToolTracker::Process(ImageView luma, int64_t t_us) {
  ToolEstimate e;
  // The previous frame's opened mask is the tool to measure the exposure change on; it was made
  // if and only if the window was already full (the window never empties but by Reset).
  const bool have_tool = window_.full();
  Enter(Stage::kExposure);
  const ImageView in =
      params_.exposure ? exposure_.Apply(luma, window_, have_tool ? &opened_ : nullptr) : luma;
  Enter(Stage::kMeanMask);
  window_.PushAndMask(in, params_.h, stationary_);
  e.total_blocks = BlockCount(width_, height_, block_);
  if (!window_.full()) {
    e.reason = ToolReason::kWarmingUp;
    Enter(Stage::kDone);
    return e;
  }
  Enter(Stage::kOpening);
  morphology_.Open(stationary_, opened_, params_.k);
  Enter(Stage::kThinParts);
  AddThinParts();
  Enter(Stage::kBlockMotion);
  e.moving_blocks = CountMovingBlocks(stationary_, block_);
  const bool moving = e.moving_blocks >= params_.min_moving_blocks * e.total_blocks;
  Enter(Stage::kEdges);
  AddPersistentEdges(in, moving);
  Enter(Stage::kSupport);
  if (params_.support) {
    if (moving) support_.Update(opened_);
    support_.Apply(opened_);
  }
  Enter(Stage::kComponents);
  const Blob largest = components_.Largest(opened_);
  e.largest_area = largest.area;
  e.blob = params_.anchored ? components_.LargestAnchored(origin()) : largest;
  e.raw_tip =
      components_.FarthestAcrossGaps(e.blob, origin(), merge_gap_, merge_min_area_, &joined_);
  Enter(Stage::kTines);
  // On a still frame everything is still across: the walk would stop at once.
  const Point unwalked = e.raw_tip;
  if (moving) e.raw_tip = AlongTines(e.raw_tip);
  Enter(Stage::kDecision);

  if (!moving) {
    e.reason = ToolReason::kStillBackground;
  } else if (e.largest_area > max_area_) {
    e.reason = ToolReason::kBlobFillsFrame;
  } else if (e.blob.area == 0 || e.blob.area < min_area_) {
    e.reason = ToolReason::kNoBlob;
  } else if (OnFarBorder(e.raw_tip)) {
    e.reason = ToolReason::kTipOnBorder;
  } else if (!Gate(Stage::kOutline, [&] { return HasOutline(in, e); })) {
    e.reason = ToolReason::kWeakOutline;  // (on `in`: at the exposure edge_step was chosen at)
  } else if (!Gate(Stage::kTipOutline, [&] { return TipOutlineStill(e); })) {
    e.reason = ToolReason::kLooseTip;
  } else {
    // A believable blob: it enters the history whether or not it is a jump, so that a tip that
    // stays at its new place wins the median after history/2 frames.
    const bool jump = IsJump(e.raw_tip);
    Remember(e.raw_tip, e.raw_tip != unwalked);
    if (jump) {
      e.reason = ToolReason::kTipJump;
    } else {
      e.reason = Confirmed(e.raw_tip) ? ToolReason::kOk : ToolReason::kUnconfirmed;
    }
  }

  // A still background says nothing of the tool, and the tool held in the hand stays where it
  // was in the finger camera's frame: a still frame does not age the held tip.
  if (params_.hold_still && !moving && have_held_ && last_t_us_ >= 0) {
    held_since_us_ += t_us - last_t_us_;
  }
  last_t_us_ = t_us;
  const float held_now = HeldConfidence(t_us);
  const float fresh = params_.min_edge_support > 0
                          ? std::min(1.0f, std::max(e.edge_support, e.tip_support))
                          : 1.0f;
  if (params_.keep_surer && e.reason == ToolReason::kOk && held_now > 0) {
    // A new tip far from the held one and less sure of itself than the held one still is, is
    // not taken (before the history can judge jumps, and a gripper's top is not its fork).
    if (fresh < held_now && !WithinJump(e.raw_tip, held_tip_)) {
      e.reason = ToolReason::kTipJump;
    }
  }

  if (e.reason == ToolReason::kOk) {
    e.state = ToolState::kTracking;
    e.confidence = fresh;
    // The tool is held still in the finger camera's frame: the tines' end a recent walk found
    // is where this frame's tip is too, when this frame's walk stopped at the head.
    held_tip_ = HeldTipFor(e.raw_tip);
    e.tip = held_tip_;
    held_since_us_ = t_us;
    held_confidence_ = e.confidence;
    have_held_ = true;
  } else if (held_now > 0 && held_now >= params_.min_confidence) {
    e.state = ToolState::kHeld;
    e.tip = held_tip_;
    e.confidence = held_now;
  }
  Enter(Stage::kDone);
  return e;
}

}  // namespace fs::vision
