// The labels CSV (ReadLabels), the frame files of a folder (ListFrames), their match
// (MatchLabels) and the truth row of a labelled frame (TruthRowFor).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "fs/realclip/realclip.h"

namespace fs::realclip {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  // "a,b," has three cells, the last empty (getline drops it).
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string Trim(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  size_t start = 0;
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start]))) ++start;
  return text.substr(start);
}

bool ToNumber(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(out);
}

Status ReadLabelsFrom(std::istream& in, const std::string& path, std::vector<TipLabel>& out) {
  out.clear();
  std::string line;
  if (!std::getline(in, line)) {
    return Status::InvalidArgument(path +
                                   ":1: empty file (expected a header: file,tip_x,tip_y,in_view)");
  }
  std::vector<std::string> header = SplitCsv(line);
  for (std::string& name : header) name = Trim(name);
  auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int c_file = column("file");
  const int c_x = column("tip_x");
  const int c_y = column("tip_y");
  const int c_view = column("in_view");
  if (c_file < 0 || c_x < 0 || c_y < 0 || c_view < 0) {
    return Status::InvalidArgument(path +
                                   ":1: header lacks file, tip_x, tip_y or in_view (the first "
                                   "line must name them: file,tip_x,tip_y,in_view)");
  }
  std::set<std::string> seen;
  for (int number = 2; std::getline(in, line); ++number) {
    if (Trim(line).empty()) continue;
    std::vector<std::string> cells = SplitCsv(line);
    for (std::string& cell : cells) cell = Trim(cell);
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (cells.size() != header.size()) {
      return Status::InvalidArgument(where + std::to_string(cells.size()) + " cells, header has " +
                                     std::to_string(header.size()) + " (fix the row)");
    }
    TipLabel label;
    label.file = cells[c_file];
    if (label.file.empty() || label.file.find('/') != std::string::npos || label.file == "." ||
        label.file == "..") {
      return Status::InvalidArgument(where + "file '" + label.file +
                                     "' is not a bare file name (name a frame in the frames "
                                     "folder, without a folder)");
    }
    if (!seen.insert(label.file).second) {
      return Status::InvalidArgument(where + label.file +
                                     " is labelled twice (keep one row per frame)");
    }
    if (!ToNumber(cells[c_x], label.tip_x) || !ToNumber(cells[c_y], label.tip_y)) {
      return Status::InvalidArgument(where + "tip_x or tip_y is not a number (got '" + cells[c_x] +
                                     "', '" + cells[c_y] + "')");
    }
    if (cells[c_view] != "0" && cells[c_view] != "1") {
      return Status::InvalidArgument(where +
                                     "in_view must be 1 (tool in the frame) or 0 (not), "
                                     "got '" +
                                     cells[c_view] + "'");
    }
    label.in_view = cells[c_view] == "1";
    if (label.in_view && (label.tip_x < 0 || label.tip_y < 0)) {
      return Status::InvalidArgument(where +
                                     "a tip in view needs tip_x, tip_y >= 0 (or set "
                                     "in_view to 0)");
    }
    if (!label.in_view && (label.tip_x != -1 || label.tip_y != -1)) {
      return Status::InvalidArgument(where +
                                     "a tool out of view has tip -1,-1 (or set in_view "
                                     "to 1)");
    }
    out.push_back(label);
  }
  if (out.empty()) {
    return Status::InvalidArgument(path + ": no label rows after the header (one row per frame)");
  }
  return {};
}

bool IsFrameFile(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

}  // namespace

Status ReadLabels(const std::string& path, std::vector<TipLabel>& out) {
  std::ifstream in(path);
  if (!in) {
    return Status::NotFound("cannot open labels " + path +
                            ": no such file (check the --labels path)");
  }
  return ReadLabelsFrom(in, path, out);
}

Status ReadLabelsText(const std::string& text, const std::string& origin,
                      std::vector<TipLabel>& out) {
  std::istringstream in(text);
  return ReadLabelsFrom(in, origin, out);
}

Result<std::vector<std::string>> ListFrames(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return Status::NotFound("frames folder " + dir + " is not a folder (check the --frames path)");
  }
  std::vector<std::string> names;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec) && IsFrameFile(it->path())) {
      names.push_back(it->path().filename().string());
    }
  }
  if (ec) {
    return Status::NotFound("cannot list " + dir + ": " + ec.message() +
                            " (check the --frames path and its permissions)");
  }
  if (names.empty()) {
    return Status::InvalidArgument("no frames (*.jpg, *.jpeg, *.png) in " + dir +
                                   " (point --frames at the folder of frames)");
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<std::vector<TipLabel>> MatchLabels(const std::vector<std::string>& frames,
                                          const std::vector<TipLabel>& labels,
                                          const std::string& labels_path) {
  std::map<std::string, const TipLabel*> by_file;
  for (const TipLabel& label : labels) by_file[label.file] = &label;
  std::vector<TipLabel> ordered;
  std::set<std::string> frame_set(frames.begin(), frames.end());
  for (const std::string& frame : frames) {
    const auto it = by_file.find(frame);
    if (it == by_file.end()) {
      return Status::InvalidArgument(labels_path + ": no label for frame " + frame +
                                     " (add a row: " + frame + ",TIP_X,TIP_Y,1 or " + frame +
                                     ",-1,-1,0)");
    }
    ordered.push_back(*it->second);
  }
  for (const TipLabel& label : labels) {
    if (frame_set.count(label.file) == 0) {
      return Status::InvalidArgument(labels_path + ": " + label.file +
                                     " is labelled but is not a frame in the frames folder "
                                     "(fix the name or drop the row)");
    }
  }
  return ordered;
}

bench::TruthRow TruthRowFor(int frame, const TipLabel& label) {
  bench::TruthRow row;
  row.frame = frame;
  row.tip_x = label.in_view ? label.tip_x : -1;
  row.tip_y = label.in_view ? label.tip_y : -1;
  row.target_x = -1;
  row.target_y = -1;
  row.target_area = 0;
  row.phase = "none";
  row.event = "none";
  row.motion_px = kUnmeasuredMotionPx;
  return row;
}

}  // namespace fs::realclip
