#include "fs/vision/target.h"

#include <algorithm>

#include "bits.h"
#include "fs/base/frame_size.h"

namespace fs::vision {

size_t TargetFinder::BytesNeeded(int width, int height) {
  return Arena::Need<uint8_t>(static_cast<size_t>((width + 1) / 2) * ((height + 1) / 2));
}

InitError TargetFinder::Init(int width, int height, const TargetParams& params, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  if (params.y_min > params.y_max || params.u_min > params.u_max || params.v_min > params.v_max ||
      params.min_area < 0) {
    return InitError::kBadParameter;
  }
  params_ = params;
  width_ = width;
  height_ = height;
  chroma_width_ = (width + 1) / 2;
  chroma_height_ = (height + 1) / 2;
  // min_area is given for 640x480 and scales with the frame's pixel count.
  const double scale = static_cast<double>(width) * height /
                       (static_cast<double>(kReferenceWidthPx) * kReferenceHeightPx);
  min_samples_ = std::max(1, static_cast<int>(params.min_area * scale / 4.0 + 0.5));
  mask_ = arena.Take<uint8_t>(static_cast<size_t>(chroma_width_) * chroma_height_);
  return arena.failed() ? InitError::kArenaTooSmall : InitError::kNone;
}

namespace {

// (v - lo) <= (hi - lo) in unsigned 8-bit arithmetic is lo <= v <= hi: one subtract, one compare.
inline uint8_t InRange(uint8_t v, uint8_t lo, uint8_t span) {
  return static_cast<uint8_t>(static_cast<uint8_t>(v - lo) <= span);
}

}  // namespace

FS_VECTOR_CLONES TargetEstimate TargetFinder::Process(const YuvView& frame) {
  const TargetParams& p = params_;
  const uint8_t y_span = static_cast<uint8_t>(p.y_max - p.y_min);
  const uint8_t u_span = static_cast<uint8_t>(p.u_max - p.u_min);
  const uint8_t v_span = static_cast<uint8_t>(p.v_max - p.v_min);
  const int step = frame.chroma_step;
  const int cw = chroma_width_;
  const int last_x = width_ - 1;  // locals: byte stores could alias members
  const int width_even = width_ & ~1;
  Moments m;
  alignas(64) uint8_t luma[kMaxWidth / 2 + 64];
  for (int j = 0; j < chroma_height_; ++j) {
    const uint8_t* __restrict y_row = frame.y.Row(std::min(2 * j, height_ - 1));
    const uint8_t* __restrict u = frame.u + static_cast<ptrdiff_t>(j) * frame.chroma_stride;
    const uint8_t* __restrict v = frame.v + static_cast<ptrdiff_t>(j) * frame.chroma_stride;
    uint8_t* __restrict c = mask_.data() + static_cast<size_t>(j) * cw;
    // The luma of each 2x2 block is its top-left pixel (the last column repeats on odd widths).
    for (int i = 0; i < width_even / 2; ++i) luma[i] = y_row[2 * i];
    if (width_even != width_) luma[cw - 1] = y_row[last_x];
    if (step == 1) {  // planar I420: the common case gets a loop the compiler can vectorise
      for (int i = 0; i < cw; ++i) {
        c[i] = InRange(luma[i], p.y_min, y_span) & InRange(u[i], p.u_min, u_span) &
               InRange(v[i], p.v_min, v_span);
      }
    } else {
      for (int i = 0; i < cw; ++i) {
        c[i] = InRange(luma[i], p.y_min, y_span) & InRange(u[i * step], p.u_min, u_span) &
               InRange(v[i * step], p.v_min, v_span);
      }
    }
    int32_t row_count = 0;
    int32_t row_x = 0;
    for (int i = 0; i < cw; ++i) {
      row_count += c[i];
      row_x += c[i] * i;
    }
    m.m00 += row_count;
    m.m10 += row_x;
    m.m01 += static_cast<int64_t>(row_count) * j;
  }
  TargetEstimate t;
  t.moments = m;
  t.area = static_cast<int>(4 * m.m00);
  if (m.m00 >= min_samples_) {
    t.found = true;
    t.x = 2.0 * static_cast<double>(m.m10) / static_cast<double>(m.m00) + 0.5;
    t.y = 2.0 * static_cast<double>(m.m01) / static_cast<double>(m.m00) + 0.5;
  }
  return t;
}

FS_VECTOR_CLONES QuadrantSums TargetFinder::Quadrants(Point center) const {
  // The dividing chroma column/row: samples whose 2x2 block starts at or after the centre.
  const int ci = std::clamp((center.x + 1) / 2, 0, chroma_width_);
  const int cj = std::clamp((center.y + 1) / 2, 0, chroma_height_);
  QuadrantSums q;
  for (int j = 0; j < chroma_height_; ++j) {
    const uint8_t* c = mask_.data() + static_cast<size_t>(j) * chroma_width_;
    int64_t left = 0;
    int64_t right = 0;
    for (int i = 0; i < ci; ++i) left += c[i];
    for (int i = ci; i < chroma_width_; ++i) right += c[i];
    if (j < cj) {
      q.q2 += left;
      q.q1 += right;
    } else {
      q.q3 += left;
      q.q4 += right;
    }
  }
  return q;
}

}  // namespace fs::vision
