#include "fs/vision/mean_window.h"

#include <algorithm>
#include <cstring>

#include "bits.h"
#include "fs/base/vector_clones.h"

#if defined(__aarch64__)
#include <arm_neon.h>
#elif defined(__x86_64__)
#include <emmintrin.h>
#endif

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

FS_VECTOR_CLONES void MeanWindow::PushRow(int y, const uint8_t* __restrict in, int x0) {
  const size_t row = static_cast<size_t>(y) * width_;
  uint8_t* __restrict slot = ring_.data() + static_cast<size_t>(head_) * width_ * height_ + row;
  uint16_t* __restrict sum = sum_.data() + row;
  const int width = width_;  // a local: byte stores could alias the member and stop vectorising
  // One pass per row: update the sum and overwrite the oldest frame's row with the new one.
  if (count_ == 0) {
    for (int x = x0; x < width; ++x) {
      sum[x] = in[x];
      slot[x] = in[x];
    }
  } else if (count_ < n_) {
    for (int x = x0; x < width; ++x) {
      sum[x] = static_cast<uint16_t>(sum[x] + in[x]);
      slot[x] = in[x];
    }
  } else {  // the slot holds the oldest frame: swap it out of the sum
    for (int x = x0; x < width; ++x) {
      sum[x] = static_cast<uint16_t>(sum[x] + in[x] - slot[x]);
      slot[x] = in[x];
    }
  }
}

