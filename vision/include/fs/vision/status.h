// Why an Init() failed. Kernels cannot fail once initialised: every per-frame call is total.
#pragma once

#include <cstdint>

namespace fs::vision {

enum class InitError : uint8_t {
  kNone,
  kBadSize,        // frame size zero, odd where 4:2:0 needs even, or above kMaxWidth x kMaxHeight
  kBadParameter,   // a parameter outside its documented range
  kArenaTooSmall,  // the owner reserved fewer bytes than BytesNeeded() said
};

// A short lower-case phrase for error lines, e.g. "frame size out of range".
const char* Describe(InitError error);

}  // namespace fs::vision
