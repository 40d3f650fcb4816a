#include "fs/vision/support_map.h"

#include <algorithm>
#include <bit>

namespace fs::vision {

size_t SupportMap::BytesNeeded(int width, int height) {
  const size_t cells =
      static_cast<size_t>((width + kCell - 1) / kCell) * ((height + kCell - 1) / kCell);
  return Arena::Need<uint16_t>(cells);
}

InitError SupportMap::Init(int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0) return InitError::kBadSize;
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

void SupportMap::Update(const BitImage& mask) {
  if (frames_ < kTauFrames) ++frames_;
  const int32_t divisor = frames_;  // a cumulative mean until kTauFrames, then the average
  for (int cy = 0; cy < cells_y_; ++cy) {
    const int y0 = cy * kCell;
    const int y1 = std::min(height_, y0 + kCell);
    uint16_t* row = support_.data() + static_cast<size_t>(cy) * cells_x_;
    for (int cx = 0; cx < cells_x_; ++cx) {
      // The cell is byte cx % 8 of word cx / 8 on each of its rows.
      const int word = cx / 8;
      const int shift = (cx % 8) * 8;
      int covered = 0;
      for (int y = y0; y < y1; ++y) {
        covered += std::popcount(static_cast<uint8_t>(mask.Row(y)[word] >> shift));
      }
      const int32_t target = covered >= kMinCellPixels ? kFull : 0;
      row[cx] = static_cast<uint16_t>(row[cx] + (target - row[cx]) / divisor);
    }
  }
}

void SupportMap::Apply(const BitImage& mask) const {
  for (int cy = 0; cy < cells_y_; ++cy) {
    const uint16_t* row = support_.data() + static_cast<size_t>(cy) * cells_x_;
    const int y0 = cy * kCell;
    const int y1 = std::min(height_, y0 + kCell);
    for (int word = 0; word < mask.words_per_row; ++word) {
      uint64_t keep = 0;
      for (int b = 0; b < 8; ++b) {
        const int cx = word * 8 + b;
        if (cx < cells_x_ && row[cx] >= kSupported) keep |= uint64_t{0xff} << (b * 8);
      }
      for (int y = y0; y < y1; ++y) mask.Row(y)[word] &= keep;
    }
  }
}

}  // namespace fs::vision
