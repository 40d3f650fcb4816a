#include "rgb_to_i420.h"

#include <cstddef>

namespace fs::drivers {
namespace {

// OpenCV's ITUR_BT_601_* coefficients (imgproc color_yuv): 2^20 times the BT.601 limited-range
// matrix.
constexpr int kShift = 20;
constexpr int kRy = 269484;
constexpr int kGy = 528482;
constexpr int kBy = 102760;
constexpr int kRu = -155188;
constexpr int kGu = -305135;
constexpr int kBu = 460324;  // also R's weight in V
constexpr int kGv = -385875;
constexpr int kBv = -74448;
constexpr int kYOffset = (16 << kShift) + (1 << (kShift - 1));
// Chroma from sums of four pixels: two more bits of shift.
constexpr int kChromaOffset = ((128 << kShift) + (1 << (kShift - 1))) << 2;

// Y is 16..235 and U, V 16..240 for any input, so no clamping is needed; every sum fits an int.
inline uint8_t Luma(int r, int g, int b) {
  return static_cast<uint8_t>((kRy * r + kGy * g + kBy * b + kYOffset) >> kShift);
}

template <int R, int B>
void Convert(const uint8_t* src, size_t src_stride, size_t width, size_t height, uint8_t* y,
             size_t y_stride, uint8_t* u, uint8_t* v, size_t chroma_stride) {
  constexpr int G = 1;
  for (size_t row = 0; row < height; row += 2) {
    const uint8_t* top = src + row * src_stride;
    const uint8_t* bottom = top + src_stride;
    uint8_t* y_top = y + row * y_stride;
    uint8_t* y_bottom = y_top + y_stride;
    uint8_t* u_row = u + (row / 2) * chroma_stride;
    uint8_t* v_row = v + (row / 2) * chroma_stride;
    for (size_t i = 0; i < width / 2; ++i) {
      const uint8_t* t = top + 6 * i;
      const uint8_t* b = bottom + 6 * i;
      y_top[2 * i] = Luma(t[R], t[G], t[B]);
      y_top[2 * i + 1] = Luma(t[3 + R], t[3 + G], t[3 + B]);
      y_bottom[2 * i] = Luma(b[R], b[G], b[B]);
      y_bottom[2 * i + 1] = Luma(b[3 + R], b[3 + G], b[3 + B]);
      const int sr = t[R] + t[3 + R] + b[R] + b[3 + R];
      const int sg = t[G] + t[3 + G] + b[G] + b[3 + G];
      const int sb = t[B] + t[3 + B] + b[B] + b[3 + B];
      u_row[i] =
          static_cast<uint8_t>((kRu * sr + kGu * sg + kBu * sb + kChromaOffset) >> (kShift + 2));
      v_row[i] =
          static_cast<uint8_t>((kBu * sr + kGv * sg + kBv * sb + kChromaOffset) >> (kShift + 2));
    }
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
  if (order == RgbOrder::kBgr) {
    Convert<2, 0>(src, ss, w, h, y, ys, u, v, cs);
  } else {
    Convert<0, 2>(src, ss, w, h, y, ys, u, v, cs);
  }
}

}  // namespace fs::drivers
