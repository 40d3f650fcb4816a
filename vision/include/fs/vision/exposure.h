// Undoing the camera's exposure changes before the stationary test (design §2 step 1, extended).
//
// |I - M| <= h assumes that a pixel seeing the same thing keeps its value. Auto exposure and gain
// break that: when the scene's brightness changes (the hand turns from a white plate to a dark
// table), every pixel is re-scaled, the held tool by as much as the world, and the tool fails
// the test for a whole window. The gain g of this frame against the window's mean is measured
// where the world cannot fool it: on the pixels the tracker found to be the tool on the previous
// frame (its opened mask), sampled on a grid, as the median of log2(I / M). (Over the whole frame
// the world's own ratios win: on a checkerboard the white squares against a grey mean make the
// biggest peak.) When |g - 1| is more than kMinStep, the frame is divided by g (one table
// look-up per pixel, into a scratch frame) before it enters the window. A steady exposure costs
// the sampling only; no tool yet, no estimate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fs/vision/image.h"
#include "fs/vision/mean_window.h"
#include "fs/vision/status.h"

namespace fs::vision {

class ExposureCompensator {
 public:
  static constexpr int kStride = 8;       // grid step of the samples, pixels
  static constexpr int kMinSamples = 48;  // fewer tool samples: no estimate
  static constexpr int kBins = 48;        // log2 ratio histogram over +-0.75 octave
  static constexpr int kQ = 256;          // log2 in Q8 fixed point
  static constexpr int kBinQ = 8;  // Q8 per bin: 1/32 octave (2.2 %); 48 bins = +-0.75 octave
  static constexpr double kMinStep = 0.05;  // smaller gain changes are left alone (h is ~9 %)
  // The tool's pixels share one gain: at least this share of the samples must lie within a bin
  // of the median, or the mask holds world as well and there is no estimate.
  static constexpr double kMinAgreement = 0.5;

  static size_t BytesNeeded(int width, int height);
  [[nodiscard]] InitError Init(int width, int height, Arena& arena);

  // The frame to push: `luma` itself, or it divided by the estimated gain (valid until the next
  // call). `window` must not yet hold `luma`; `tool` is the previous frame's tool mask (nullptr:
  // none, no estimate).
  ImageView Apply(ImageView luma, const MeanWindow& window, const BitImage* tool);

  double gain() const { return gain_; }             // the last estimate (1 when none)
  int64_t corrected() const { return corrected_; }  // frames divided so far

 private:
  double EstimateGain(ImageView luma, const MeanWindow& window, const BitImage& tool) const;

  int width_ = 0;
  int height_ = 0;
  double gain_ = 1.0;
  int64_t corrected_ = 0;
  int16_t log2_q8_[256] = {};  // log2(v) in Q8; v = 0 maps to 0 and is never sampled
  std::span<uint8_t> scratch_;
};

}  // namespace fs::vision
