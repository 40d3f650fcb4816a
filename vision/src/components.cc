#include "fs/vision/components.h"

#include <algorithm>
#include <bit>

#include "bits.h"

namespace fs::vision {
namespace {

// At most one run per two pixels in a row.
size_t MaxRuns(int width, int height) { return static_cast<size_t>((width + 1) / 2) * height; }

}  // namespace

size_t Components::BytesNeeded(int width, int height) {
  const size_t runs = MaxRuns(width, height);
  return Arena::Need<Run>(runs) + 2 * Arena::Need<int32_t>(runs) + Arena::Need<Box>(runs) +
         Arena::Need<int32_t>(static_cast<size_t>(height) + 1);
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
  for (int i = 0; i < n; ++i) {
    const int root = Find(i);
    parent_[i] = root;  // flat from here on: Render and FarthestFromCorner read parent_ directly
    const Run& run = runs_[i];
    const int length = run.x1 - run.x0 + 1;
    if (root == i) {
      ++components;
      area_[i] = length;
      box_[i] = {run.x0, run.y, length, 1};
    } else {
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

Point Components::FarthestFromCorner(const Blob& blob, Hand hand) const {
  Point tip;
  if (blob.root < 0) return tip;
  const int cx = hand == Hand::kRight ? width_ - 1 : 0;
  const int cy = height_ - 1;
  int64_t best = -1;
  for (int i = blob.root; i < run_count_; ++i) {
    if (parent_[i] != blob.root) continue;
    const Run& run = runs_[i];
    // Within a run the farthest pixel is an end; x0 wins a tie (it comes first in raster order).
    const int dx0 = run.x0 - cx;
    const int dx1 = run.x1 - cx;
    const int x = dx0 * dx0 >= dx1 * dx1 ? run.x0 : run.x1;
    const int64_t dx = x - cx;
    const int64_t dy = run.y - cy;
    const int64_t d = dx * dx + dy * dy;
    if (d > best) {
      best = d;
      tip = {x, run.y};
    }
  }
  return tip;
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
