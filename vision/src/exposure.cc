#include "fs/vision/exposure.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace fs::vision {

size_t ExposureCompensator::BytesNeeded(int width, int height) {
  return Arena::Need<uint8_t>(static_cast<size_t>(width) * height);
}

InitError ExposureCompensator::Init(int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  width_ = width;
  height_ = height;
  gain_ = 1.0;
  corrected_ = 0;
  for (int v = 1; v < 256; ++v) {
    log2_q8_[v] = static_cast<int16_t>(std::lround(std::log2(static_cast<double>(v)) * kQ));
  }
  scratch_ = arena.Take<uint8_t>(static_cast<size_t>(width) * height);
  return arena.failed() ? InitError::kArenaTooSmall : InitError::kNone;
}

double ExposureCompensator::EstimateGain(ImageView luma, const MeanWindow& window,
                                         const BitImage& tool) const {
  const int n = window.count();
  if (n == 0) return 1.0;
  // M = S / n by a reciprocal, rounded (S <= 255 * n).
  const uint32_t reciprocal = (1u << 16) / static_cast<uint32_t>(n) + 1;
  int hist[kBins] = {};
  int64_t sum_q[kBins] = {};
  int samples = 0;
  // Only the tool's pixels are visited: per row, the mask's words at grid columns x = 8k + 4.
  constexpr uint64_t kGrid = 0x1010101010101010ULL;
  static_assert(kStride == 8, "the grid is bit 4 of each byte of a mask word");
  for (int y = kStride / 2; y < height_; y += kStride) {
    const uint8_t* row = luma.Row(y);
    const uint64_t* bits = tool.Row(y);
    for (int w = 0; w < tool.words_per_row; ++w) {
      for (uint64_t on = bits[w] & kGrid; on != 0; on &= on - 1) {
        const int x = w * 64 + std::countr_zero(on);
        const int i = row[x];
        const int m = static_cast<int>((window.Sum(x, y) * reciprocal + (1u << 15)) >> 16);
        // Clipped or nearly black pixels carry no ratio.
        if (i < 12 || i > 243 || m < 12 || m > 243) continue;
        const int r = log2_q8_[i] - log2_q8_[m] + kBins / 2 * kBinQ;  // >= 0 inside the range
        if (r < 0 || r >= kBins * kBinQ) continue;
        ++hist[r / kBinQ];
        sum_q[r / kBinQ] += r - kBins / 2 * kBinQ;
        ++samples;
      }
    }
  }
  if (samples < kMinSamples) return 1.0;
  // The median bin, then the mean ratio over it and its neighbours.
  int best = 0;
  for (int seen = 0; best < kBins; ++best) {
    seen += hist[best];
    if (2 * seen >= samples) break;
  }
  int64_t count = 0;
  int64_t sum = 0;
  for (int b = std::max(0, best - 1); b <= std::min(kBins - 1, best + 1); ++b) {
    count += hist[b];
    sum += sum_q[b];
  }
  if (count < kMinAgreement * samples) return 1.0;
  return std::exp2(static_cast<double>(sum) / static_cast<double>(count) / kQ);
}

ImageView ExposureCompensator::Apply(ImageView luma, const MeanWindow& window,
                                     const BitImage* tool) {
  gain_ = tool != nullptr ? EstimateGain(luma, window, *tool) : 1.0;
  if (std::abs(gain_ - 1.0) < kMinStep) {
    gain_ = 1.0;
    return luma;
  }
  uint8_t table[256];
  for (int v = 0; v < 256; ++v) {
    table[v] = static_cast<uint8_t>(std::min(255L, std::lround(v / gain_)));
  }
  for (int y = 0; y < height_; ++y) {
    const uint8_t* in = luma.Row(y);
    uint8_t* out = scratch_.data() + static_cast<size_t>(y) * width_;
    for (int x = 0; x < width_; ++x) out[x] = table[in[x]];
  }
  ++corrected_;
  return {scratch_.data(), width_, height_, width_};
}

}  // namespace fs::vision
