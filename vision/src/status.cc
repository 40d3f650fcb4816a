#include "fs/vision/status.h"

namespace fs::vision {

const char* Describe(InitError error) {
  switch (error) {
    case InitError::kNone:
      return "ok";
    case InitError::kBadSize:
      return "frame size out of range (1x1 .. 1280x720)";
    case InitError::kBadParameter:
      return "parameter out of range";
    case InitError::kArenaTooSmall:
      return "work memory smaller than BytesNeeded()";
  }
  return "unknown error";
}

}  // namespace fs::vision
