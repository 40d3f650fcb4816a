// Packed 24-bit RGB to planar I420, for cameras that give no 4:2:0 (libcamera's vimc on Debian's
// libcamera 0.0.3 offers only RGB888 / BGR888). Kept apart from libcamera_source.cc so the host
// tests can check it against OpenCV without libcamera; shipped beside it in the module kit.
//
// The numbers are OpenCV's COLOR_BGR2YUV_I420 (BT.601, limited range: Y 16..235, U and V
// 16..240, 20-bit fixed point, rounded): luma is the same to the bit. Chroma differs on purpose:
// OpenCV takes the top-left pixel of each 2x2 block; here it is the 2x2 block's mean (no
// aliasing on fine texture), computed from the summed R, G, B with one rounding.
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
