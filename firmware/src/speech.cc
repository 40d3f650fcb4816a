#include "fs/firmware/speech.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fs/base/frame_size.h"
#include "fs/firmware/ring_geometry.h"

namespace fs::firmware {
namespace {

// tan(22.5 deg): beyond it a direction is nearer a diagonal than an axis.
constexpr double kDiagonal = 0.41421356;

// Appends `text` to out[0..len) within capacity, always NUL-terminated.
void Append(std::span<char> out, size_t& len, const char* text) {
  if (out.empty()) return;
  const size_t room = out.size() - 1 - len;
  const size_t n = std::min(room, std::strlen(text));
  std::memcpy(out.data() + len, text, n);
  len += n;
  out[len] = '\0';
}

}  // namespace

const char* StatePhrase(Cue state) {
  switch (state) {
    case Cue::kReady:
      return "ready";
    case Cue::kCameraLost:
      return "camera lost";
    case Cue::kCameraBack:
      return "camera back";
    case Cue::kToolFound:
      return "tool found";
    case Cue::kToolLost:
      return "tool lost";
    case Cue::kPaused:
      return "paused";
    case Cue::kResumed:
      return "resumed";
    case Cue::kModeTool:
      return "tool mode";
    case Cue::kModeReach:
      return "reach mode";
    case Cue::kFault:
      return "tactor fault";
    default:
      return nullptr;
  }
}

size_t DescribeScene(const FrameRecord& record, Mode mode, const GuidanceParams& guidance,
                     int width, int height, std::span<char> out) {
  size_t len = 0;
  if (out.empty()) return 0;
  out[0] = '\0';
  if (!record.target) {
    Append(out, len, "no target in view");
    return len;
  }
  vision::Point ref;
  if (mode == Mode::kTool) {
    if (record.tool == vision::ToolState::kNone || record.tip.x < 0) {
      Append(out, len, "no tool in view");
      return len;
    }
    ref = record.tip;
  } else {
    ref = AimPoint(guidance, width, height);
  }
  const double scale = ReferenceScale(width);
  const double ex = record.target_x - ref.x;
  const double ey = record.target_y - ref.y;
  if (std::hypot(ex, ey) <= guidance.on_target_px * scale) {
    Append(out, len, "on target");
  } else {
    // The same turn as the policy's (Policy::Direction), so "up" is the up tactor.
    const Vec2 r = ImageToRing({ex, ey}, {guidance.rotation, guidance.mirror});
    const double ax = std::abs(r.x), ay = std::abs(r.y);
    const char* vertical = r.y < 0 ? "up" : "down";
    const char* horizontal = r.x < 0 ? "left" : "right";
    Append(out, len, "target ");
    if (ay >= ax) {
      Append(out, len, vertical);
      if (ax >= kDiagonal * ay) {
        Append(out, len, " and ");
        Append(out, len, horizontal);
      }
    } else {
      // Vertical first whenever both are named: "up and left", as a person says it.
      if (ay >= kDiagonal * ax) {
        Append(out, len, vertical);
        Append(out, len, " and ");
      }
      Append(out, len, horizontal);
    }
  }
  const double area_scale = scale * scale;
  const char* distance = record.target_area >= guidance.near_area * area_scale  ? "near"
                         : record.target_area >= guidance.mid_area * area_scale ? "mid"
                                                                                : "far";
  Append(out, len, ", ");
  Append(out, len, distance);
  return len;
}

}  // namespace fs::firmware
