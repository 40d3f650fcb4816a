#include "fs/vision/support_map.h"

#include <algorithm>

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

// Eight byte-wise pixel counts of a 64-pixel word (each byte 0..8), SWAR: the cells of a row
// are its bytes, so one word gives eight cells' counts without a popcount per byte.
inline uint64_t ByteCounts(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  return (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
}

}  // namespace

void SupportMap::Update(const BitImage& mask) {
  if (frames_ < kTauFrames) ++frames_;
  // A cumulative mean until kTauFrames, then the average: a step of (target - s) / frames_,
  // by a multiply with the reciprocal (Q16) rather than a divide per cell.
  const int64_t reciprocal = (int64_t{1} << 16) / frames_;
  for (int cy = 0; cy < cells_y_; ++cy) {
    const int y0 = cy * kCell;
    const int y1 = std::min(height_, y0 + kCell);
    uint16_t* row = support_.data() + static_cast<size_t>(cy) * cells_x_;
    for (int word = 0; word < mask.words_per_row; ++word) {
      uint64_t counts = 0;  // eight cells, at most 64 each: no carry between bytes
      for (int y = y0; y < y1; ++y) counts += ByteCounts(mask.Row(y)[word]);
      const int cells = std::min(8, cells_x_ - word * 8);
      for (int b = 0; b < cells; ++b) {
        const int covered = static_cast<int>((counts >> (b * 8)) & 0xff);
        const int32_t target = covered >= kMinCellPixels ? kFull : 0;
        uint16_t& s = row[word * 8 + b];
        s = static_cast<uint16_t>(s + ((target - s) * reciprocal) / (int64_t{1} << 16));
      }
    }
  }
}

void SupportMap::Apply(const BitImage& mask) const {
  // Locals, not members: a store through the mask's uint64_t words may otherwise alias the
  // span's size and force reloads on every pixel word.
  const int n = mask.words_per_row;
  uint64_t* const words = mask.words;
  const uint16_t* const support = support_.data();
  uint64_t keep[BitImage::WordsPerRow(kMaxWidth)];
  for (int cy = 0; cy < cells_y_; ++cy) {
    const uint16_t* row = support + static_cast<size_t>(cy) * cells_x_;
    for (int word = 0; word < n; ++word) {
      uint64_t k = 0;
      const int cells = std::min(8, cells_x_ - word * 8);
      for (int b = 0; b < cells; ++b) {
        const uint64_t on = row[word * 8 + b] >= kSupported ? 0xff : 0;
        k |= on << (b * 8);
      }
      keep[word] = k;
    }
    const int y1 = std::min(height_, (cy + 1) * kCell);
    for (int y = cy * kCell; y < y1; ++y) {
      uint64_t* r = words + static_cast<ptrdiff_t>(y) * n;
      for (int word = 0; word < n; ++word) r[word] &= keep[word];
    }
  }
}

}  // namespace fs::vision
