#include "fs/vision/edges.h"

#include "bits.h"
#include "fs/base/vector_clones.h"

#if defined(__aarch64__)
#include <arm_neon.h>
#elif defined(__x86_64__)
#include <emmintrin.h>
#endif

namespace fs::vision {

namespace {

// Byte flags for one row: 1 where a step to the right or below reaches `step`. Written on bytes
// with max - min so that it vectorises (no widening to int). EdgeAt (edges.h) is the same test
// at one pixel; EdgeMask.EdgeNearIsTheMaskDilatedOnRealPhotos keeps the two alike.
FS_VECTOR_CLONES void FlagRow(const uint8_t* here, const uint8_t* below, int width, int step,
                              uint8_t* flags) {
  const uint8_t s = static_cast<uint8_t>(step);
  for (int x = 0; x + 1 < width; ++x) {
    const uint8_t a = here[x];
    const uint8_t r = here[x + 1];
    const uint8_t b = below[x];
    const uint8_t dr = a > r ? a - r : r - a;
    const uint8_t db = a > b ? a - b : b - a;
    flags[x] = (dr >= s) | (db >= s);
  }
  const uint8_t a = here[width - 1];
  const uint8_t b = below[width - 1];
  flags[width - 1] = (a > b ? a - b : b - a) >= s;
}

}  // namespace

void EdgeMask(ImageView luma, int step, const BitImage& out, std::span<uint8_t> row) {
  for (int y = 0; y < luma.height; ++y) {
    const uint8_t* here = luma.Row(y);
    const uint8_t* below = y + 1 < luma.height ? luma.Row(y + 1) : here;
    FlagRow(here, below, luma.width, step, row.data());
    PackRow(row.data(), luma.width, out.Row(y));
  }
}

bool EdgeNear(ImageView luma, int x, int y, int step, int slack) {
  const int y0 = std::max(0, y - slack);
  const int y1 = std::min(luma.height - 1, y + slack);
#if defined(__aarch64__) || defined(__x86_64__)
  // Away from the left and right borders, each row's 2 * slack + 1 pixels in one 8-byte vector
  // test (the pixels, their right neighbours, the ones below) instead of a test per pixel.
  const int x0 = x - slack;
  if (slack <= 3 && x0 >= 0 && x0 + 9 <= luma.width && step >= 1 && step <= 255) {
    const int lanes = 2 * slack + 1;
#if defined(__aarch64__)
    const uint8x8_t s = vdup_n_u8(static_cast<uint8_t>(step));
    const uint64_t wanted = (uint64_t{1} << (8 * lanes)) - 1;  // lanes <= 7
#else
    const __m128i s = _mm_set1_epi8(static_cast<char>(step));
    const int wanted = (1 << lanes) - 1;
    const auto load8 = [](const uint8_t* p) {
      return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
    };
    // |a - b| >= step on unsigned bytes, as 0xff / 0.
    const auto steps = [&](__m128i a, __m128i b) {
      const __m128i d = _mm_or_si128(_mm_subs_epu8(a, b), _mm_subs_epu8(b, a));
      return _mm_cmpeq_epi8(_mm_max_epu8(d, s), d);
    };
#endif
    for (int yy = y0; yy <= y1; ++yy) {
      const uint8_t* here = luma.Row(yy) + x0;
      const uint8_t* below = yy + 1 < luma.height ? luma.Row(yy + 1) + x0 : here;
#if defined(__aarch64__)
      const uint8x8_t h = vld1_u8(here);
      const uint8x8_t edge = vorr_u8(vcge_u8(vabd_u8(vld1_u8(here + 1), h), s),
                                     vcge_u8(vabd_u8(vld1_u8(below), h), s));
      if ((vget_lane_u64(vreinterpret_u64_u8(edge), 0) & wanted) != 0) return true;
#else
      const __m128i h = load8(here);
      const __m128i edge = _mm_or_si128(steps(load8(here + 1), h), steps(load8(below), h));
      if ((_mm_movemask_epi8(edge) & wanted) != 0) return true;
#endif
    }
    return false;
  }
#endif
  for (int yy = y0; yy <= y1; ++yy) {
    for (int xx = std::max(0, x - slack); xx <= std::min(luma.width - 1, x + slack); ++xx) {
      if (EdgeAt(luma, xx, yy, step)) return true;
    }
  }
  return false;
}

}  // namespace fs::vision
