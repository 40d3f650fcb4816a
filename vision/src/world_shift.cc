#include "fs/vision/world_shift.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>

namespace fs::vision {
namespace {

// Samples kept on the stack: at most kMaxSamples sample points, every second pixel or sparser
// (the default 128 x 128 square is sampled at every third: 43 x 43 points).
constexpr int kMaxSamples = 4096;
constexpr int kMaxSearch = 24;  // the coarse grid is (kMaxSearch + 1)^2 offsets at most
// The coarse search reads every kCoarseStride-th sample: a few hundred find the valley, and the
// fine search reads them all.
constexpr int kCoarseStride = 4;
constexpr int kCoarse = kMaxSearch + 1;

// A sample: its place in `now` (y * stride + x) and its grey level in `then`.
struct Sample {
  int32_t at;
  int32_t v;
};

// Sum of |now(p + d) - then(p)| over every `stride`-th sample.
uint32_t Sad(ImageView now, const Sample* s, int n, int stride, int dx, int dy) {
  const uint8_t* base = now.data + static_cast<ptrdiff_t>(dy) * now.stride + dx;
  uint32_t sum = 0;
  for (int i = 0; i < n; i += stride) {
    sum += static_cast<uint32_t>(std::abs(base[s[i].at] - s[i].v));
  }
  return sum;
}

// Offset of the minimum of a parabola through (-1, a), (0, b), (1, c), within +-0.5.
double Vertex(uint32_t a, uint32_t b, uint32_t c) {
  const double den = static_cast<double>(a) - 2.0 * b + c;
  if (den <= 0) return 0;
  return std::clamp(0.5 * (static_cast<double>(a) - c) / den, -0.5, 0.5);
}

}  // namespace

WorldShift MeasureWorldShift(ImageView then, ImageView now, const BitImage* skip, Point centre,
                             int inner_px, const WorldShiftParams& params) {
  WorldShift out;
  const int max = std::clamp(params.max_px, 1, kMaxSearch);
  const int outer = std::max(1, params.outer_px);
  int step = 2;
  while ((2 * outer / step + 1) * (2 * outer / step + 1) > kMaxSamples) ++step;

  // Samples must stay inside both frames at every offset searched (and one more for the
  // parabola), and inside `then` for the gradient.
  const int margin = max + 1;
  const int x0 = std::max(centre.x - outer, margin);
  const int x1 = std::min(centre.x + outer, then.width - 1 - margin);
  const int y0 = std::max(centre.y - outer, margin);
  const int y1 = std::min(centre.y + outer, then.height - 1 - margin);
  const int64_t inner2 = int64_t{inner_px} * inner_px;

  std::array<Sample, kMaxSamples> samples;
  int n = 0;
  for (int y = y0; y <= y1 && n < kMaxSamples; y += step) {
    const uint8_t* row = then.Row(y);
    const uint8_t* below = then.Row(y + 1);
    for (int x = x0; x <= x1 && n < kMaxSamples; x += step) {
      const int64_t ex = x - centre.x, ey = y - centre.y;
      if (ex * ex + ey * ey <= inner2) continue;
      if (skip != nullptr && skip->Get(x, y)) continue;
      const int g = std::abs(row[x + 1] - row[x]) + std::abs(below[x] - row[x]);
      if (g < params.min_gradient) continue;
      samples[n++] = {y * now.stride + x, row[x]};
    }
  }
  out.samples = n;
  if (n < params.min_samples) return out;

  // Coarse: every kCoarseStride-th sample at every other offset.
  std::array<uint32_t, kCoarse * kCoarse> coarse;
  const int cells = max + 1;  // offsets -max, -max + 2, ..., up to max
  int best = 0;
  for (int j = 0; j < cells; ++j) {
    for (int i = 0; i < cells; ++i) {
      const int k = j * cells + i;
      const int dx = std::min(-max + 2 * i, max), dy = std::min(-max + 2 * j, max);
      coarse[k] = Sad(now, samples.data(), n, kCoarseStride, dx, dy);
      if (coarse[k] < coarse[best]) best = k;
    }
  }
  const int bi = best % cells, bj = best / cells;
  // The best match away from it: a second valley as deep means the texture repeats or is plain.
  uint32_t second = std::numeric_limits<uint32_t>::max();
  for (int j = 0; j < cells; ++j) {
    for (int i = 0; i < cells; ++i) {
      if (std::max(std::abs(i - bi), std::abs(j - bj)) < 2) continue;  // >= 3-4 px away
      second = std::min(second, coarse[j * cells + i]);
    }
  }
  if (second != std::numeric_limits<uint32_t>::max() &&
      coarse[best] > params.max_ambiguity * second) {
    return out;
  }

  // Fine: all samples, every offset within 2 of the coarse best.
  const int cx = std::min(-max + 2 * bi, max), cy = std::min(-max + 2 * bj, max);
  uint32_t fine_best = std::numeric_limits<uint32_t>::max();
  int fx = cx, fy = cy;
  for (int dy = std::max(cy - 2, -max); dy <= std::min(cy + 2, max); ++dy) {
    for (int dx = std::max(cx - 2, -max); dx <= std::min(cx + 2, max); ++dx) {
      const uint32_t s = Sad(now, samples.data(), n, 1, dx, dy);
      if (s < fine_best) {
        fine_best = s;
        fx = dx;
        fy = dy;
      }
    }
  }
  // At the edge of the search the world may have moved farther: not known.
  if (std::abs(fx) == max || std::abs(fy) == max) return out;
  const double sx = Vertex(Sad(now, samples.data(), n, 1, fx - 1, fy), fine_best,
                           Sad(now, samples.data(), n, 1, fx + 1, fy));
  const double sy = Vertex(Sad(now, samples.data(), n, 1, fx, fy - 1), fine_best,
                           Sad(now, samples.data(), n, 1, fx, fy + 1));
  out.dx = fx + sx;
  out.dy = fy + sy;
  out.known = true;
  return out;
}

}  // namespace fs::vision
