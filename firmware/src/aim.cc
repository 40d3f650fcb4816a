#include "fs/firmware/aim.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <utility>

#include "fs/base/frame_size.h"
#include "fs/firmware/wearer_profile.h"

namespace fs::firmware {
namespace {

// Our line in the profile's leading comments; replaced, not repeated, on every run.
constexpr std::string_view kMarker = "# fingersight calibrate:";

}  // namespace

double InterquartileMean(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t drop = values.size() >= 4 ? values.size() / 4 : 0;
  double sum = 0;
  for (size_t i = drop; i < values.size() - drop; ++i) sum += values[i];
  return sum / static_cast<double>(values.size() - 2 * drop);
}

double InterquartileRange(std::vector<double> values) {
  if (values.size() < 4) return 0;
  std::sort(values.begin(), values.end());
  return values[values.size() * 3 / 4] - values[values.size() / 4];
}

void FinishAim(int deadband_px, int max_px, AimMeasure& m) {
  const double length = std::hypot(m.dx, m.dy);
  m.zeroed = length < deadband_px;
  m.clamped = !m.zeroed && length > max_px;
  if (m.zeroed) {
    m.aim_dx = 0;
    m.aim_dy = 0;
    return;
  }
  // Shortened along the same direction; rounding may leave it up to half a pixel longer.
  const double scale = m.clamped ? max_px / length : 1.0;
  m.aim_dx = static_cast<int>(std::lround(m.dx * scale));
  m.aim_dy = static_cast<int>(std::lround(m.dy * scale));
}

AimMeasure MeasureAim(const std::vector<double>& xs, const std::vector<double>& ys, int width,
                      const AimParams& params) {
  AimMeasure m;
  m.used = static_cast<int>(std::min(xs.size(), ys.size()));
  if (m.used < params.min_frames || width <= 0) {
    m.too_few = true;
    return m;
  }
  // The guidance keys are px at 640x480.
  const double to_reference = static_cast<double>(kReferenceWidthPx) / width;
  m.dx = InterquartileMean(xs) * to_reference;
  m.dy = InterquartileMean(ys) * to_reference;
  m.spread_px = std::max(InterquartileRange(xs), InterquartileRange(ys)) * to_reference;
  m.moved = m.spread_px > params.max_spread_px;
  if (!m.moved) FinishAim(params.deadband_px, params.max_px, m);
  return m;
}

Status WriteAimProfile(const std::string& path, int aim_dx, int aim_dy, const std::string& note) {
  const std::pair<std::string_view, int64_t> values[] = {{"aim_dx", aim_dx}, {"aim_dy", aim_dy}};
  std::string line = std::string(kMarker) + " guidance.aim_dx, aim_dy (reach mode, px at 640x480)";
  line += note.empty() ? std::string() : "; " + note;
  return UpdateWearerProfile(path, "guidance", values, kMarker, line + "\n");
}

}  // namespace fs::firmware
