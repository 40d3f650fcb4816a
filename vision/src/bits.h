// Bit-row helpers shared by the kernels (private to the vision module).
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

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

}  // namespace fs::vision
