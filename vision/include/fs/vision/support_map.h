// Where the tool has been for seconds, not ten frames (design §2 step 4, extended).
//
// The mean-frame test calls "stationary" whatever did not change over the window. The held tool
// passes it on every frame; so does a plain region of the world (a white plate, a steel sink)
// while the hand drifts slowly over it, for as long as it lasts — long enough to join the tool
// blob and carry the tip away. The support map tells them apart by time: per 8 x 8 cell, an
// exponential average (time constant kTauFrames, a cumulative mean until then) of "the opened
// mask covers at least kMinCellPixels of this cell", updated only on frames whose background
// moved (on a still frame everything is stationary and nothing is learnt). A cell is supported
// when it was covered on at least half of the recent moving frames: the tool's cells are covered
// on every one, a passing plain region's on a few. Masking the opened image with the supported
// cells keeps the blob, and the tip, on the tool.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fs/vision/image.h"
#include "fs/vision/status.h"

namespace fs::vision {

class SupportMap {
 public:
  static constexpr int kCell = 8;               // pixels; one byte of a packed row
  static constexpr int kMinCellPixels = 8;      // of 64: a tine crossing a cell counts
  static constexpr int kTauFrames = 64;         // ~2 s at 30 fps
  static constexpr uint16_t kFull = 1u << 15;   // support 1.0
  static constexpr uint16_t kSupported = kFull / 2;

  static size_t BytesNeeded(int width, int height);
  [[nodiscard]] InitError Init(int width, int height, Arena& arena);

  // One moving frame's opened mask.
  void Update(const BitImage& mask);
  // Clears the pixels of `mask` in cells that are not supported.
  void Apply(const BitImage& mask) const;
  void Reset();

  int frames() const { return frames_; }  // moving frames learnt from (saturates at kTauFrames)
  int cells_x() const { return cells_x_; }
  int cells_y() const { return cells_y_; }
  // 0..kFull for the cell holding pixel (x, y).
  uint16_t SupportAt(int x, int y) const {
    return support_[static_cast<size_t>(y / kCell) * cells_x_ + x / kCell];
  }

 private:
  int width_ = 0;
  int height_ = 0;
  int cells_x_ = 0;
  int cells_y_ = 0;
  int frames_ = 0;
  std::span<uint16_t> support_;
};

}  // namespace fs::vision
