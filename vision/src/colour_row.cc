#include "colour_row.h"

#include "fs/base/vector_clones.h"

#if defined(__aarch64__)
#include <arm_neon.h>
#elif defined(__x86_64__)
#include <emmintrin.h>
#endif

namespace fs::vision {

// The auto-vectorised rows cost about 2.7 aarch64 instructions a sample (the luma gathered into
// a byte array, the test into flag bytes, then multiply packing); this pass, which loads the
// luma deinterleaved, tests 16 samples at a time and packs the flags in registers, 1.2.
#if defined(__aarch64__)
int ColourRowVector(const uint8_t* y_row, const uint8_t* u, const uint8_t* v, int samples,
                    const ColourBounds& b, uint8_t* mask, uint64_t* bits) {
  static constexpr uint8_t kWeights[16] = {1, 2, 4, 8, 16, 32, 64, 128,
                                           1, 2, 4, 8, 16, 32, 64, 128};
  const uint8x16_t weights = vld1q_u8(kWeights);
  const uint8x16_t y_min = vdupq_n_u8(b.y_min), y_span = vdupq_n_u8(b.y_span);
  const uint8x16_t u_min = vdupq_n_u8(b.u_min), u_span = vdupq_n_u8(b.u_span);
  const uint8x16_t v_min = vdupq_n_u8(b.v_min), v_span = vdupq_n_u8(b.v_span);
  int x = 0;
  for (; x + 64 <= samples; x += 64) {
    uint8x16_t flags[4];
    for (int j = 0; j < 4; ++j) {
      const int at = x + 16 * j;
      const uint8x16_t luma = vld2q_u8(y_row + 2 * at).val[0];  // the even pixels
      const uint8x16_t in = vandq_u8(
          vandq_u8(vcleq_u8(vsubq_u8(luma, y_min), y_span),
                   vcleq_u8(vsubq_u8(vld1q_u8(u + at), u_min), u_span)),
          vcleq_u8(vsubq_u8(vld1q_u8(v + at), v_min), v_span));
      vst1q_u8(mask + at, vshrq_n_u8(in, 7));
      flags[j] = vandq_u8(in, weights);
    }
    // Pairwise adds of the weighted flags: each byte of the result is one byte of the word.
    const uint8x16_t quarters =
        vpaddq_u8(vpaddq_u8(flags[0], flags[1]), vpaddq_u8(flags[2], flags[3]));
    bits[x / 64] = vgetq_lane_u64(vreinterpretq_u64_u8(vpaddq_u8(quarters, quarters)), 0);
  }
  return x;
}
#elif defined(__x86_64__)
// SSE2: the even pixels by masking each 16-bit lane's high byte and packing; lo <= value <=
// lo + span as min(value - lo, span) == value - lo; a byte move-mask packs 16 flags.
FS_VECTOR_CLONES int ColourRowVector(const uint8_t* y_row, const uint8_t* u, const uint8_t* v,
                                     int samples, const ColourBounds& b, uint8_t* mask,
                                     uint64_t* bits) {
  const auto load = [](const void* p) { return _mm_loadu_si128(static_cast<const __m128i*>(p)); };
  const auto splat = [](uint8_t value) { return _mm_set1_epi8(static_cast<char>(value)); };
  const auto in_range = [](__m128i value, __m128i lo, __m128i span) {
    const __m128i d = _mm_sub_epi8(value, lo);
    return _mm_cmpeq_epi8(_mm_min_epu8(d, span), d);
  };
  const __m128i low_bytes = _mm_set1_epi16(0x00ff);
  const __m128i ones = splat(1);
  const __m128i y_min = splat(b.y_min), y_span = splat(b.y_span);
  const __m128i u_min = splat(b.u_min), u_span = splat(b.u_span);
  const __m128i v_min = splat(b.v_min), v_span = splat(b.v_span);
  int x = 0;
  for (; x + 64 <= samples; x += 64) {
    uint64_t word = 0;
    for (int j = 0; j < 4; ++j) {
      const int at = x + 16 * j;
      const __m128i luma = _mm_packus_epi16(_mm_and_si128(load(y_row + 2 * at), low_bytes),
                                            _mm_and_si128(load(y_row + 2 * at + 16), low_bytes));
      const __m128i in = _mm_and_si128(
          _mm_and_si128(in_range(luma, y_min, y_span), in_range(load(u + at), u_min, u_span)),
          in_range(load(v + at), v_min, v_span));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(mask + at), _mm_and_si128(in, ones));
      word |= static_cast<uint64_t>(static_cast<uint32_t>(_mm_movemask_epi8(in))) << (16 * j);
    }
    bits[x / 64] = word;
  }
  return x;
}
#else
int ColourRowVector(const uint8_t*, const uint8_t*, const uint8_t*, int, const ColourBounds&,
                    uint8_t*, uint64_t*) {
  return 0;
}
#endif

}  // namespace fs::vision