FS_VECTOR_CLONES void MeanWindow::MaskRow(int y, const uint8_t* __restrict in, int n, int h,
                                          uint64_t* out, int x0) const {
  const uint16_t* __restrict sum = sum_.data() + static_cast<size_t>(y) * width_;
  // 16-bit lanes: n * 255 <= 32640 fits int16, so |n*I - S| = max - min never overflows.
  const int16_t n16 = static_cast<int16_t>(n);
  const int16_t nh = static_cast<int16_t>(std::min(n * h, 32767));
  // Bytes first (this loop vectorises), then pack 64 at a time.
  alignas(64) uint8_t flags[kMaxWidth + 64];
  const int width = width_;
  for (int x = x0; x < width; ++x) {
    const int16_t a = static_cast<int16_t>(n16 * in[x]);
    const int16_t s = static_cast<int16_t>(sum[x]);
    const int16_t d = static_cast<int16_t>(std::max(a, s) - std::min(a, s));
    flags[x] = static_cast<uint8_t>(d <= nh);
  }
  PackRow(flags + x0, width - x0, out + x0 / 64);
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

#if defined(__aarch64__) || defined(__x86_64__)
namespace {

// What a row's push does to the sum: the window was empty, is still filling, or is full (the
// slot holds the oldest frame, which leaves the sum).
enum class Fill { kFirst, kGrowing, kFull };

#if defined(__aarch64__)
// PushRow and MaskRow of one row in one pass, 64 pixels a step, in NEON: the new sum stays in
// registers for the mask test, and the 0/1 flags become bits without a byte array. The rule is
// MaskRow's: 16-bit lanes, d = |n*I - S| <= 32640, so the unsigned difference read as signed is
// d, compared with the same int16 n*h. Bits: each flag byte (0xFF or 0) keeps the bit of its
// place in its byte (1, 2, ... 128); three pairwise adds sum 8 bytes into 1 without carries,
// giving the LSB-first word of bits.h. Returns the pixels done (a multiple of 64); the caller
// does the rest with the scalar rows.
template <Fill kFill>
int PushAndMaskRowVector(const uint8_t* __restrict in, uint8_t* __restrict slot,
                         uint16_t* __restrict sum, int width, int n, int16_t nh,
                         uint64_t* __restrict out) {
  static constexpr uint8_t kWeights[16] = {1, 2, 4, 8, 16, 32, 64, 128,
                                           1, 2, 4, 8, 16, 32, 64, 128};
  const uint8x16_t weights = vld1q_u8(kWeights);
  const uint8x16_t n8 = vdupq_n_u8(static_cast<uint8_t>(n));  // n <= kMaxN = 128
  const int16x8_t limit = vdupq_n_s16(nh);
  int x = 0;
  for (; x + 64 <= width; x += 64) {
    uint8x16_t flags[4];
    for (int j = 0; j < 4; ++j) {
      const int at = x + 16 * j;
      const uint8x16_t pixels = vld1q_u8(in + at);
      uint16x8_t lo;
      uint16x8_t hi;
      if constexpr (kFill == Fill::kFirst) {
        lo = vmovl_u8(vget_low_u8(pixels));
        hi = vmovl_high_u8(pixels);
      } else {
        lo = vaddw_u8(vld1q_u16(sum + at), vget_low_u8(pixels));
        hi = vaddw_high_u8(vld1q_u16(sum + at + 8), pixels);
        if constexpr (kFill == Fill::kFull) {
          const uint8x16_t oldest = vld1q_u8(slot + at);
          lo = vsubw_u8(lo, vget_low_u8(oldest));
          hi = vsubw_high_u8(hi, oldest);
        }
      }
      vst1q_u16(sum + at, lo);
      vst1q_u16(sum + at + 8, hi);
      vst1q_u8(slot + at, pixels);
      const uint16x8_t d_lo = vabdq_u16(vmull_u8(vget_low_u8(pixels), vget_low_u8(n8)), lo);
      const uint16x8_t d_hi = vabdq_u16(vmull_high_u8(pixels, n8), hi);
      const uint16x8_t still_lo = vcleq_s16(vreinterpretq_s16_u16(d_lo), limit);
      const uint16x8_t still_hi = vcleq_s16(vreinterpretq_s16_u16(d_hi), limit);
      flags[j] = vandq_u8(vuzp1q_u8(vreinterpretq_u8_u16(still_lo), vreinterpretq_u8_u16(still_hi)),
                          weights);
    }
    const uint8x16_t quarters =
        vpaddq_u8(vpaddq_u8(flags[0], flags[1]), vpaddq_u8(flags[2], flags[3]));
    out[x / 64] = vgetq_lane_u64(vreinterpretq_u64_u8(vpaddq_u8(quarters, quarters)), 0);
  }
  return x;
}
#else
// The same pass in SSE2 (the x86-64-v3 clone takes the same intrinsics, VEX-encoded): signed
// 16-bit max - min is d (both sides are in [0, 32640]), and a byte move-mask packs 16 flags.
template <Fill kFill>
FS_VECTOR_CLONES int PushAndMaskRowVector(const uint8_t* __restrict in, uint8_t* __restrict slot,
                                          uint16_t* __restrict sum, int width, int n, int16_t nh,
                                          uint64_t* __restrict out) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i n16 = _mm_set1_epi16(static_cast<int16_t>(n));
  const __m128i limit = _mm_set1_epi16(nh);
  const auto load = [](const void* p) { return _mm_loadu_si128(static_cast<const __m128i*>(p)); };
  const auto store = [](void* p, __m128i v) { _mm_storeu_si128(static_cast<__m128i*>(p), v); };
  int x = 0;
  for (; x + 64 <= width; x += 64) {
    uint64_t word = 0;
    for (int j = 0; j < 4; ++j) {
      const int at = x + 16 * j;
      const __m128i pixels = load(in + at);
      const __m128i p_lo = _mm_unpacklo_epi8(pixels, zero);
      const __m128i p_hi = _mm_unpackhi_epi8(pixels, zero);
      __m128i lo = p_lo;
      __m128i hi = p_hi;
      if constexpr (kFill != Fill::kFirst) {
        lo = _mm_add_epi16(load(sum + at), p_lo);
        hi = _mm_add_epi16(load(sum + at + 8), p_hi);
        if constexpr (kFill == Fill::kFull) {
          const __m128i oldest = load(slot + at);
          lo = _mm_sub_epi16(lo, _mm_unpacklo_epi8(oldest, zero));
          hi = _mm_sub_epi16(hi, _mm_unpackhi_epi8(oldest, zero));
        }
      }
      store(sum + at, lo);
      store(sum + at + 8, hi);
      store(slot + at, pixels);
      const __m128i a_lo = _mm_mullo_epi16(p_lo, n16);
      const __m128i a_hi = _mm_mullo_epi16(p_hi, n16);
      const __m128i d_lo = _mm_sub_epi16(_mm_max_epi16(a_lo, lo), _mm_min_epi16(a_lo, lo));
      const __m128i d_hi = _mm_sub_epi16(_mm_max_epi16(a_hi, hi), _mm_min_epi16(a_hi, hi));
      const __m128i moving =
          _mm_packs_epi16(_mm_cmpgt_epi16(d_lo, limit), _mm_cmpgt_epi16(d_hi, limit));
      const auto still = static_cast<uint64_t>(~_mm_movemask_epi8(moving) & 0xFFFF);
      word |= still << (16 * j);
    }
    out[x / 64] = word;
  }
  return x;
}
#endif

}  // namespace
#endif

