// The colour target's threshold on one chroma row, in one vector pass (private to the vision
// module; target.cc runs the scalar rows around it).
#pragma once

#include <cstdint>

namespace fs::vision {

// lo <= value <= lo + span per plane, in unsigned 8-bit arithmetic (as target.cc's InRange).
struct ColourBounds {
  uint8_t y_min, y_span, u_min, u_span, v_min, v_span;
};

// Samples [0, done) of one row of planar chroma (u and v one byte a sample) with the luma of
// sample i at y_row[2 * i]: mask[i] = 1 where all three planes are in range, else 0, and the same
// flags packed LSB-first into bits[i / 64]. done is the largest multiple of 64 not above
// `samples`, or 0 on a CPU without the vector pass; y_row is read up to y_row[2 * done - 1].
int ColourRowVector(const uint8_t* y_row, const uint8_t* u, const uint8_t* v, int samples,
                    const ColourBounds& bounds, uint8_t* mask, uint64_t* bits);

}  // namespace fs::vision
