// Where the frame has an edge, as a packed bit image (the persistent-edge evidence, design §2
// step 3, extended).
//
// A pixel is an edge when the luma step to its right or its lower neighbour is at least `step`
// (the last column and row compare with themselves: no edge). The tool tracker keeps this
// mask for the last few frames: an edge that stays put while the background moves is the held
// tool's silhouette, even where the tool itself fails |I - M| <= h (a steel fork mirrors each
// new scene, so its pixels change, but its outline does not move).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "fs/vision/image.h"

namespace fs::vision {

// `row` is scratch of at least luma.width bytes; `out` is luma's size.
void EdgeMask(ImageView luma, int step, const BitImage& out, std::span<uint8_t> row);

// EdgeMask's bit at one pixel, for a few pixels where a whole mask would be waste.
inline bool EdgeAt(ImageView luma, int x, int y, int step) {
  const uint8_t* here = luma.Row(y);
  const uint8_t* below = y + 1 < luma.height ? luma.Row(y + 1) : here;
  const int right = x + 1 < luma.width ? here[x + 1] : here[x];
  return std::abs(right - here[x]) >= step || std::abs(below[x] - here[x]) >= step;
}

// An edge within `slack` pixels of (x, y) (EdgeMask's bit dilated by a 2 * slack + 1 square).
bool EdgeNear(ImageView luma, int x, int y, int step, int slack);

}  // namespace fs::vision
