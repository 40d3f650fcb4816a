#include "fs/vision/target.h"

#include <algorithm>

#include "bits.h"
#include "colour_row.h"
#include "fs/base/frame_size.h"
#include "fs/base/vector_clones.h"

namespace fs::vision {

size_t TargetFinder::BytesNeeded(int width, int height) {
  const int cw = (width + 1) / 2;
  const int ch = (height + 1) / 2;
  const size_t plane = static_cast<size_t>(BitImage::WordsPerRow(cw)) * ch;
  return Arena::Need<uint8_t>(static_cast<size_t>(cw) * ch) +
         (1 + TargetParams::kSnapshots) * Arena::Need<uint64_t>(plane) +
         Components::BytesNeeded(cw, ch);
}

InitError TargetFinder::Init(int width, int height, const TargetParams& params, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  if (params.y_min > params.y_max || params.u_min > params.u_max || params.v_min > params.v_max ||
      params.min_area < 0 || params.group_px < 0 || params.group_px > TargetParams::kMaxGroupPx ||
      params.gate_px < 1 || params.max_area < 0 || params.acquire_max_area < 0 ||
      params.acquire_margin_px < 0 || params.lost_wait_frames < 0 ||
      params.lost_wait_frames > TargetParams::kTrackFrames || !(params.dominance >= 0.0) ||
      !(params.min_fill >= 0.0 && params.min_fill <= 1.0) || !(params.follow_dominance >= 0.0) ||
      params.held_frames < 0 || params.held_frames > TargetParams::kMaxHeldFrames ||
      !(params.min_held_outline >= 0.0 && params.min_held_outline <= 1.0)) {
    return InitError::kBadParameter;
  }
  params_ = params;
  width_ = width;
  height_ = height;
  chroma_width_ = (width + 1) / 2;
  chroma_height_ = (height + 1) / 2;
  // min_area is given for 640x480 and scales with the frame's pixel count.
  const double scale = static_cast<double>(width) * height /
                       (static_cast<double>(kReferenceWidthPx) * kReferenceHeightPx);
  min_samples_ = std::max(1, static_cast<int>(params.min_area * scale / 4.0 + 0.5));
  acquire_samples_ =
      std::max(min_samples_, static_cast<int>(params.acquire_area * scale / 4.0 + 0.5));
  max_samples_ = static_cast<int64_t>(params.max_area * scale / 4.0 + 0.5);
  acquire_max_samples_ = static_cast<int64_t>(params.acquire_max_area * scale / 4.0 + 0.5);
  const double half_scale = ReferenceScale(width) / 2.0;  // full-frame px at 640 to samples
  group_gap_ = static_cast<int>(params.group_px * half_scale + 0.5);
  acquire_margin_ = static_cast<int>(params.acquire_margin_px * half_scale + 0.5);
  const double gate = params.gate_px * half_scale;
  gate2_ = static_cast<int64_t>(gate * gate + 0.5);
  mask_ = arena.Take<uint8_t>(static_cast<size_t>(chroma_width_) * chroma_height_);
  const int words = BitImage::WordsPerRow(chroma_width_);
  const size_t plane = static_cast<size_t>(words) * chroma_height_;
  bits_ = {arena.Take<uint64_t>(plane).data(), chroma_width_, chroma_height_, words};
  for (BitImage& old : snapshots_) {
    old = {arena.Take<uint64_t>(plane).data(), chroma_width_, chroma_height_, words};
  }
  if (InitError e = components_.Init(chroma_width_, chroma_height_, arena); e != InitError::kNone) {
    return e;
  }
  Reset();
  return arena.failed() ? InitError::kArenaTooSmall : InitError::kNone;
}

namespace {

// Per frame: a followed target half covered by the tool keeps the size it had for about a second.
constexpr double kFollowedFade = 0.98;

// (v - lo) <= (hi - lo) in unsigned 8-bit arithmetic is lo <= v <= hi: one subtract, one compare.
inline uint8_t InRange(uint8_t v, uint8_t lo, uint8_t span) {
  return static_cast<uint8_t>(static_cast<uint8_t>(v - lo) <= span);
}

}  // namespace

FS_VECTOR_CLONES TargetEstimate TargetFinder::Process(const YuvView& frame, const BitImage* held) {
  const TargetParams& p = params_;
  const uint8_t y_span = static_cast<uint8_t>(p.y_max - p.y_min);
  const uint8_t u_span = static_cast<uint8_t>(p.u_max - p.u_min);
  const uint8_t v_span = static_cast<uint8_t>(p.v_max - p.v_min);
  const int step = frame.chroma_step;
  const int cw = chroma_width_;
  const int last_x = width_ - 1;  // locals: byte stores could alias members
  const int width_even = width_ & ~1;
  const bool paper = p.dominance == 0;
  const ColourBounds bounds{p.y_min, y_span, p.u_min, u_span, p.v_min, v_span};
  Moments all;
  alignas(64) uint8_t luma[kMaxWidth / 2 + 64];
  for (int j = 0; j < chroma_height_; ++j) {
    const uint8_t* __restrict y_row = frame.y.Row(std::min(2 * j, height_ - 1));
    const uint8_t* __restrict u = frame.u + static_cast<ptrdiff_t>(j) * frame.chroma_stride;
    const uint8_t* __restrict v = frame.v + static_cast<ptrdiff_t>(j) * frame.chroma_stride;
    uint8_t* __restrict c = mask_.data() + static_cast<size_t>(j) * cw;
    // Planar I420 with pieces: samples [0, done) in one vector pass (colour_row.h).
    const int done = step == 1 && !paper
                         ? ColourRowVector(y_row, u, v, width_even / 2, bounds, c, bits_.Row(j))
                         : 0;
    // The luma of each 2x2 block is its top-left pixel (the last column repeats on odd widths).
    for (int i = done; i < width_even / 2; ++i) luma[i] = y_row[2 * i];
    if (width_even != width_) luma[cw - 1] = y_row[last_x];
    if (step == 1) {  // planar I420: the common case gets a loop the compiler can vectorise
      for (int i = done; i < cw; ++i) {
        c[i] = InRange(luma[i], p.y_min, y_span) & InRange(u[i], p.u_min, u_span) &
               InRange(v[i], p.v_min, v_span);
      }
    } else {
      for (int i = 0; i < cw; ++i) {
        c[i] = InRange(luma[i], p.y_min, y_span) & InRange(u[i * step], p.u_min, u_span) &
               InRange(v[i * step], p.v_min, v_span);
      }
    }
    if (paper) {
      int32_t row_count = 0;
      int32_t row_x = 0;
      for (int i = 0; i < cw; ++i) {
        row_count += c[i];
        row_x += c[i] * i;
      }
      all.m00 += row_count;
      all.m10 += row_x;
      all.m01 += static_cast<int64_t>(row_count) * j;
    } else {
      PackRow(c + done, cw - done, bits_.Row(j) + done / 64);
    }
  }
  TargetEstimate t;
  if (paper) return PaperCentroid(all);
  components_.Largest(bits_);
  // Specks of a few samples (noise, a red fleck in a photo) are no piece.
  piece_count_ = components_.Pieces(std::max(2, min_samples_ / 8), pieces_);
  int64_t rival = 0;  // red that is no target but may hide one (below), in samples
  if (held != nullptr && p.exclude_held) {
    for (int k = 0; k < piece_count_; ++k) {
      if (2 * components_.OverlapOf(pieces_[k].root, *held, 2) < pieces_[k].area) continue;
      if (p.held_frames > 0 && !OutlineKept(pieces_[k].root)) {
        // Stationary over the window, but its outline was elsewhere a second ago: a plain red
        // napkin the hand drifts slowly over passes the mean-frame test as well as held red
        // does. Neither held nor a target: red a new target must dominate.
        t.unsure_area += 4 * pieces_[k].area;
        rival = std::max<int64_t>(rival, pieces_[k].area);
      } else {
        t.held_area += 4 * pieces_[k].area;
      }
      pieces_[k].area = 0;  // out of every group
    }
  }
  Remember();
  Group groups[TargetParams::kMaxPieces];
  const int count = Groups(piece_count_, groups, t);
  // Red too big to be the target may still hold it (a strawberry on a napkin is one piece).
  if (p.big_competes) rival = std::max<int64_t>(rival, t.too_big_area / 4);
  const int pick = Choose(groups, count, rival, t);
  chosen_ = 0;
  const bool acquired = since_seen_ > TargetParams::kTrackFrames;
  since_seen_ = std::min(since_seen_ + 1, TargetParams::kTrackFrames + 1);
  if (pick < 0) return t;
  const Group& g = groups[pick];
  since_seen_ = 0;
  last_cx_ = g.cx();
  last_cy_ = g.cy();
  followed_samples_ =
      acquired ? static_cast<double>(g.m.m00)
               : std::max(static_cast<double>(g.m.m00), kFollowedFade * followed_samples_);
  if (t.ambiguous) return t;  // followed, not reported
  chosen_ = g.members;
  t.found = true;
  t.moments = g.m;
  t.area = static_cast<int>(4 * g.m.m00);
  t.x = 2.0 * last_cx_ + 0.5;
  t.y = 2.0 * last_cy_ + 0.5;
  return t;
}

TargetEstimate TargetFinder::PaperCentroid(const Moments& m) {
  TargetEstimate t;
  t.moments = m;
  t.area = static_cast<int>(4 * m.m00);
  if (m.m00 >= min_samples_) {
    t.found = true;
    t.groups = 1;
    t.x = 2.0 * static_cast<double>(m.m10) / static_cast<double>(m.m00) + 0.5;
    t.y = 2.0 * static_cast<double>(m.m01) / static_cast<double>(m.m00) + 0.5;
  }
  return t;
}

int TargetFinder::Groups(int pieces, Group* groups, TargetEstimate& t) const {
  // Single linkage over at most kMaxPieces pieces: each piece starts its own group, and a piece
  // within the gap of an earlier one joins that one's group (labels relabelled on a merge).
  int label[TargetParams::kMaxPieces];
  for (int a = 0; a < pieces; ++a) {
    label[a] = a;
    if (pieces_[a].area == 0) continue;
    for (int b = 0; b < a; ++b) {
      if (pieces_[b].area == 0 || label[a] == label[b]) continue;
      const Box& x = pieces_[a].box;
      const Box& y = pieces_[b].box;
      const int gx = std::max({x.x - (y.x + y.width), y.x - (x.x + x.width), 0});
      const int gy = std::max({x.y - (y.y + y.height), y.y - (x.y + x.height), 0});
      if (gx > group_gap_ || gy > group_gap_) continue;
      const int from = label[a];
      for (int c = 0; c <= a; ++c) {
        if (label[c] == from) label[c] = label[b];
      }
    }
  }
  // Labels are piece indices: one group slot per label in use.
  int count = 0;
  int slot_of_label[TargetParams::kMaxPieces];
  std::fill_n(slot_of_label, pieces, -1);
  for (int a = 0; a < pieces; ++a) {
    if (pieces_[a].area == 0) continue;
    int& slot = slot_of_label[label[a]];
    if (slot < 0) {
      slot = count++;
      groups[slot] = {};
    }
    Group& g = groups[slot];
    const Box& b = pieces_[a].box;
    if (g.m.m00 == 0) {
      g.box = b;
    } else {
      const int x1 = std::max(g.box.x + g.box.width, b.x + b.width);
      const int y1 = std::max(g.box.y + g.box.height, b.y + b.height);
      g.box.x = std::min(g.box.x, b.x);
      g.box.y = std::min(g.box.y, b.y);
      g.box.width = x1 - g.box.x;
      g.box.height = y1 - g.box.y;
    }
    g.m.m00 += pieces_[a].area;
    g.m.m10 += pieces_[a].sum_x;
    g.m.m01 += pieces_[a].sum_y;
    g.members = static_cast<uint16_t>(g.members | 1u << a);
  }
  int kept = 0;
  for (int g = 0; g < count; ++g) {
    if (groups[g].m.m00 < min_samples_) continue;
    if (max_samples_ > 0 && groups[g].m.m00 > max_samples_) {
      ++t.too_big;
      t.too_big_area = std::max(t.too_big_area, static_cast<int>(4 * groups[g].m.m00));
      continue;
    }
    const int64_t box_area = int64_t{groups[g].box.width} * groups[g].box.height;
    groups[g].ragged =
        static_cast<double>(groups[g].m.m00) < params_.min_fill * static_cast<double>(box_area);
    t.ragged += groups[g].ragged ? 1 : 0;
    const Box& b = groups[g].box;
    groups[g].at_edge = acquire_margin_ > 0 && (b.x < acquire_margin_ || b.y < acquire_margin_ ||
                                                b.x + b.width > chroma_width_ - acquire_margin_ ||
                                                b.y + b.height > chroma_height_ - acquire_margin_);
    t.at_edge += groups[g].at_edge ? 1 : 0;
    groups[kept++] = groups[g];
  }
  return kept;
}

void TargetFinder::Remember() {
  const int64_t index = frames_seen_++;
  if (index % TargetParams::kSnapEvery != 0) return;
  const auto slot = static_cast<size_t>(index / TargetParams::kSnapEvery % TargetParams::kSnapshots);
  std::copy_n(bits_.words, static_cast<size_t>(bits_.words_per_row) * bits_.height,
              snapshots_[slot].words);
  snapshot_frame_[slot] = index + 1;
}

bool TargetFinder::OutlineKept(int root) const {
  // On every snapshot of the last held_frames (and the one just older), not one alone: the
  // waving hand brings the world back to where it was, about once a swing.
  const int64_t span = params_.held_frames + TargetParams::kSnapEvery;
  bool old_enough = false;
  for (int s = 0; s < TargetParams::kSnapshots; ++s) {
    const int64_t age = frames_seen_ - (snapshot_frame_[s] - 1);
    if (snapshot_frame_[s] == 0 || age >= span) continue;
    if (OutlineShare(root, snapshots_[s]) < params_.min_held_outline) return false;
    old_enough = old_enough || age >= params_.held_frames;
  }
  return old_enough;
}

double TargetFinder::OutlineShare(int root, const BitImage& old) const {
  // A run end is kept when the old mask changes (set beside clear) within one sample of it.
  int ends = 0;
  int kept = 0;
  const auto boundary_near = [&](int x, int y) {
    bool set = false;
    bool clear = false;
    for (int yy = std::max(0, y - 1); yy <= std::min(old.height - 1, y + 1); ++yy) {
      for (int xx = std::max(0, x - 1); xx <= std::min(old.width - 1, x + 1); ++xx) {
        (old.Get(xx, yy) ? set : clear) = true;
      }
    }
    return set && clear;
  };
  components_.ForEachRun(root, [&](int x0, int x1, int y) {
    // Ends on the image's left and right borders are the frame's, not the piece's.
    if (x0 > 0) {
      ++ends;
      kept += boundary_near(x0, y);
    }
    if (x1 < chroma_width_ - 1) {
      ++ends;
      kept += boundary_near(x1, y);
    }
  });
  return ends > 0 ? static_cast<double>(kept) / ends : 0.0;
}

int TargetFinder::Choose(const Group* groups, int count, int64_t rival, TargetEstimate& t) const {
  t.groups = count;
  if (count == 0) return -1;
  if (since_seen_ <= TargetParams::kTrackFrames) {
    // Follow the tracked target: the nearest group within the gate, if no other is nearly as
    // near (two within the gate at similar distances: it could be either).
    int nearest = -1;
    double d1 = 1e300, d2 = 1e300;
    for (int g = 0; g < count; ++g) {
      const double dx = groups[g].cx() - last_cx_, dy = groups[g].cy() - last_cy_;
      const double d = dx * dx + dy * dy;
      if (d < d1) {
        d2 = d1;
        d1 = d;
        nearest = g;
      } else if (d < d2) {
        d2 = d;
      }
    }
    if (d1 <= static_cast<double>(gate2_)) {
      if (d2 < 4.0 * d1) {  // the second nearly as near: it could be either
        t.ambiguous = true;
        return -1;
      }
      // Another red thing as big: no target is reported, but the followed one is still
      // followed (forgetting it would let a fleck be acquired afresh once the other has gone).
      if (!Dominates(groups, count, nearest, followed_samples_)) t.ambiguous = true;
      return nearest;
    }
    if (since_seen_ < params_.lost_wait_frames) return -1;  // it may come back: wait for it
  }
  // Acquiring afresh: a ragged group, one over acquire_max_area or one at the frame's edge is
  // never the target (a followed one may be: the tool covers part of it at contact, it grows
  // as the hand comes near, and it leaves the frame), but it is still red the target must
  // dominate, so the rules can only turn a guess into "none", never hand the choice to another
  // group.
  int largest = -1;
  for (int g = 0; g < count; ++g) {
    const bool too_big = acquire_max_samples_ > 0 && groups[g].m.m00 > acquire_max_samples_;
    if (groups[g].ragged || too_big || groups[g].at_edge) continue;
    if (largest < 0 || groups[g].m.m00 > groups[largest].m.m00) largest = g;
  }
  if (largest < 0) return -1;
  // Red that is no target but may hide one (`rival`) must be dominated too, or the ring would
  // guide to a lesser red thing.
  int64_t next = rival;
  for (int g = 0; g < count; ++g) {
    if (g != largest) next = std::max(next, groups[g].m.m00);
  }
  if (static_cast<double>(groups[largest].m.m00) >= params_.dominance * static_cast<double>(next)) {
    // A speck of a photo's red is no new target (one followed may shrink to min_area).
    return groups[largest].m.m00 >= acquire_samples_ ? largest : -1;
  }
  t.ambiguous = true;
  return -1;
}

bool TargetFinder::Dominates(const Group* groups, int count, int followed, double size) const {
  if (params_.follow_dominance == 0) return true;
  size = std::max(size, static_cast<double>(groups[followed].m.m00));
  for (int g = 0; g < count; ++g) {
    if (g != followed && size < params_.follow_dominance * static_cast<double>(groups[g].m.m00)) {
      return false;
    }
  }
  return true;
}

QuadrantSums TargetFinder::Quadrants(Point center) const {
  // The dividing chroma column/row: samples whose 2x2 block starts at or after the centre.
  const int ci = std::clamp((center.x + 1) / 2, 0, chroma_width_);
  const int cj = std::clamp((center.y + 1) / 2, 0, chroma_height_);
  if (params_.dominance == 0) return MaskQuadrants(ci, cj);
  QuadrantSums q;
  for (int k = 0; k < piece_count_; ++k) {
    if ((chosen_ >> k & 1u) == 0) continue;
    components_.ForEachRun(pieces_[k].root, [&](int x0, int x1, int y) {
      const int64_t left = std::clamp(ci - x0, 0, x1 - x0 + 1);
      q.AddRow(y < cj, left, x1 - x0 + 1 - left);
    });
  }
  return q;
}

FS_VECTOR_CLONES QuadrantSums TargetFinder::MaskQuadrants(int ci, int cj) const {
  QuadrantSums q;
  for (int j = 0; j < chroma_height_; ++j) {
    const uint8_t* c = mask_.data() + static_cast<size_t>(j) * chroma_width_;
    int64_t left = 0;
    int64_t right = 0;
    for (int i = 0; i < ci; ++i) left += c[i];
    for (int i = ci; i < chroma_width_; ++i) right += c[i];
    q.AddRow(j < cj, left, right);
  }
  return q;
}

}  // namespace fs::vision
