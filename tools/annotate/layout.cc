// The parts of annotate.h every build has (no video I/O): the HUD layout and the still's frame.
#include <algorithm>
#include <cmath>

#include "fs/annotate/annotate.h"
#include "fs/base/frame_size.h"

namespace fs::annotate {

using firmware::Cue;
using firmware::FrameRecord;
using firmware::Motion;
using vision::ToolState;

Layout HudLayout(cv::Size frame, Hand hand) {
  const double s = ReferenceScale(frame.width);
  const auto px = [s](double v) { return static_cast<int>(std::lround(v * s)); };
  Layout l;
  l.top_bar = {0, 0, frame.width, px(22)};
  l.legend = {0, l.top_bar.height, frame.width, px(18)};
  const int w = px(84);
  const int h = px(100);
  const int margin = px(6);
  const int y = frame.height - h - margin;
  if (hand == Hand::kRight) {
    l.tactor_panel = {margin, y, w, h};
    l.quadrant_panel = {2 * margin + w, y, w, h};
  } else {
    l.tactor_panel = {frame.width - w - margin, y, w, h};
    l.quadrant_panel = {frame.width - 2 * (w + margin), y, w, h};
  }
  return l;
}

cv::Point TactorCentre(const Layout& layout, int line) {
  static constexpr int kDx[] = {0, 1, 0, -1};
  static constexpr int kDy[] = {-1, 0, 1, 0};
  const cv::Rect& p = layout.tactor_panel;
  const double reach = p.width * 0.32;
  const int l = std::clamp(line, 0, 3);
  return {static_cast<int>(std::lround(p.x + p.width / 2.0 + kDx[l] * reach)),
          static_cast<int>(std::lround(p.y + p.width / 2.0 + kDy[l] * reach))};
}

int TactorRadius(const Layout& layout) {
  return static_cast<int>(std::lround(layout.tactor_panel.width * 0.11));
}

int InterestingFrame(std::span<const FrameRecord> records) {
  for (const FrameRecord& r : records) {
    if (r.motion != Motion::kNone) return r.frame;
  }
  for (const FrameRecord& r : records) {
    if (r.tool == ToolState::kTracking && r.target && r.cue != Cue::kNone) return r.frame;
  }
  for (const FrameRecord& r : records) {
    if (r.tool != ToolState::kNone) return r.frame;
  }
  return static_cast<int>(records.size() / 2);
}

}  // namespace fs::annotate
