#include "fs/firmware/frame_view.h"

#include <cstring>

namespace fs::firmware {

void CopyToI420(const drivers::Frame& f, uint8_t* out) {
  const int w = f.width;
  const int h = f.height;
  const int cw = w / 2;
  const int ch = h / 2;
  for (int y = 0; y < h; ++y) {
    std::memcpy(out + static_cast<size_t>(y) * w, f.y + static_cast<ptrdiff_t>(y) * f.y_stride,
                static_cast<size_t>(w));
  }
  uint8_t* u = out + static_cast<size_t>(w) * h;
  uint8_t* v = u + static_cast<size_t>(cw) * ch;
  const int step = f.format == drivers::PixelFormat::kNv12 ? 2 : 1;
  const uint8_t* src_v = f.format == drivers::PixelFormat::kNv12 ? f.u + 1 : f.v;
  for (int j = 0; j < ch; ++j) {
    const uint8_t* su = f.u + static_cast<ptrdiff_t>(j) * f.chroma_stride;
    const uint8_t* sv = src_v + static_cast<ptrdiff_t>(j) * f.chroma_stride;
    for (int i = 0; i < cw; ++i) {
      u[static_cast<size_t>(j) * cw + i] = su[i * step];
      v[static_cast<size_t>(j) * cw + i] = sv[i * step];
    }
  }
}

}  // namespace fs::firmware
