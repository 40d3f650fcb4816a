// Where drivers meet vision: a driver's Frame seen as the vision module's YuvView.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fs/drivers/frame_source.h"
#include "fs/vision/image.h"

namespace fs::firmware {

inline vision::YuvView ToYuvView(const drivers::Frame& f) {
  vision::YuvView v;
  v.y = {f.y, f.width, f.height, f.y_stride};
  v.u = f.u;
  v.v = f.format == drivers::PixelFormat::kNv12 ? f.u + 1 : f.v;
  v.chroma_stride = f.chroma_stride;
  v.chroma_step = f.format == drivers::PixelFormat::kNv12 ? 2 : 1;
  return v;
}

// Copies a frame into a packed I420 buffer of w * h * 3 / 2 bytes (bench preload).
void CopyToI420(const drivers::Frame& f, uint8_t* out);

// A packed I420 buffer as CopyToI420 writes it, seen as the vision module's YuvView.
inline vision::YuvView PackedI420View(const uint8_t* base, int w, int h) {
  vision::YuvView v;
  v.y = {base, w, h, w};
  v.u = base + static_cast<size_t>(w) * h;
  v.v = v.u + static_cast<size_t>(w / 2) * (h / 2);
  v.chroma_stride = w / 2;
  v.chroma_step = 1;
  return v;
}

}  // namespace fs::firmware
