// WriteClip: a clip's frames into an AVI (OpenCV's built-in MJPG encoder) and its truth CSV.
#include <exception>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fs/bench/truth_file.h"
#include "fs/clipgen/clipgen.h"

namespace fs::clipgen {
namespace {

// Opens the writers, then renders every frame into them.
Result<WriteReport> Write(const ClipSpec& spec, const std::string& video_path,
                          const std::string& truth_csv_path) {
  cv::VideoWriter writer;
  // One stripe: the built-in encoder's bytes then do not depend on the thread count.
  const std::vector<int> params = {cv::VIDEOWRITER_PROP_QUALITY, 90, cv::VIDEOWRITER_PROP_NSTRIPES,
                                   1};
  if (!writer.open(video_path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                   spec.fps, cv::Size(spec.width, spec.height), params)) {
    return Status::Unavailable("cannot open " + video_path +
                               " for writing (check that the folder exists and is writable)");
  }
  std::ofstream csv(truth_csv_path, std::ios::binary | std::ios::trunc);
  if (!csv) {
    return Status::Unavailable("cannot open " + truth_csv_path +
                               " for writing (check that the folder exists and is writable)");
  }
  csv << bench::kTruthCsvHeader << '\n';
  ClipGenerator generator(spec);
  cv::Mat frame;
  bench::TruthRow row;
  int frames = 0;
  while (generator.Next(frame, row)) {
    writer.write(frame);
    csv << bench::FormatTruthRow(row) << '\n';
    ++frames;
  }
  writer.release();
  csv.close();
  if (!csv) return Status::DataLoss("writing " + truth_csv_path + " failed (is the disk full?)");
  return WriteReport{frames, generator.photo_fallback()};
}

}  // namespace

Result<WriteReport> WriteClip(const ClipSpec& spec, const std::string& video_path,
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

}  // namespace fs::clipgen
