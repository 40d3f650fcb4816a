// WriteRealClip: the labelled frames, looped, into an AVI (OpenCV's built-in MJPG encoder) and
// the truth CSV.
#include <exception>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fs/bench/truth_file.h"
#include "fs/realclip/realclip.h"

namespace fs::realclip {
namespace {

std::string Size(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

// Every frame decoded (BGR), the same size and even, each label inside its frame.
Status LoadFrames(const std::string& dir, const std::vector<TipLabel>& labels,
                  const std::string& labels_path, std::vector<cv::Mat>& out) {
  out.clear();
  for (const TipLabel& label : labels) {
    const std::string path = (std::filesystem::path(dir) / label.file).string();
    cv::Mat frame = cv::imread(path, cv::IMREAD_COLOR);
    if (frame.empty()) {
      return Status::InvalidArgument("cannot decode " + path +
                                     " (a JPEG or PNG the build's OpenCV reads; replace the file)");
    }
    if (!out.empty() && frame.size() != out.front().size()) {
      return Status::InvalidArgument(path + " is " + Size(frame) + ", the first frame " +
                                     Size(out.front()) + " (every frame must be one size)");
    }
    if (frame.cols % 2 || frame.rows % 2) {
      return Status::InvalidArgument(path + " is " + Size(frame) +
                                     ": the width and height must be even (the bench converts "
                                     "to 4:2:0; crop the frames)");
    }
    if (label.in_view && (label.tip_x > frame.cols - 1 || label.tip_y > frame.rows - 1)) {
      return Status::InvalidArgument(labels_path + ": the tip of " + label.file +
                                     " is outside its " + Size(frame) +
                                     " frame (fix tip_x, tip_y)");
    }
    out.push_back(std::move(frame));
  }
  return {};
}

Result<WriteReport> Write(const RealClipSpec& spec, const std::string& video_path,
                          const std::string& truth_csv_path) {
  const Result<std::vector<std::string>> files = ListFrames(spec.frames_dir);
  if (!files.ok()) return files.status();
  std::vector<TipLabel> labels;
  if (Status bad = ReadLabels(spec.labels_path, labels); !bad.ok()) return bad;
  const Result<std::vector<TipLabel>> ordered =
      MatchLabels(files.value(), labels, spec.labels_path);
  if (!ordered.ok()) return ordered.status();
  std::vector<cv::Mat> frames;
  if (Status bad = LoadFrames(spec.frames_dir, ordered.value(), spec.labels_path, frames);
      !bad.ok()) {
    return bad;
  }

  cv::VideoWriter writer;
  // One stripe: the built-in encoder's bytes then do not depend on the thread count.
  const std::vector<int> params = {cv::VIDEOWRITER_PROP_QUALITY, kMjpegQuality,
                                   cv::VIDEOWRITER_PROP_NSTRIPES, 1};
  if (!writer.open(video_path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                   spec.fps, frames.front().size(), params)) {
    return Status::Unavailable("cannot open " + video_path +
                               " for writing (check that the folder exists and is writable)");
  }
  std::ofstream csv(truth_csv_path, std::ios::binary | std::ios::trunc);
  if (!csv) {
    return Status::Unavailable("cannot open " + truth_csv_path +
                               " for writing (check that the folder exists and is writable)");
  }
  csv << bench::kTruthCsvHeader << '\n';
  const int n = static_cast<int>(frames.size());
  const int total = spec.loops * n;
  for (int i = 0; i < total; ++i) {
    writer.write(frames[static_cast<size_t>(i % n)]);
    csv << bench::FormatTruthRow(TruthRowFor(i, ordered.value()[static_cast<size_t>(i % n)]))
        << '\n';
  }
  writer.release();
  csv.close();
  if (!csv) return Status::DataLoss("writing " + truth_csv_path + " failed (is the disk full?)");

  WriteReport report;
  report.frames = total;
  report.files = n;
  report.width = frames.front().cols;
  report.height = frames.front().rows;
  for (const TipLabel& label : ordered.value()) report.tool_in_view += label.in_view ? 1 : 0;
  return report;
}

}  // namespace

Status ValidateSpec(const RealClipSpec& spec) {
  if (spec.loops < 1 || spec.loops > 10000) {
    return Status::InvalidArgument("loops must be 1..10000 (got " + std::to_string(spec.loops) +
                                   ")");
  }
  if (!(spec.fps >= 1 && spec.fps <= 240)) return Status::InvalidArgument("fps must be 1..240");
  if (spec.frames_dir.empty()) return Status::InvalidArgument("the frames folder is not set");
  if (spec.labels_path.empty()) return Status::InvalidArgument("the labels file is not set");
  return {};
}

Result<WriteReport> WriteRealClip(const RealClipSpec& spec, const std::string& video_path,
                                  const std::string& truth_csv_path) {
  if (Status bad = ValidateSpec(spec); !bad.ok()) return bad.WithPrefix("bad clip spec: ");
  try {
    return Write(spec, video_path, truth_csv_path);
  } catch (const cv::Exception& e) {
    return Status::DataLoss("OpenCV failed writing " + video_path + ": " + e.err);
  } catch (const std::exception& e) {
    return Status::DataLoss("writing " + video_path + " failed: " + e.what());
  }
}

}  // namespace fs::realclip