void MeanWindow::PushAndMask(ImageView frame, int h, const BitImage& out) {
  // The mask compares against the window that already includes this frame.
  const int after = count_ < n_ ? count_ + 1 : n_;
#if defined(__aarch64__) || defined(__x86_64__)
  // The auto-vectorised rows cost about 3.7 aarch64 instructions a pixel (two passes, a flag
  // byte array, multiply packing); this one pass about 1.2. The pixels past the last whole 64
  // (odd widths) go through the scalar rows, which read the sum this pass left.
  const int16_t nh = static_cast<int16_t>(std::min(after * h, 32767));
  const size_t plane = static_cast<size_t>(width_) * height_;
  for (int y = 0; y < height_; ++y) {
    const size_t row = static_cast<size_t>(y) * width_;
    const uint8_t* in = frame.Row(y);
    uint8_t* slot = ring_.data() + static_cast<size_t>(head_) * plane + row;
    uint16_t* sum = sum_.data() + row;
    uint64_t* bits = out.Row(y);
    int done = 0;
    if (count_ == 0) {
      done = PushAndMaskRowVector<Fill::kFirst>(in, slot, sum, width_, after, nh, bits);
    } else if (count_ < n_) {
      done = PushAndMaskRowVector<Fill::kGrowing>(in, slot, sum, width_, after, nh, bits);
    } else {
      done = PushAndMaskRowVector<Fill::kFull>(in, slot, sum, width_, after, nh, bits);
    }
    if (done < width_) {
      PushRow(y, in, done);
      MaskRow(y, in, after, h, bits, done);
    }
  }
#else
  for (int y = 0; y < height_; ++y) {
    PushRow(y, frame.Row(y));
    MaskRow(y, frame.Row(y), after, h, out.Row(y));
  }
#endif
  head_ = head_ + 1 == n_ ? 0 : head_ + 1;
  count_ = after;
}

namespace {

// Tiles of a width that is a multiple of 8 start on byte boundaries of the packed rows. Then the
// count goes per byte column: still pixels of each byte of a row, accumulated down the band,
// then summed per tile at the end of the band.
#if defined(__aarch64__)
// NEON: a byte popcount of a pair of words and two widening adds a row, down the band a pair of
// words at a time. About 7 aarch64 instructions a word all told on a 640x480 mask (14 by single
// words with SWAR, as below).
inline void StillOfWord(uint64_t even, uint64_t odd, uint16_t* count) {
  for (int b = 0; b < 8; ++b) {
    count[b] = static_cast<uint16_t>(((b & 1 ? odd : even) >> (16 * (b >> 1))) & 0xFFFF);
  }
}

FS_VECTOR_CLONES int CountMovingBlocksByteAligned(const BitImage& stationary, int block) {
  constexpr uint64_t kLanes = 0x00FF00FF00FF00FFULL;
  const int words = stationary.words_per_row;
  const int bytes_per_row = (stationary.width + 7) / 8;
  const int bytes_per_tile = block / 8;
  // Still pixels of the band per byte column (at most 8 * block <= 16320: 16 bits).
  uint16_t count[kMaxWidth / 8 + 16];
  int moving = 0;
  for (int y0 = 0; y0 < stationary.height; y0 += block) {
    const int y1 = std::min(y0 + block, stationary.height);
    int w = 0;
    for (; w + 2 <= words; w += 2) {
      uint16x8_t lo = vdupq_n_u16(0);
      uint16x8_t hi = lo;
      for (int y = y0; y < y1; ++y) {
        const uint8x16_t c = vcntq_u8(vreinterpretq_u8_u64(LoadPair(stationary.Row(y) + w)));
        lo = vaddw_u8(lo, vget_low_u8(c));
        hi = vaddw_high_u8(hi, c);
      }
      vst1q_u16(count + 8 * w, lo);
      vst1q_u16(count + 8 * w + 8, hi);
    }
    if (w < words) {  // an odd last word
      uint64_t even = 0;
      uint64_t odd = 0;
      for (int y = y0; y < y1; ++y) {
        const uint64_t x = ByteCounts(stationary.Row(y)[w]);
        even += x & kLanes;
        odd += (x >> 8) & kLanes;
      }
      StillOfWord(even, odd, count + 8 * w);
    }
    for (int x0 = 0, byte = 0; x0 < stationary.width; x0 += block) {
      const int x1 = std::min(x0 + block, stationary.width);
      int still = 0;
      for (int b = 0; b < bytes_per_tile && byte < bytes_per_row; ++b, ++byte) still += count[byte];
      const int pixels = (x1 - x0) * (y1 - y0);
      if (2 * (pixels - still) > pixels) ++moving;
    }
  }
  return moving;
}
#else
// SWAR: per-byte popcounts of a word (8 lanes), accumulated down the band in 16-bit lanes a row
// at a time (a loop over the words that vectorises, AVX2 in the x86-64-v3 copy), and summed per
// tile at the end of the band. About 13 word operations per 64 pixels.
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
#endif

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
