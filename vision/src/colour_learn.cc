#include "fs/vision/colour_learn.h"

#include <algorithm>
#include <cstdlib>

#include "fs/base/frame_size.h"

namespace fs::vision {
namespace {

struct Histogram {
  int64_t count[256] = {};
  int64_t total = 0;
  void Add(uint8_t v) {
    ++count[v];
    ++total;
  }
  // The smallest value with more than `share` of the samples at or below it.
  int Quantile(double share) const {
    const double want = share * static_cast<double>(total);
    int64_t seen = 0;
    for (int v = 0; v < 256; ++v) {
      seen += count[v];
      if (static_cast<double>(seen) > want) return v;
    }
    return 255;
  }
};

uint8_t Clamp8(int v) { return static_cast<uint8_t>(std::clamp(v, 0, 255)); }

uint8_t Median9(uint8_t* v) {
  std::nth_element(v, v + 4, v + 9);
  return v[4];
}

}  // namespace

const char* Describe(ColourLearnError e) {
  switch (e) {
    case ColourLearnError::kNone:
      return "no error";
    case ColourLearnError::kOutside:
      return "the point is outside the frame";
    case ColourLearnError::kGrey:
      return "the colour at the point is grey, white or black";
    case ColourLearnError::kTooSmall:
      return "the coloured region at the point is too small";
    case ColourLearnError::kTooBig:
      return "the colour at the point runs into a large region";
    case ColourLearnError::kScratch:
      return "the scratch buffer is too small";
  }
  return "unknown error";
}

void LearntColour::ApplyTo(TargetParams& p) const { p.SetColour(range()); }

size_t ColourLearnBytesNeeded(int width, int height) {
  const size_t samples =
      static_cast<size_t>((width + 1) / 2) * static_cast<size_t>((height + 1) / 2);
  return samples * (sizeof(uint8_t) + sizeof(int32_t)) + 128;
}

LearntColour LearnColour(const YuvView& frame, Point at, const ColourLearnParams& p,
                         std::span<std::byte> scratch) {
  LearntColour out;
  const int width = frame.y.width;
  const int height = frame.y.height;
  if (at.x < 0 || at.y < 0 || at.x >= width || at.y >= height) {
    out.error = ColourLearnError::kOutside;
    return out;
  }
  Arena arena(scratch);
  const int cw = frame.ChromaWidth();
  const int ch = frame.ChromaHeight();
  const size_t samples = static_cast<size_t>(cw) * static_cast<size_t>(ch);
  std::span<uint8_t> in_region = arena.Take<uint8_t>(samples);
  std::span<int32_t> stack = arena.Take<int32_t>(samples);
  if (arena.failed()) {
    out.error = ColourLearnError::kScratch;
    return out;
  }
  std::fill(in_region.begin(), in_region.end(), uint8_t{0});
  const auto u_at = [&](int i, int j) {
    return frame.u[static_cast<ptrdiff_t>(j) * frame.chroma_stride + i * frame.chroma_step];
  };
  const auto v_at = [&](int i, int j) {
    return frame.v[static_cast<ptrdiff_t>(j) * frame.chroma_stride + i * frame.chroma_step];
  };
  const auto y_at = [&](int i, int j) {  // the top-left luma of the 2x2, as TargetFinder reads
    return frame.y.Row(std::min(2 * j, height - 1))[std::min(2 * i, width - 1)];
  };

  // The seed colour: the median of the 3x3 chroma samples around the point (noise, a seed of
  // the strawberry, a highlight).
  const int si = at.x / 2;
  const int sj = at.y / 2;
  uint8_t us[9], vs[9];
  int n = 0;
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      const int i = std::clamp(si + di, 0, cw - 1);
      const int j = std::clamp(sj + dj, 0, ch - 1);
      us[n] = u_at(i, j);
      vs[n] = v_at(i, j);
      ++n;
    }
  }
  out.seed_u = Median9(us);
  out.seed_v = Median9(vs);
  if (std::abs(out.seed_u - 128) + std::abs(out.seed_v - 128) < p.min_saturation) {
    out.error = ColourLearnError::kGrey;
    return out;
  }

  const double scale = static_cast<double>(width) * height /
                       (static_cast<double>(kReferenceWidthPx) * kReferenceHeightPx);
  const int64_t max_samples = static_cast<int64_t>(p.max_area * scale / 4.0 + 0.5);
  const int64_t min_samples =
      std::max<int64_t>(1, static_cast<int64_t>(p.min_area * scale / 4.0 + 0.5));
  const auto close = [&](int i, int j) {
    return std::abs(u_at(i, j) - out.seed_u) <= p.chroma_tol &&
           std::abs(v_at(i, j) - out.seed_v) <= p.chroma_tol;
  };
  // Flood fill from the sample nearest the point that is of the seed's colour (the point itself
  // may be a seed of the strawberry or its highlight).
  int start = -1;
  for (int r = 0; r <= 1 && start < 0; ++r) {
    for (int dj = -r; dj <= r && start < 0; ++dj) {
      for (int di = -r; di <= r && start < 0; ++di) {
        const int i = si + di, j = sj + dj;
        if (i >= 0 && j >= 0 && i < cw && j < ch && close(i, j)) start = j * cw + i;
      }
    }
  }
  int64_t region = 0;
  Histogram hy, hu, hv;
  if (start >= 0) {
    size_t top = 0;
    stack[top++] = start;
    in_region[static_cast<size_t>(start)] = 1;
    while (top > 0 && region <= max_samples) {
      const int s = stack[--top];
      const int i = s % cw, j = s / cw;
      ++region;
      hy.Add(y_at(i, j));
      hu.Add(u_at(i, j));
      hv.Add(v_at(i, j));
      const int next[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& [ni, nj] : next) {
        if (ni < 0 || nj < 0 || ni >= cw || nj >= ch) continue;
        uint8_t& seen = in_region[static_cast<size_t>(nj) * cw + ni];
        if (seen != 0 || !close(ni, nj)) continue;
        seen = 1;
        stack[top++] = nj * cw + ni;
      }
    }
  }
  out.area = static_cast<int>(std::min<int64_t>(region, max_samples + 1) * 4);
  if (region < min_samples) {
    out.error = ColourLearnError::kTooSmall;
    return out;
  }
  if (region > max_samples) {
    out.error = ColourLearnError::kTooBig;
    return out;
  }
  const double tail = (1.0 - p.keep) / 2.0;
  out.y_min = Clamp8(hy.Quantile(tail) - p.y_margin);
  out.y_max = Clamp8(hy.Quantile(1.0 - tail) + p.y_margin);
  out.u_min = Clamp8(hu.Quantile(tail) - p.uv_margin);
  out.u_max = Clamp8(hu.Quantile(1.0 - tail) + p.uv_margin);
  out.v_min = Clamp8(hv.Quantile(tail) - p.uv_margin);
  out.v_max = Clamp8(hv.Quantile(1.0 - tail) + p.uv_margin);
  // How much else in view passes: the person fitting sees at once whether the range is too wide.
  int64_t elsewhere = 0;
  for (int j = 0; j < ch; ++j) {
    for (int i = 0; i < cw; ++i) {
      if (in_region[static_cast<size_t>(j) * cw + i] != 0) continue;
      const uint8_t y = y_at(i, j), u = u_at(i, j), v = v_at(i, j);
      elsewhere += y >= out.y_min && y <= out.y_max && u >= out.u_min && u <= out.u_max &&
                   v >= out.v_min && v <= out.v_max;
    }
  }
  out.elsewhere = static_cast<int>(4 * elsewhere);
  return out;
}

}  // namespace fs::vision
