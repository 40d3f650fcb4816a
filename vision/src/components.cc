#include "fs/vision/components.h"

#include <algorithm>
#include <bit>
#include <cstdlib>

#include "bits.h"
#include "fs/base/vector_clones.h"

namespace fs::vision {
namespace {

// At most one run per two pixels in a row.
size_t MaxRuns(int width, int height) { return static_cast<size_t>((width + 1) / 2) * height; }

}  // namespace

size_t Components::BytesNeeded(int width, int height) {
  const size_t runs = MaxRuns(width, height);
  return Arena::Need<Run>(runs) + 2 * Arena::Need<int32_t>(runs) + Arena::Need<Box>(runs) +
         Arena::Need<uint8_t>(runs) + Arena::Need<int32_t>(static_cast<size_t>(height) + 1);
}

InitError Components::Init(int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  width_ = width;
  height_ = height;
  const size_t runs = MaxRuns(width, height);
  runs_ = arena.Take<Run>(runs);
  parent_ = arena.Take<int32_t>(runs);
  area_ = arena.Take<int32_t>(runs);
  box_ = arena.Take<Box>(runs);
  anchor_ = arena.Take<uint8_t>(runs);
  row_start_ = arena.Take<int32_t>(static_cast<size_t>(height) + 1);
  return arena.failed() ? InitError::kArenaTooSmall : InitError::kNone;
}

int Components::Find(int i) {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

void Components::Union(int a, int b) {
  a = Find(a);
  b = Find(b);
  // The smaller index is the earlier run in raster order: roots stay raster-first.
  if (a < b) {
    parent_[b] = a;
  } else if (b < a) {
    parent_[a] = b;
  }
}

FS_VECTOR_CLONES Blob Components::Largest(const BitImage& image) {
  const int words = image.words_per_row;
  int n = 0;
  for (int y = 0; y < height_; ++y) {
    row_start_[y] = n;
    const uint64_t* row = image.Row(y);
    // Run starts are ones with a zero on their left, ends ones with a zero on their right; they
    // alternate in x, so pairing the k-th start with the k-th end gives the k-th run.
    int pending_start = -1;
    for (int w = 0; w < words; ++w) {
      const uint64_t bits = row[w];
      if (bits == 0) continue;
      const uint64_t left = w > 0 ? row[w - 1] >> 63 : 0;
      const uint64_t right = w + 1 < words ? row[w + 1] << 63 : 0;
      uint64_t starts = bits & ~((bits << 1) | left);
      uint64_t ends = bits & ~((bits >> 1) | right);
      while (starts | ends) {
        const int s = starts ? std::countr_zero(starts) : 64;
        const int e = ends ? std::countr_zero(ends) : 64;
        if (pending_start < 0 && s <= e) {
          pending_start = w * 64 + s;
          starts &= starts - 1;
        } else {
          runs_[n] = {static_cast<int16_t>(pending_start), static_cast<int16_t>(w * 64 + e),
                      static_cast<int16_t>(y)};
          parent_[n] = n;
          ++n;
          pending_start = -1;
          ends &= ends - 1;
        }
      }
    }
    // Join with the row above: 8-connectivity joins runs whose x ranges overlap or touch
    // diagonally. Both rows are sorted by x, so one merge-like sweep finds every pair.
    if (y > 0) {
      int p = row_start_[y - 1];
      const int p_end = row_start_[y];
      for (int c = row_start_[y]; c < n; ++c) {
        while (p < p_end && runs_[p].x1 + 1 < runs_[c].x0) ++p;
        for (int q = p; q < p_end && runs_[q].x0 <= runs_[c].x1 + 1; ++q) Union(c, q);
      }
    }
  }
  row_start_[height_] = n;
  run_count_ = n;

  Blob best;
  int components = 0;
  const int lower_half = height_ / 2;
  for (int i = 0; i < n; ++i) {
    const int root = Find(i);
    parent_[i] = root;  // flat from here on: Render and FarthestFromCorner read parent_ directly
    const Run& run = runs_[i];
    const int length = run.x1 - run.x0 + 1;
    const bool bottom = run.y == height_ - 1;
    const uint8_t anchor = static_cast<uint8_t>(
        (bottom && run.x0 < width_ / 2 ? kBottomLeftHalf : 0) |
        (bottom && run.x1 >= width_ / 2 ? kBottomRightHalf : 0) |
        (run.y >= lower_half && run.x0 == 0 ? kLowerLeft : 0) |
        (run.y >= lower_half && run.x1 == width_ - 1 ? kLowerRight : 0) |
        (bottom && run.x0 <= 3 * width_ / 4 && run.x1 >= width_ / 4 ? kBottomMiddle : 0));
    if (root == i) {
      ++components;
      area_[i] = length;
      box_[i] = {run.x0, run.y, length, 1};
      anchor_[i] = anchor;
    } else {
      anchor_[root] |= anchor;
      area_[root] += length;
      Box& b = box_[root];
      const int x0 = std::min<int>(b.x, run.x0);
      const int x1 = std::max<int>(b.x + b.width - 1, run.x1);
      b = {x0, b.y, x1 - x0 + 1, run.y - b.y + 1};
    }
  }
  component_count_ = components;
  for (int i = 0; i < n; ++i) {
    if (parent_[i] == i && area_[i] > best.area) best = {area_[i], box_[i], i};
  }
  return best;
}

void Components::CountEnds(const Run& run, ImageView luma, int min_step, const BitImage* outline,
                           EdgeSupport& e) const {
  const uint8_t* row = luma.Row(run.y);
  ForEachEnd(run, [&](int x, int outside, int inside) {
    ++e.ends;
    e.on_edge += std::abs(row[outside] - row[inside]) >= min_step ||
                 (outline != nullptr && outline->Get(x, run.y));
  });
}

Components::EdgeSupport Components::EdgeSupportOf(const Blob& blob, ImageView luma, int min_step,
                                                  const BitImage* outline) const {
  EdgeSupport e;
  if (blob.area == 0) return e;
  for (int i = blob.root; i < run_count_; ++i) {  // a component's runs start at its root
    if (parent_[i] == blob.root) CountEnds(runs_[i], luma, min_step, outline, e);
  }
  return e;
}

Components::EdgeSupport Components::EdgeSupportNear(const Joined& joined, Point at, int radius,
                                                    ImageView luma, int min_step,
                                                    const BitImage* outline) const {
  EdgeSupport e;
  ForEachRunNear(joined, at, radius,
                 [&](const Run& run) { CountEnds(run, luma, min_step, outline, e); });
  return e;
}

int64_t Components::Reach(int x, int y, ToolOrigin origin) const {
  const int64_t dx = 2 * x - origin.TwiceX(width_);
  const int64_t up = height_ - 1 - y;
  // From the bottom centre: height first (a gripper or a hand as wide as the view would put a
  // Euclidean "tip" in a bottom corner), then nearness to the centre column.
  if (origin.entry == Entry::kBottom) return (up << 32) - std::abs(dx);
  return dx * dx + 4 * up * up;  // quarter pixels
}

bool Components::Ahead(Point tip, double dx, double dy, ToolOrigin origin, double min_cos2) const {
  const double ax = tip.x - origin.TwiceX(width_) / 2.0;
  const double ay = tip.y - (height_ - 1);
  const double dot = ax * dx + ay * dy;
  return dot > 0 && dot * dot >= min_cos2 * (ax * ax + ay * ay) * (dx * dx + dy * dy);
}

Point Components::FarthestOf(const int* roots, int count, ToolOrigin origin,
                             int64_t* reach) const {
  Point tip;
  int64_t best = -1;
  if (count > 0) {
    const int cx2 = origin.TwiceX(width_);
    int first = roots[0];
    for (int r = 1; r < count; ++r) first = std::min(first, roots[r]);
    for (int i = first; i < run_count_; ++i) {
      const int root = parent_[i];
      bool member = false;
      for (int r = 0; r < count; ++r) member |= roots[r] == root;
      if (!member) continue;
      const Run& run = runs_[i];
      // Within a run the farthest pixel from a corner is an end (x0 wins a tie: it comes first
      // in raster order); from the bottom centre, the run's pixel nearest the centre column.
      int x;
      if (origin.entry == Entry::kBottom) {
        x = std::clamp(cx2 / 2, static_cast<int>(run.x0), static_cast<int>(run.x1));
      } else {
        const int dx0 = 2 * run.x0 - cx2;
        const int dx1 = 2 * run.x1 - cx2;
        x = dx0 * dx0 >= dx1 * dx1 ? run.x0 : run.x1;
      }
      const int64_t d = Reach(x, run.y, origin);
      if (d > best) {
        best = d;
        tip = {x, run.y};
      }
    }
  }
  if (reach != nullptr) *reach = best;
  return tip;
}

Point Components::FarthestFromCorner(const Blob& blob, ToolOrigin origin) const {
  if (blob.root < 0) return {};
  return FarthestOf(&blob.root, 1, origin, nullptr);
}

Blob Components::LargestAnchored(ToolOrigin origin) const {
  uint8_t wanted = kBottomMiddle;
  if (origin.entry == Entry::kCorner) {
    wanted = origin.hand == Hand::kRight ? (kBottomRightHalf | kLowerRight)
                                         : (kBottomLeftHalf | kLowerLeft);
  }
  Blob best;
  for (int i = 0; i < run_count_; ++i) {
    if (parent_[i] == i && (anchor_[i] & wanted) != 0 && area_[i] > best.area) {
      best = {area_[i], box_[i], i};
    }
  }
  return best;
}

Point Components::FarthestAcrossGaps(const Blob& tool, ToolOrigin origin, int gap_px, int min_area,
                                     Joined* joined) const {
  Joined local;
  Joined& j = joined != nullptr ? *joined : local;
  j.count = 0;
  if (tool.root < 0) return {};
  int* roots = j.roots;
  int& count = j.count;
  roots[count++] = tool.root;
  int64_t reach = 0;  // as Reach()
  Point tip = FarthestOf(roots, count, origin, &reach);
  if (gap_px <= 0) return tip;
  const int cx2 = origin.TwiceX(width_);
  while (count < kMaxJoined) {
    // The nearest qualifying component beyond the gap, by box distance from the tip.
    int pick = -1;
    int64_t pick_gap = int64_t{gap_px} * gap_px + 1;
    for (int i = 0; i < run_count_; ++i) {
      if (parent_[i] != i || area_[i] < min_area) continue;
      bool taken = false;
      for (int r = 0; r < count; ++r) taken |= roots[r] == i;
      if (taken) continue;
      const Box& b = box_[i];
      const int64_t gx = std::max({b.x - tip.x, tip.x - (b.x + b.width - 1), 0});
      const int64_t gy = std::max({b.y - tip.y, tip.y - (b.y + b.height - 1), 0});
      const int64_t g2 = gx * gx + gy * gy;
      // It must reach farther from the hand than the tip does, or it cannot be the tool's end:
      // its box's top row, at the x of the box farthest out (a corner) or nearest the centre
      // column (the bottom centre).
      const int x_out = origin.entry == Entry::kBottom
                            ? std::clamp(cx2 / 2, b.x, b.x + b.width - 1)
                            : (std::abs(2 * b.x - cx2) >= std::abs(2 * (b.x + b.width - 1) - cx2)
                                   ? b.x
                                   : b.x + b.width - 1);
      const int64_t box_reach = Reach(x_out, b.y, origin);
      // And it must lie ahead of the tip along the tool (within ~37 degrees of the line from
      // the hand corner through the tip): a bowl beyond a cut neck does, stray specks mostly not.
      const bool ahead =
          Ahead(tip, b.x + b.width / 2.0 - tip.x, b.y + b.height / 2.0 - tip.y, origin, 0.64);
      if (ahead && g2 < pick_gap && box_reach > reach) {
        pick = i;
        pick_gap = g2;
      }
    }
    if (pick < 0) break;
    roots[count++] = pick;
    int64_t joined_reach = 0;
    const Point joined_tip = FarthestOf(roots, count, origin, &joined_reach);
    if (joined_reach <= reach) {
      --count;  // its box reached farther but its pixels do not: leave it out
      break;
    }
    reach = joined_reach;
    tip = joined_tip;
  }
  return tip;
}

int Components::Pieces(int min_area, std::span<Piece> out) const {
  const int capacity = static_cast<int>(out.size());
  int count = 0;
  for (int i = 0; i < run_count_ && capacity > 0; ++i) {
    if (parent_[i] != i || area_[i] < min_area) continue;
    // Insertion into the largest-first list; equal areas stay in raster order.
    int at = count;
    while (at > 0 && out[at - 1].area < area_[i]) --at;
    if (at >= capacity) continue;
    for (int k = std::min(count, capacity - 1); k > at; --k) out[k] = out[k - 1];
    out[at] = {area_[i], box_[i], i, 0, 0};
    count = std::min(count + 1, capacity);
  }
  if (count == 0) return 0;
  int first = out[0].root;
  for (int k = 1; k < count; ++k) first = std::min(first, out[k].root);
  for (int i = first; i < run_count_; ++i) {
    const int root = parent_[i];
    for (int k = 0; k < count; ++k) {
      if (out[k].root != root) continue;
      const Run& run = runs_[i];
      const int64_t length = run.x1 - run.x0 + 1;
      out[k].sum_x += length * (run.x0 + run.x1) / 2;  // exact: length or x0 + x1 is even
      out[k].sum_y += length * run.y;
      break;
    }
  }
  return count;
}

int Components::OverlapOf(int root, const BitImage& mask, int scale) const {
  int overlap = 0;
  ForEachRun(root, [&](int x0, int x1, int y) {
    const int my = y * scale;
    if (my >= mask.height) return;
    for (int x = x0; x <= x1 && x * scale < mask.width; ++x) overlap += mask.Get(x * scale, my);
  });
  return overlap;
}

void Components::Render(const Blob& blob, const MutableImageView& out) const {
  for (int y = 0; y < out.height; ++y) std::fill_n(out.Row(y), out.width, uint8_t{0});
  if (blob.root < 0) return;
  for (int i = blob.root; i < run_count_; ++i) {
    if (parent_[i] != blob.root) continue;
    const Run& run = runs_[i];
    std::fill(out.Row(run.y) + run.x0, out.Row(run.y) + run.x1 + 1, uint8_t{1});
  }
}

}  // namespace fs::vision
