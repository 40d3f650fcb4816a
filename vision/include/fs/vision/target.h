// Colour target: threshold in YUV straight from the camera, centroid from first moments
// (design §2 step 7; seed 001 eq. 2, seed 003's moment centroid).
//
// The test runs on the 4:2:0 chroma grid (one sample per 2x2 luma pixels, luma taken at the
// top-left of each 2x2), so it costs a quarter of the frame. Results are in full-frame pixels:
// a chroma sample (i, j) stands for the 2x2 block whose centre is (2i + 0.5, 2j + 0.5), and the
// area is 4 pixels per sample.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fs/vision/image.h"
#include "fs/vision/status.h"

namespace fs::vision {

// Inclusive ranges. The default is a red target (BT.601: red has high V, low-to-mid U) that
// excludes skin, wood and the grey checkerboard.
struct TargetParams {
  uint8_t y_min = 25;
  uint8_t y_max = 235;
  uint8_t u_min = 0;
  uint8_t u_max = 128;
  uint8_t v_min = 165;
  uint8_t v_max = 255;
  int min_area = 60;  // full-frame pixels at 640x480 (scaled with the frame): below it, no target
};

struct Moments {
  int64_t m00 = 0;  // chroma samples that pass
  int64_t m10 = 0;  // sum of i (chroma column)
  int64_t m01 = 0;  // sum of j (chroma row)
};

struct TargetEstimate {
  bool found = false;
  double x = -1;  // full-frame pixels
  double y = -1;
  int area = 0;  // full-frame pixels (4 per chroma sample)
  Moments moments;
};

// Sums of c(x, y) over the four quadrants around a point (seed 001 §2.2.2), in chroma samples:
// q1 upper-right, q2 upper-left, q3 lower-left, q4 lower-right. A sample on the dividing row or
// column belongs to the right / lower side.
struct QuadrantSums {
  int64_t q1 = 0;
  int64_t q2 = 0;
  int64_t q3 = 0;
  int64_t q4 = 0;
  int64_t Total() const { return q1 + q2 + q3 + q4; }
};

class TargetFinder {
 public:
  static size_t BytesNeeded(int width, int height);
  [[nodiscard]] InitError Init(int width, int height, const TargetParams& params, Arena& arena);

  TargetEstimate Process(const YuvView& frame);

  // Quadrant sums of the last Process() mask around `center` (full-frame pixels).
  QuadrantSums Quadrants(Point center) const;

  // c(x, y) of the last Process() on the chroma grid: 1 where the colour passes, else 0.
  ImageView mask() const { return {mask_.data(), chroma_width_, chroma_height_, chroma_width_}; }
  const TargetParams& params() const { return params_; }

 private:
  TargetParams params_;
  int width_ = 0;
  int height_ = 0;
  int chroma_width_ = 0;
  int chroma_height_ = 0;
  int min_samples_ = 1;
  std::span<uint8_t> mask_;
};

}  // namespace fs::vision
