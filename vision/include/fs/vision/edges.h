// Where the frame has an edge, as a packed bit image (the persistent-edge evidence, design §2
// step 3, extended).
//
// A pixel is an edge when the luma step to its right or its lower neighbour is at least `step`
// (the last column and row compare with themselves: no edge). The tool tracker keeps this
// mask for the last few frames: an edge that stays put while the background moves is the held
// tool's silhouette, even where the tool itself fails |I - M| <= h (a steel fork mirrors each
// new scene, so its pixels change, but its outline does not move).
#pragma once

#include <cstdint>
#include <span>

#include "fs/vision/image.h"

namespace fs::vision {

// `row` is scratch of at least luma.width bytes; `out` is luma's size.
void EdgeMask(ImageView luma, int step, const BitImage& out, std::span<uint8_t> row);

}  // namespace fs::vision
