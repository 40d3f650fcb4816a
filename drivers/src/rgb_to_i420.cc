#include "rgb_to_i420.h"

#include <cstddef>

#include "fs/base/vector_clones.h"

namespace fs::drivers {
namespace {

// BT.601 limited range in 8-bit fixed point (OpenCV's ITUR_BT_601_* rounded to /256; U's and
// V's rows still sum to zero, so greys give 128). 16-bit lanes: 220 * 255 + kYOffset < 2^16.
constexpr int kRy = 66;
constexpr int kGy = 129;
constexpr int kBy = 25;
constexpr int kYOffset = (16 << 8) + 128;  // +16, rounded
constexpr int kRu = 38;                    // subtracted
constexpr int kGu = 74;                    // subtracted
constexpr int kBu = 112;                   // also R's weight in V
constexpr int kGv = 94;                    // subtracted
constexpr int kBv = 18;                    // subtracted
// 112 * 255 = 28560 either side of this: U and V stay in 16..240 without a clamp, and the
// unsigned 16-bit sum never wraps in the end (it may in between; the vector code does the same).
constexpr int kChromaOffset = (128 << 8) + 128;

// Pixels per block: the compiler vectorises loops of a fixed, known trip count even at -O2
// (GCC's very-cheap cost model; the module kit builds with -O2). 32 fills 16-byte lanes in the
// chroma pass too.
constexpr size_t kBlock = 32;

inline uint8_t Luma(uint8_t r, uint8_t g, uint8_t b) {
  return static_cast<uint8_t>(static_cast<uint16_t>(kRy * r + kGy * g + kBy * b + kYOffset) >> 8);
}
inline uint8_t ChromaU(uint8_t r, uint8_t g, uint8_t b) {
  return static_cast<uint8_t>(static_cast<uint16_t>(kChromaOffset + kBu * b - kRu * r - kGu * g) >>
                              8);
}
inline uint8_t ChromaV(uint8_t r, uint8_t g, uint8_t b) {
  return static_cast<uint8_t>(static_cast<uint16_t>(kChromaOffset + kBu * r - kGv * g - kBv * b) >>
                              8);
}
// The 2x2 mean as two halving adds (uhadd, then urhadd on NEON), down truncated and across
// rounded: within half a level of the exact mean, and no 16-bit sums to keep.
inline uint8_t Down(uint8_t top, uint8_t bottom) {
  return static_cast<uint8_t>((top + bottom) >> 1);
}
inline uint8_t Across(uint8_t left, uint8_t right) {
  return static_cast<uint8_t>((left + right + 1) >> 1);
}

// `n` pixels of two rows (n even). Written once for the block and the tail: the same integer
// expressions, so the vectorised block and the scalar tail give the same bytes.
template <int R, int B, size_t N>
[[gnu::always_inline]] inline void Pixels(const uint8_t* __restrict top,
                                          const uint8_t* __restrict bottom,
                                          uint8_t* __restrict y_top, uint8_t* __restrict y_bottom,
                                          uint8_t* __restrict u, uint8_t* __restrict v, size_t n) {
  constexpr int G = 1;
  // Luma and the vertical means in one pass over the packed pixels (ld3 on aarch64); the
  // horizontal means from these, in a second pass with stride 2.
  uint8_t r[N], g[N], b[N];
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* t = top + 3 * i;
    const uint8_t* d = bottom + 3 * i;
    y_top[i] = Luma(t[R], t[G], t[B]);
    y_bottom[i] = Luma(d[R], d[G], d[B]);
    r[i] = Down(t[R], d[R]);
    g[i] = Down(t[G], d[G]);
    b[i] = Down(t[B], d[B]);
  }
  for (size_t j = 0; j < n / 2; ++j) {
    const uint8_t mr = Across(r[2 * j], r[2 * j + 1]);
    const uint8_t mg = Across(g[2 * j], g[2 * j + 1]);
    const uint8_t mb = Across(b[2 * j], b[2 * j + 1]);
    u[j] = ChromaU(mr, mg, mb);
    v[j] = ChromaV(mr, mg, mb);
  }
}

template <int R, int B>
[[gnu::always_inline]] inline void Convert(const uint8_t* src, size_t src_stride, size_t width,
                                           size_t height, uint8_t* y, size_t y_stride, uint8_t* u,
                                           uint8_t* v, size_t chroma_stride) {
  for (size_t row = 0; row < height; row += 2) {
    const uint8_t* top = src + row * src_stride;
    const uint8_t* bottom = top + src_stride;
    uint8_t* y_top = y + row * y_stride;
    uint8_t* y_bottom = y_top + y_stride;
    uint8_t* u_row = u + (row / 2) * chroma_stride;
    uint8_t* v_row = v + (row / 2) * chroma_stride;
    size_t x = 0;
    for (; x + kBlock <= width; x += kBlock) {
      // kBlock as the trip count, a constant: this is the loop that is vectorised.
      Pixels<R, B, kBlock>(top + 3 * x, bottom + 3 * x, y_top + x, y_bottom + x, u_row + x / 2,
                           v_row + x / 2, kBlock);
    }
    if (x < width) {
      Pixels<R, B, kBlock>(top + 3 * x, bottom + 3 * x, y_top + x, y_bottom + x, u_row + x / 2,
                           v_row + x / 2, width - x);
    }
  }
}

// x86-64's SSE2 baseline has no byte shuffle, so there the stride-3 loads of the packed pixels
// stay scalar and only the chroma pass is vectorised; the x86-64-v3 copy (pshufb, AVX2) does both.
FS_VECTOR_CLONES void ConvertAny(const uint8_t* src, size_t ss, size_t w, size_t h,
                                 RgbOrder order, uint8_t* y, size_t ys, uint8_t* u, uint8_t* v,
                                 size_t cs) {
  if (order == RgbOrder::kBgr) {
    Convert<2, 0>(src, ss, w, h, y, ys, u, v, cs);
  } else {
    Convert<0, 2>(src, ss, w, h, y, ys, u, v, cs);
  }
}

}  // namespace

void RgbToI420(const uint8_t* src, int src_stride, int width, int height, RgbOrder order,
               uint8_t* y, int y_stride, uint8_t* u, uint8_t* v, int chroma_stride) {
  const auto ss = static_cast<size_t>(src_stride);
  const auto w = static_cast<size_t>(width);
  const auto h = static_cast<size_t>(height);
  const auto ys = static_cast<size_t>(y_stride);
  const auto cs = static_cast<size_t>(chroma_stride);
  ConvertAny(src, ss, w, h, order, y, ys, u, v, cs);
}

}  // namespace fs::drivers
