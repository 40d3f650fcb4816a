#include "fs/bench/truth_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace fs::bench {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    if (!cell.empty() && cell.back() == '\r') cell.pop_back();
    cells.push_back(cell);
  }
  return cells;
}

bool ToNumber(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(out);
}

// The CSV from `in`, named `path` in errors.
Status ReadTruthFrom(std::istream& in, const std::string& path, std::vector<TruthRow>& out) {
  std::string line;
  if (!std::getline(in, line)) {
    return Status::InvalidArgument(path +
                                   ":1: empty file (expected a header: frame,tip_x,tip_y,...)");
  }
  const std::vector<std::string> header = SplitCsv(line);
  auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int c_frame = column("frame");
  const int c_x = column("tip_x");
  const int c_y = column("tip_y");
  if (c_frame < 0 || c_x < 0 || c_y < 0) {
    return Status::InvalidArgument(path +
                                   ":1: header lacks frame, tip_x or tip_y (use the clip "
                                   "generator's format)");
  }
  // bench/run --csv writes frame, tip_x and tip_y too: compared with itself it scores 0 px.
  if (column("tool") >= 0 && column("cue") >= 0) {
    return Status::InvalidArgument(path +
                                   " is fingersight's own per-frame output (bench or run --csv), "
                                   "not ground truth (give the clip generator's .csv)");
  }
  const int c_tx = column("target_x");
  const int c_ty = column("target_y");
  const int c_ta = column("target_area");
  const int c_phase = column("phase");
  const int c_event = column("event");
  const int c_motion = column("motion_px");
  out.clear();
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != header.size()) {
      return Status::InvalidArgument(path + ":" + std::to_string(number) + ": " +
                                     std::to_string(cells.size()) + " cells, header has " +
                                     std::to_string(header.size()) + " (fix the row)");
    }
    TruthRow row;
    double frame = 0;
    auto number_at = [&](int col, double& v) { return col < 0 || ToNumber(cells[col], v); };
    if (!ToNumber(cells[c_frame], frame) || !number_at(c_x, row.tip_x) ||
        !number_at(c_y, row.tip_y) || !number_at(c_tx, row.target_x) ||
        !number_at(c_ty, row.target_y) || !number_at(c_ta, row.target_area) ||
        !number_at(c_motion, row.motion_px)) {
      return Status::InvalidArgument(path + ":" + std::to_string(number) +
                                     ": a number column holds text (fix the row)");
    }
    // A frame number outside int would make the conversion undefined (found by tests/fuzz).
    if (!(frame >= 0 && frame <= std::numeric_limits<int>::max() && frame == std::floor(frame))) {
      return Status::InvalidArgument(path + ":" + std::to_string(number) + ": frame '" +
                                     cells[c_frame] +
                                     "' is not a whole number 0..2147483647 (fix the row)");
    }
    row.frame = static_cast<int>(frame);
    if (c_phase >= 0) row.phase = cells[c_phase];
    if (c_event >= 0) row.event = cells[c_event];
    out.push_back(row);
  }
  return {};
}

}  // namespace

std::string FormatTruthRow(const TruthRow& row) {
  char numbers[128];
  std::snprintf(numbers, sizeof(numbers), "%d,%.1f,%.1f,%.1f,%.1f,%.0f,", row.frame, row.tip_x,
                row.tip_y, row.target_x, row.target_y, row.target_area);
  char motion[32];
  std::snprintf(motion, sizeof(motion), "%.2f", row.motion_px);
  return std::string(numbers) + row.phase + "," + row.event + "," + motion;
}

Status ReadTruth(const std::string& path, std::vector<TruthRow>& out) {
  std::ifstream in(path);
  if (!in) {
    return Status::NotFound("cannot open ground truth " + path +
                            ": no such file (check the --truth path)");
  }
  return ReadTruthFrom(in, path, out);
}

Status ReadTruthText(const std::string& text, const std::string& origin,
                     std::vector<TruthRow>& out) {
  std::istringstream in(text);
  return ReadTruthFrom(in, origin, out);
}

Status CheckTruthCoversClip(const std::string& path, const std::vector<TruthRow>& truth,
                            int64_t clip_frames) {
  if (truth.empty() || clip_frames <= 0) return {};
  int64_t last = -1;
  for (const TruthRow& r : truth) last = std::max<int64_t>(last, r.frame);
  if (last + 1 == clip_frames) return {};
  return Status::InvalidArgument(path + " has rows for frames 0-" + std::to_string(last) +
                                 ", the clip has " + std::to_string(clip_frames) +
                                 " frames (the truth of another clip? give the clip's own .csv)");
}

void ScaleTruth(std::vector<TruthRow>& rows, int file_width, int file_height, int width,
                int height) {
  if (file_width <= 0 || file_height <= 0 || (file_width == width && file_height == height)) return;
  const double sx = static_cast<double>(width) / file_width;
  const double sy = static_cast<double>(height) / file_height;
  const auto scale = [](double& v, double s) {
    if (v >= 0) v = (v + 0.5) * s - 0.5;
  };
  for (TruthRow& r : rows) {
    scale(r.tip_x, sx);
    scale(r.tip_y, sy);
    scale(r.target_x, sx);
    scale(r.target_y, sy);
    r.target_area *= sx * sy;
    if (r.motion_px > 0) r.motion_px *= std::sqrt(sx * sy);
  }
}

}  // namespace fs::bench
