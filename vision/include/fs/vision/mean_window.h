// Running mean of the last N luma frames and the stationary mask |I - M| <= h (design §2 steps
// 1-2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fs/vision/image.h"
#include "fs/vision/status.h"

namespace fs::vision {

// Keeps a ring of the last N frames and their per-pixel sum S, so M = S / N costs one add and one
// subtract per pixel per frame whatever N is. The mask test is done in integers without dividing:
// |I - S/n| <= h  <=>  |n*I - S| <= n*h, exact for the n frames currently in the window.
class MeanWindow {
 public:
  static constexpr int kMaxN = 128;  // keeps n*255 and S inside 16 bits

  static size_t BytesNeeded(int width, int height, int n);
  [[nodiscard]] InitError Init(int width, int height, int n, Arena& arena);

  // Adds `frame` (the configured size) and drops the oldest once N frames are held.
  void Push(ImageView frame);

  // Stationary mask of `frame` against the current window: bit = 1 where |I - M| <= h.
  // `frame` is normally the one just pushed (the paper's mean includes the current frame).
  void Mask(ImageView frame, int h, const BitImage& out) const;

  // Push then Mask, row by row while the row is still in cache. Same result as the two calls.
  void PushAndMask(ImageView frame, int h, const BitImage& out);

  void Reset() {
    count_ = 0;
    head_ = 0;
  }
  int count() const { return count_; }
  bool full() const { return count_ == n_; }
  int n() const { return n_; }
  // The frame pushed `age` pushes ago (0: the newest), 0 <= age < count().
  ImageView Frame(int age) const {
    const int slot = (head_ - 1 - age + 2 * n_) % n_;
    return {ring_.data() + static_cast<size_t>(slot) * width_ * height_, width_, height_, width_};
  }
  // Per-pixel sum of the frames in the window (for tests and drawing, not the hot path).
  uint16_t Sum(int x, int y) const { return sum_[static_cast<size_t>(y) * width_ + x]; }

 private:
  // Pixels [x0, width) of row y; x0 is a multiple of 64 (where a vector path stopped).
  void PushRow(int y, const uint8_t* __restrict in, int x0 = 0);
  void MaskRow(int y, const uint8_t* __restrict in, int n, int h, uint64_t* out, int x0 = 0) const;

  int width_ = 0;
  int height_ = 0;
  int n_ = 0;
  int count_ = 0;            // frames in the window, <= n_
  int head_ = 0;             // ring slot the next frame goes to
  std::span<uint8_t> ring_;  // n_ frames of width_ x height_, packed rows
  std::span<uint16_t> sum_;  // width_ x height_
};

// Number of block x block tiles in which more than half the pixels are NOT stationary
// (seed 000's global-motion test). Edge tiles count with their real pixel count.
int CountMovingBlocks(const BitImage& stationary, int block);
inline int BlockCount(int width, int height, int block) {
  return ((width + block - 1) / block) * ((height + block - 1) / block);
}

}  // namespace fs::vision
