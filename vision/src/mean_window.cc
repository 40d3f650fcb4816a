#include "fs/vision/mean_window.h"

#include <bit>
#include <cstring>

#include "bits.h"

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

void MeanWindow::PushRow(int y, const uint8_t* in) {
  const size_t row = static_cast<size_t>(y) * width_;
  uint8_t* slot = ring_.data() + static_cast<size_t>(head_) * width_ * height_ + row;
  uint16_t* sum = sum_.data() + row;
  if (count_ == 0) {
    for (int x = 0; x < width_; ++x) sum[x] = in[x];
  } else if (count_ < n_) {
    for (int x = 0; x < width_; ++x) sum[x] = static_cast<uint16_t>(sum[x] + in[x]);
  } else {  // the slot holds the oldest frame: replace it in the sum
    for (int x = 0; x < width_; ++x) sum[x] = static_cast<uint16_t>(sum[x] + in[x] - slot[x]);
  }
  std::memcpy(slot, in, static_cast<size_t>(width_));
}

void MeanWindow::MaskRow(int y, const uint8_t* in, int n, int h, uint64_t* out) const {
  const uint16_t* sum = sum_.data() + static_cast<size_t>(y) * width_;
  const int nh = n * h;
  // Bytes first (this loop vectorises), then pack 64 at a time.
  alignas(64) uint8_t flags[kMaxWidth + 64];
  for (int x = 0; x < width_; ++x) {
    const int d = n * in[x] - sum[x];
    flags[x] = static_cast<uint8_t>((d <= nh) & (d >= -nh));
  }
  PackRow(flags, width_, out);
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

int CountMovingBlocks(const BitImage& stationary, int block) {
  const int bx_count = (stationary.width + block - 1) / block;
  // Still-pixel counts of the current band of blocks; a band is `block` rows tall.
  int still[kMaxWidth];
  int moving = 0;
  for (int y0 = 0; y0 < stationary.height; y0 += block) {
    const int y1 = y0 + block < stationary.height ? y0 + block : stationary.height;
    for (int b = 0; b < bx_count; ++b) still[b] = 0;
    for (int y = y0; y < y1; ++y) {
      const uint64_t* row = stationary.Row(y);
      for (int b = 0; b < bx_count; ++b) {
        const int x0 = b * block;
        const int x1 = x0 + block < stationary.width ? x0 + block : stationary.width;
        still[b] += PopcountRange(row, x0, x1);
      }
    }
    for (int b = 0; b < bx_count; ++b) {
      const int x0 = b * block;
      const int x1 = x0 + block < stationary.width ? x0 + block : stationary.width;
      const int pixels = (x1 - x0) * (y1 - y0);
      if (2 * (pixels - still[b]) > pixels) ++moving;
    }
  }
  return moving;
}

}  // namespace fs::vision
