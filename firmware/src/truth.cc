#include "fs/firmware/truth.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace fs::firmware {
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

}  // namespace

drivers::Status ReadTruth(const std::string& path, std::vector<TruthRow>& out) {
  std::ifstream in(path);
  if (!in) {
    return drivers::Status::Error("cannot open ground truth " + path +
                                  ": no such file (check the --truth path)");
  }
  std::string line;
  if (!std::getline(in, line)) {
    return drivers::Status::Error(path +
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
    return drivers::Status::Error(path +
                                  ":1: header lacks frame, tip_x or tip_y (use the clip "
                                  "generator's format)");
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
      return drivers::Status::Error(path + ":" + std::to_string(number) + ": " +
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
      return drivers::Status::Error(path + ":" + std::to_string(number) +
                                    ": a number column holds text (fix the row)");
    }
    row.frame = static_cast<int>(frame);
    if (c_phase >= 0) row.phase = cells[c_phase];
    if (c_event >= 0) row.event = cells[c_event];
    out.push_back(row);
  }
  return {};
}

TipAccuracy CompareTips(const std::vector<FrameRecord>& records, const std::vector<TruthRow>& truth,
                        int warmup) {
  TipAccuracy acc;
  std::vector<double> errors;
  const size_t n = std::min(records.size(), truth.size());
  for (size_t i = static_cast<size_t>(warmup); i < n; ++i) {
    const TruthRow& t = truth[i];
    if (t.tip_x < 0 || t.tip_y < 0) continue;
    ++acc.frames;
    const FrameRecord& r = records[i];
    if (r.tool == vision::ToolState::kNone) continue;
    ++acc.detected;
    const double e = std::hypot(r.tip.x - t.tip_x, r.tip.y - t.tip_y);
    errors.push_back(e);
    if (e > TipAccuracy::kWrongTipPx) ++acc.wrong;
  }
  if (errors.empty()) return acc;
  double sum = 0;
  for (double e : errors) sum += e;
  acc.mean_px = sum / static_cast<double>(errors.size());
  double var = 0;
  for (double e : errors) var += (e - acc.mean_px) * (e - acc.mean_px);
  acc.std_px = std::sqrt(var / static_cast<double>(errors.size()));
  std::sort(errors.begin(), errors.end());
  acc.median_px = errors[errors.size() / 2];
  acc.p90_px = errors[std::min(errors.size() - 1, errors.size() * 9 / 10)];
  return acc;
}

}  // namespace fs::firmware
