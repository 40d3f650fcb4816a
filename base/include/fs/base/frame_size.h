// Frame sizes every layer agrees on: the largest frame the runtime is built for (buffers are
// carved for the configured size, up to this) and the size that pixel parameters are given for.
#pragma once

namespace fs {

// The largest frame the runtime is built for; cameras and video files beyond it are refused.
inline constexpr int kMaxFrameWidth = 1280;
inline constexpr int kMaxFrameHeight = 720;

// Parameters in pixels (on-target radius, contact size, aim offsets, block size) are given for
// a 640x480 frame and scale with the frame's width (SPEC section 10).
inline constexpr int kReferenceWidthPx = 640;
inline constexpr int kReferenceHeightPx = 480;

// width / kReferenceWidthPx: what a reference-frame length in pixels becomes at this width.
inline constexpr double ReferenceScale(int width) {
  return static_cast<double>(width) / kReferenceWidthPx;
}

}  // namespace fs
