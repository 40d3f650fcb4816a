#include "fs/vision/support_map.h"

#include <algorithm>
#include <cstring>

#include "bits.h"
#include "fs/base/vector_clones.h"

namespace fs::vision {

size_t SupportMap::BytesNeeded(int width, int height) {
  const size_t cells =
      static_cast<size_t>((width + kCell - 1) / kCell) * ((height + kCell - 1) / kCell);
  return Arena::Need<uint16_t>(cells);
}

InitError SupportMap::Init(int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  width_ = width;
  height_ = height;
  cells_x_ = (width + kCell - 1) / kCell;
  cells_y_ = (height + kCell - 1) / kCell;
  support_ = arena.Take<uint16_t>(static_cast<size_t>(cells_x_) * cells_y_);
  if (arena.failed()) return InitError::kArenaTooSmall;
  Reset();
  return InitError::kNone;
}

void SupportMap::Reset() {
  std::fill(support_.begin(), support_.end(), uint16_t{0});
  frames_ = 0;
}

namespace {

// Cells per row at most, rounded up to whole pairs of words.
constexpr int kMaxCellsX = (BitImage::WordsPerRow(kMaxWidth) + 1) / 2 * 16;

}  // namespace

FS_VECTOR_CLONES void SupportMap::Update(const BitImage& mask) {
  if (frames_ < kTauFrames) ++frames_;
  // A cumulative mean until kTauFrames, then the average: a step of (target - s) / frames_,
  // by a multiply with the reciprocal (Q16) rather than a divide per cell. From the second frame
  // on the reciprocal is at most 2^15, so the product fits 32 bits and the cell loop vectorises;
  // on the first the step is the whole way, s = target.
  const int32_t reciprocal = (int32_t{1} << 16) / frames_;
  const int n = mask.words_per_row;
  const int cells_x = cells_x_;  // locals: the stores could alias the members
  // The cells' pixel counts of a cell row, cell c at byte c (a byte of a packed row is a cell's
  // row); zeroed once so the compiler sees every byte written.
  alignas(16) uint8_t counts[kMaxCellsX] = {};
  for (int cy = 0; cy < cells_y_; ++cy) {
    const int y0 = cy * kCell;
    const int y1 = std::min(height_, y0 + kCell);
    int word = 0;
    for (; word + 2 <= n; word += 2) {
      Pair sum = Splat(0);  // at most 64 a byte: no carry between bytes
      for (int y = y0; y < y1; ++y) sum += ByteCounts(LoadPair(mask.Row(y) + word));
      std::memcpy(counts + 8 * word, &sum, sizeof sum);
    }
    if (word < n) {
      uint64_t sum = 0;
      for (int y = y0; y < y1; ++y) sum += ByteCounts(mask.Row(y)[word]);
      std::memcpy(counts + 8 * word, &sum, sizeof sum);
    }
    uint16_t* __restrict row = support_.data() + static_cast<size_t>(cy) * cells_x;
    if (frames_ == 1) {
      for (int c = 0; c < cells_x; ++c) row[c] = counts[c] >= kMinCellPixels ? kFull : 0;
      continue;
    }
    for (int c = 0; c < cells_x; ++c) {
      const int32_t target = counts[c] >= kMinCellPixels ? kFull : 0;
      const int32_t s = row[c];
      row[c] = static_cast<uint16_t>(s + (target - s) * reciprocal / (int32_t{1} << 16));
    }
  }
}

FS_VECTOR_CLONES void SupportMap::Apply(const BitImage& mask) const {
  // Locals, not members: a store through the mask's uint64_t words may otherwise alias the
  // span's size and force reloads on every pixel word.
  const int n = mask.words_per_row;
  uint64_t* const words = mask.words;
  const uint16_t* const support = support_.data();
  const int cells_x = cells_x_;
  // Per cell row, a byte per cell: 0xff where supported; the bytes past the last cell are 0.
  alignas(16) uint8_t keep_bytes[kMaxCellsX] = {};
  uint64_t keep[BitImage::WordsPerRow(kMaxWidth)];
  for (int cy = 0; cy < cells_y_; ++cy) {
    const uint16_t* __restrict row = support + static_cast<size_t>(cy) * cells_x;
    for (int c = 0; c < cells_x; ++c) keep_bytes[c] = row[c] >= kSupported ? 0xff : 0;
    std::memcpy(keep, keep_bytes, sizeof(uint64_t) * static_cast<size_t>(n));
    const int y1 = std::min(height_, (cy + 1) * kCell);
    for (int y = cy * kCell; y < y1; ++y) {
      uint64_t* r = words + static_cast<ptrdiff_t>(y) * n;
      int w = 0;
      for (; w + 2 <= n; w += 2) StorePair(r + w, LoadPair(r + w) & LoadPair(keep + w));
      if (w < n) r[w] &= keep[w];
    }
  }
}

}  // namespace fs::vision
