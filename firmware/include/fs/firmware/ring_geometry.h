// The one home of the ring's geometry: how a direction in the camera image becomes a direction
// on the ring (the camera is mounted `rotation` degrees clockwise and maybe mirrored), and back,
// and which way each tactor points. The policy turns image errors into cues with it; the
// annotated video turns cues back into image arrows with it, so the two cannot disagree.
#pragma once

#include "fs/base/ring.h"

namespace fs::firmware {

// x right, y down (image coordinates), in the image or in the ring's frame.
struct Vec2 {
  double x = 0;
  double y = 0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

// guidance.rotation (0, 90, 180, 270: clockwise) and guidance.mirror. Other rotations are
// treated as 0 (the key table allows only these four).
struct Mounting {
  int rotation_deg = 0;
  bool mirror = false;
};

// Rotate clockwise by the mounting (y down, so 90 maps right (1, 0) to down (0, 1)), then mirror.
inline Vec2 ImageToRing(Vec2 v, Mounting m) {
  Vec2 r = v;
  switch (m.rotation_deg) {
    case 90:
      r = {-v.y, v.x};
      break;
    case 180:
      r = {-v.x, -v.y};
      break;
    case 270:
      r = {v.y, -v.x};
      break;
    default:
      break;
  }
  if (m.mirror) r.x = -r.x;
  return r;
}

// The inverse: undo the mirror, then the rotation.
inline Vec2 RingToImage(Vec2 r, Mounting m) {
  if (m.mirror) r.x = -r.x;
  switch (m.rotation_deg) {
    case 90:
      return {r.y, -r.x};
    case 180:
      return {-r.x, -r.y};
    case 270:
      return {-r.y, r.x};
    default:
      return r;
  }
}

// The unit vector a tactor stands for in the ring's frame: up (0, -1), right (1, 0), ...
inline Vec2 TactorVector(Tactor t) {
  switch (t) {
    case Tactor::kUp:
      return {0, -1};
    case Tactor::kRight:
      return {1, 0};
    case Tactor::kDown:
      return {0, 1};
    case Tactor::kLeft:
      return {-1, 0};
  }
  return {};
}

}  // namespace fs::firmware
