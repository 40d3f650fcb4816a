// Bit-row helpers shared by the kernels (private to the vision module).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__aarch64__)
#include <arm_neon.h>
#endif

namespace fs::vision {

static_assert(std::endian::native == std::endian::little, "bit packing assumes little endian");

// Packs `width` 0/1 bytes into LSB-first words. The multiply gathers the low bit of 8 bytes into
// one byte without carries (each byte lands on a distinct bit of the top byte).
inline void PackRow(const uint8_t* flags, int width, uint64_t* out) {
  const int words = (width + 63) / 64;
  for (int w = 0; w < words; ++w) {
    uint64_t word = 0;
    const int base = w * 64;
    const int count = width - base < 64 ? width - base : 64;
    if (count == 64) {
      for (int b = 0; b < 8; ++b) {
        uint64_t eight;
        std::memcpy(&eight, flags + base + 8 * b, 8);
        const uint64_t packed = ((eight & 0x0101010101010101ULL) * 0x0102040810204080ULL) >> 56;
        word |= packed << (8 * b);
      }
    } else {
      for (int i = 0; i < count; ++i) word |= static_cast<uint64_t>(flags[base + i] & 1u) << i;
    }
    out[w] = word;
  }
}

// Ones among pixels [x0, x1) of a packed row.
inline int PopcountRange(const uint64_t* row, int x0, int x1) {
  int total = 0;
  while (x0 < x1) {
    const int w = x0 >> 6;
    const int lo = x0 & 63;
    const int hi = (x1 - (w << 6)) < 64 ? x1 - (w << 6) : 64;
    uint64_t bits = row[w] >> lo;
    if (hi - lo < 64) bits &= (uint64_t{1} << (hi - lo)) - 1;
    total += std::popcount(bits);
    x0 = (w << 6) + hi;
  }
  return total;
}

// Mask of the valid bits in the last word of a row of `width` pixels.
inline uint64_t LastWordMask(int width) {
  const int used = width & 63;
  return used == 0 ? ~uint64_t{0} : (uint64_t{1} << used) - 1;
}

// Two words, 128 pixels: GCC and Clang vector extensions, which compile to SSE2 (AVX in the
// x86-64-v3 clone) and to NEON from this one source (on aarch64 the NEON type itself, so NEON
// intrinsics take it too). Loads and stores go through memcpy, so rows need no alignment.
#if defined(__aarch64__)
using Pair = uint64x2_t;
#else
using Pair = uint64_t __attribute__((vector_size(16)));
#endif

inline Pair Splat(uint64_t w) { return Pair{w, w}; }
inline Pair LoadPair(const uint64_t* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void StorePair(uint64_t* p, Pair v) { std::memcpy(p, &v, sizeof v); }
// {a[1], b[0]}: for each lane of b, the word before it when a is the pair before b; for each lane
// of a, the word after it.
inline Pair WordBefore(Pair a, Pair b) { return __builtin_shufflevector(a, b, 1, 2); }

// Each lane shifted left by kS pixels, the top kS bits of the word before it coming in at the
// bottom. On aarch64 a shift-left-and-insert does the shift and the OR in one instruction.
template <int kS>
inline Pair ShiftIn(Pair before, Pair a) {
#if defined(__aarch64__)
  return vsliq_n_u64(vshrq_n_u64(before, 64 - kS), a, kS);
#else
  return (a << kS) | (before >> (64 - kS));
#endif
}

// Eight byte-wise pixel counts of a 64-pixel word (each byte 0..8), SWAR: when the cells of a
// row are its bytes, one word gives eight cells' counts without a popcount per byte.
inline uint64_t ByteCounts(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  return (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
}

// The same for a pair of words: NEON counts the bits of each byte in one instruction.
inline Pair ByteCounts(Pair x) {
#if defined(__aarch64__)
  return vreinterpretq_u64_u8(vcntq_u8(vreinterpretq_u8_u64(x)));
#else
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  return (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
#endif
}

// out[i] = planes[0][i] & ... & planes[kCount - 1][i] for i < words, a pair of words a step.
template <int kCount>
inline void AndPlanesOf(const uint64_t* const* planes, uint64_t* out, size_t words) {
  size_t i = 0;
  for (; i + 2 <= words; i += 2) {
    Pair v = LoadPair(planes[0] + i);
    for (int r = 1; r < kCount; ++r) v &= LoadPair(planes[r] + i);
    StorePair(out + i, v);
  }
  for (; i < words; ++i) {
    uint64_t v = planes[0][i];
    for (int r = 1; r < kCount; ++r) v &= planes[r][i];
    out[i] = v;
  }
}

// The same for 1..8 planes (the tracker's persistent masks): the count is a constant in the loop,
// so the planes' loads are unrolled; out may be one of the planes.
inline void AndPlanes(const uint64_t* const* planes, int count, uint64_t* out, size_t words) {
  switch (count) {
    case 1: AndPlanesOf<1>(planes, out, words); break;
    case 2: AndPlanesOf<2>(planes, out, words); break;
    case 3: AndPlanesOf<3>(planes, out, words); break;
    case 4: AndPlanesOf<4>(planes, out, words); break;
    case 5: AndPlanesOf<5>(planes, out, words); break;
    case 6: AndPlanesOf<6>(planes, out, words); break;
    case 7: AndPlanesOf<7>(planes, out, words); break;
    default: AndPlanesOf<8>(planes, out, words); break;
  }
}

// dst[i] |= src[i] for i < words.
inline void OrInto(uint64_t* dst, const uint64_t* src, size_t words) {
  size_t i = 0;
  for (; i + 2 <= words; i += 2) StorePair(dst + i, LoadPair(dst + i) | LoadPair(src + i));
  for (; i < words; ++i) dst[i] |= src[i];
}

}  // namespace fs::vision
