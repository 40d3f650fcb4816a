#include "fs/vision/mean_window.h"

#include <algorithm>
#include <cstring>

#include "bits.h"
#include "fs/base/vector_clones.h"

namespace fs::vision {

size_t MeanWindow::BytesNeeded(int width, int height, int n) {
  const size_t pixels = static_cast<size_t>(width) * height;
  return Arena::Need<uint8_t>(pixels * n) + Arena::Need<uint16_t>(pixels);
}

InitError MeanWindow::Init(int width, int height, int n, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  if (n < 1 || n > kMaxN) return InitError::kBadParameter;
  const size_t pixels = static_cast<size_t>(width) * height;
  ring_ = arena.Take<uint8_t>(pixels * n);
  sum_ = arena.Take<uint16_t>(pixels);
  if (arena.failed()) return InitError::kArenaTooSmall;
  width_ = width;
  height_ = height;
  n_ = n;
  Reset();
  return InitError::kNone;
}

FS_VECTOR_CLONES void MeanWindow::PushRow(int y, const uint8_t* __restrict in) {
  const size_t row = static_cast<size_t>(y) * width_;
  uint8_t* __restrict slot = ring_.data() + static_cast<size_t>(head_) * width_ * height_ + row;
  uint16_t* __restrict sum = sum_.data() + row;
  const int width = width_;  // a local: byte stores could alias the member and stop vectorising
  // One pass per row: update the sum and overwrite the oldest frame's row with the new one.
  if (count_ == 0) {
    for (int x = 0; x < width; ++x) {
      sum[x] = in[x];
      slot[x] = in[x];
    }
  } else if (count_ < n_) {
    for (int x = 0; x < width; ++x) {
      sum[x] = static_cast<uint16_t>(sum[x] + in[x]);
      slot[x] = in[x];
    }
  } else {  // the slot holds the oldest frame: swap it out of the sum
    for (int x = 0; x < width; ++x) {
      sum[x] = static_cast<uint16_t>(sum[x] + in[x] - slot[x]);
      slot[x] = in[x];
    }
  }
}

FS_VECTOR_CLONES void MeanWindow::MaskRow(int y, const uint8_t* __restrict in, int n, int h,
                                          uint64_t* out) const {
  const uint16_t* __restrict sum = sum_.data() + static_cast<size_t>(y) * width_;
  // 16-bit lanes: n * 255 <= 32640 fits int16, so |n*I - S| = max - min never overflows.
  const int16_t n16 = static_cast<int16_t>(n);
  const int16_t nh = static_cast<int16_t>(std::min(n * h, 32767));
  // Bytes first (this loop vectorises), then pack 64 at a time.
  alignas(64) uint8_t flags[kMaxWidth + 64];
  const int width = width_;
  for (int x = 0; x < width; ++x) {
    const int16_t a = static_cast<int16_t>(n16 * in[x]);
    const int16_t s = static_cast<int16_t>(sum[x]);
    const int16_t d = static_cast<int16_t>(std::max(a, s) - std::min(a, s));
    flags[x] = static_cast<uint8_t>(d <= nh);
  }
  PackRow(flags, width, out);
}

void MeanWindow::Push(ImageView frame) {
  for (int y = 0; y < height_; ++y) PushRow(y, frame.Row(y));
  head_ = head_ + 1 == n_ ? 0 : head_ + 1;
  if (count_ < n_) ++count_;
}

void MeanWindow::Mask(ImageView frame, int h, const BitImage& out) const {
  const int n = count_ == 0 ? 1 : count_;
  for (int y = 0; y < height_; ++y) MaskRow(y, frame.Row(y), n, h, out.Row(y));
}

void MeanWindow::PushAndMask(ImageView frame, int h, const BitImage& out) {
  // The mask compares against the window that already includes this frame.
  const int after = count_ < n_ ? count_ + 1 : n_;
  for (int y = 0; y < height_; ++y) {
    PushRow(y, frame.Row(y));
    MaskRow(y, frame.Row(y), after, h, out.Row(y));
  }
  head_ = head_ + 1 == n_ ? 0 : head_ + 1;
  count_ = after;
}

namespace {

// Tiles of a width that is a multiple of 8 start on byte boundaries of the packed rows. Then the
// count is SWAR: per-byte popcounts of a word (8 lanes), accumulated down the band in 16-bit
// lanes, and summed per tile at the end of the band. About 13 word operations per 64 pixels.
FS_VECTOR_CLONES int CountMovingBlocksByteAligned(const BitImage& stationary, int block) {
  const int words = stationary.words_per_row;
  const int bytes_per_row = (stationary.width + 7) / 8;
  const int bytes_per_tile = block / 8;
  uint64_t even[kMaxWidth / 64 + 1];  // 16-bit lanes: still pixels of bytes 0, 2, 4, 6
  uint64_t odd[kMaxWidth / 64 + 1];   // bytes 1, 3, 5, 7
  int moving = 0;
  for (int y0 = 0; y0 < stationary.height; y0 += block) {
    const int y1 = std::min(y0 + block, stationary.height);
    for (int w = 0; w < words; ++w) even[w] = odd[w] = 0;
    for (int y = y0; y < y1; ++y) {
      const uint64_t* row = stationary.Row(y);
      for (int w = 0; w < words; ++w) {
        uint64_t x = row[w];
        x = x - ((x >> 1) & 0x5555555555555555ULL);
        x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
        x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;  // popcount of each byte
        even[w] += x & 0x00FF00FF00FF00FFULL;
        odd[w] += (x >> 8) & 0x00FF00FF00FF00FFULL;
      }
    }
    for (int x0 = 0, byte = 0; x0 < stationary.width; x0 += block) {
      const int x1 = std::min(x0 + block, stationary.width);
      int still = 0;
      for (int b = 0; b < bytes_per_tile && byte < bytes_per_row; ++b, ++byte) {
        const uint64_t lanes = (byte & 1) ? odd[byte >> 3] : even[byte >> 3];
        still += static_cast<int>((lanes >> (16 * ((byte & 7) >> 1))) & 0xFFFF);
      }
      const int pixels = (x1 - x0) * (y1 - y0);
      if (2 * (pixels - still) > pixels) ++moving;
    }
  }
  return moving;
}

}  // namespace

int CountMovingBlocks(const BitImage& stationary, int block) {
  if (block % 8 == 0 && block <= 8 * 255) return CountMovingBlocksByteAligned(stationary, block);
  const int bx_count = (stationary.width + block - 1) / block;
  // Still-pixel counts of the current band of tiles; a band is `block` rows tall.
  int still[kMaxWidth];
  int moving = 0;
  for (int y0 = 0; y0 < stationary.height; y0 += block) {
    const int y1 = std::min(y0 + block, stationary.height);
    for (int b = 0; b < bx_count; ++b) still[b] = 0;
    for (int y = y0; y < y1; ++y) {
      const uint64_t* row = stationary.Row(y);
      for (int b = 0; b < bx_count; ++b) {
        still[b] += PopcountRange(row, b * block, std::min((b + 1) * block, stationary.width));
      }
    }
    for (int b = 0; b < bx_count; ++b) {
      const int x0 = b * block;
      const int x1 = std::min(x0 + block, stationary.width);
      const int pixels = (x1 - x0) * (y1 - y0);
      if (2 * (pixels - still[b]) > pixels) ++moving;
    }
  }
  return moving;
}

}  // namespace fs::vision
