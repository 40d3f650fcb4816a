// Clip time: where a frame of a video file sits on the bench's clock. The bench's scheduler, its
// edge log (SPEC section 10: t_us = frame / fps * 1e6) and the annotated video all use it.
#pragma once

#include <cstdint>

namespace fs::bench {

// Microseconds from the first frame to frame `frame` of a clip at `fps`, rounded.
inline int64_t ClipTimeUs(int32_t frame, double fps) {
  return static_cast<int64_t>(static_cast<double>(frame) * 1e6 / fps + 0.5);
}

}  // namespace fs::bench
