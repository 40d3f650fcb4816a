#include "fs/vision/edges.h"

#include "bits.h"
#include "fs/base/vector_clones.h"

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

}  // namespace fs::vision
