// Packed 24-bit RGB to planar I420, for cameras that give no 4:2:0 (libcamera's vimc on Debian's
// libcamera 0.0.3 offers only RGB888 / BGR888). Kept apart from libcamera_source.cc so the host
// tests can check it against OpenCV without libcamera; shipped beside it in the module kit.
//
// The matrix is OpenCV's COLOR_BGR2YUV_I420 (BT.601, limited range: Y 16..235, U and V 16..240)
// in 8-bit fixed point instead of its 20-bit, so that the compiler vectorises it in 16-bit lanes
// (NEON on aarch64, AVX2 on x86-64 where the CPU has it): luma is within 1 level of OpenCV's
// (about 1 sample in 15 is off by one). Chroma differs on purpose: OpenCV takes the top-left
// pixel of each 2x2 block; here it is the 2x2 block's mean (no aliasing on fine texture), as two
// halving averages of R, G, B (within half a level of the exact mean, not always rounded the
// same way), then the matrix: within 1 level of OpenCV's conversion of the mean.
// drivers/tests/rgb_to_i420_test.cc holds it to these.
#pragma once

#include <cstdint>

namespace fs::drivers {

// Byte order in memory. libcamera names formats by DRM fourcc, little-endian: its RGB888 is
// B, G, R in memory (OpenCV's BGR), its BGR888 is R, G, B.
enum class RgbOrder : uint8_t {
  kBgr,  // libcamera RGB888, V4L2 BGR24
  kRgb,  // libcamera BGR888, V4L2 RGB24
};

// `width` and `height` must be even and positive; `src_stride` >= 3 * width. Writes every
// sample of the three planes; allocates nothing.
void RgbToI420(const uint8_t* src, int src_stride, int width, int height, RgbOrder order,
               uint8_t* y, int y_stride, uint8_t* u, uint8_t* v, int chroma_stride);

}  // namespace fs::drivers
