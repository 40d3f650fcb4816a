#include "fs/drivers/video_file_source.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <system_error>

namespace fs::drivers {

struct VideoFileSource::Impl {
  cv::VideoCapture capture;
  cv::Mat bgr;
  cv::Mat scaled;  // the fit's output, allocated once by the first resize
  cv::Mat i420;    // (h * 3 / 2) x w, allocated once by the first conversion
  uint64_t next = 0;
  double fps = 30;
  int api = cv::CAP_ANY;
  std::string path;
};

VideoFileSource::VideoFileSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VideoFileSource::~VideoFileSource() = default;

Result<std::unique_ptr<VideoFileSource>> VideoFileSource::Open(const std::string& path,
                                                               int max_width, int max_height,
                                                               int fit_width, int fit_height) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return Status::NotFound("cannot open video " + path + ": no such file (check the path)");
  }
  if (std::filesystem::is_directory(path, ec)) {
    return Status::InvalidArgument("cannot open video " + path +
                                   ": it is a directory (give a video file)");
  }
  if (std::filesystem::file_size(path, ec) == 0) {
    return Status::InvalidArgument("cannot open video " + path +
                                   ": the file is empty (re-record or "
                                   "regenerate it)");
  }
  auto impl = std::make_unique<Impl>();
  // FFmpeg is what OpenCV picks first for files anyway; naming it keeps a bad file from falling
  // through to GStreamer and the image-sequence reader, which print pages of warnings before
  // our one line. OpenCV's own log is silenced while it tries.
  const cv::utils::logging::LogLevel level =
      cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  const int api =
      cv::videoio_registry::hasBackend(cv::CAP_FFMPEG) ? int{cv::CAP_FFMPEG} : int{cv::CAP_ANY};
  impl->api = api;
  impl->path = path;
  const bool opened = impl->capture.open(path, api) && impl->capture.isOpened();
  cv::utils::logging::setLogLevel(level);
  if (!opened) {
    return Status::InvalidArgument(
        "cannot open video " + path +
        ": not a video OpenCV can decode (use .avi/.mp4/.mkv with a common codec)");
  }
  // Read the first frame now so a broken file fails here, not halfway through a run.
  if (!impl->capture.read(impl->bgr) || impl->bgr.empty()) {
    return Status::DataLoss("cannot read video " + path +
                            ": no decodable frame (file truncated or "
                            "corrupt; re-record it)");
  }
  const int file_w = impl->bgr.cols;
  const int file_h = impl->bgr.rows;
  int w = file_w;
  int h = file_h;
  if (fit_width > 0 && fit_height > 0 && (w > fit_width || h > fit_height)) {
    // One factor for both axes (no stretch), rounded down to even sizes for 4:2:0.
    const double s =
        std::min(static_cast<double>(fit_width) / w, static_cast<double>(fit_height) / h);
    w = std::max(2, static_cast<int>(w * s) / 2 * 2);
    h = std::max(2, static_cast<int>(h * s) / 2 * 2);
  }
  if (w > max_width || h > max_height) {
    return Status::OutOfRange("video " + path + " is " + std::to_string(w) + "x" +
                              std::to_string(h) + ", above the " + std::to_string(max_width) + "x" +
                              std::to_string(max_height) +
                              " the runtime is built for (scale it down on input: "
                              "camera.fit_width and camera.fit_height)");
  }
  if (w % 2 != 0 || h % 2 != 0) {
    return Status::InvalidArgument("video " + path + " is " + std::to_string(w) + "x" +
                                   std::to_string(h) +
                                   ": 4:2:0 frames need an even width and height (crop one pixel)");
  }
  double fps = impl->capture.get(cv::CAP_PROP_FPS);
  if (!(fps > 0.5 && fps < 1000)) fps = 30;  // some containers do not say; cameras default to 30
  impl->fps = fps;
  auto source = std::unique_ptr<VideoFileSource>(new VideoFileSource(std::move(impl)));
  source->info_.name = "video file " + path;
  source->info_.width = w;
  source->info_.height = h;
  source->info_.fps = fps;
  source->info_.file_width = file_w;
  source->info_.file_height = file_h;
  const double count = source->impl_->capture.get(cv::CAP_PROP_FRAME_COUNT);
  source->info_.frame_count = count > 0 ? static_cast<int64_t>(count) : -1;
  return source;
}

ReadResult VideoFileSource::Read(Frame& frame) {
  Impl& s = *impl_;
  // The first frame was decoded by Open().
  if (s.next > 0 && !s.capture.read(s.bgr)) return ReadResult::kEnd;
  if (s.bgr.empty()) return ReadResult::kEnd;
  if (s.bgr.cols != info_.file_width || s.bgr.rows != info_.file_height) {
    error_ = info_.name + ": frame " + std::to_string(s.next) + " changes size to " +
             std::to_string(s.bgr.cols) + "x" + std::to_string(s.bgr.rows) +
             " (re-encode the clip at one size)";
    return ReadResult::kError;
  }
  if (s.bgr.channels() == 1) cv::cvtColor(s.bgr, s.bgr, cv::COLOR_GRAY2BGR);
  const cv::Mat* bgr = &s.bgr;
  if (info_.width != info_.file_width || info_.height != info_.file_height) {
    // INTER_AREA: the average over each output pixel's footprint, no aliasing on a downscale.
    cv::resize(s.bgr, s.scaled, cv::Size(info_.width, info_.height), 0, 0, cv::INTER_AREA);
    bgr = &s.scaled;
  }
  cv::cvtColor(*bgr, s.i420, cv::COLOR_BGR2YUV_I420);
  const int w = info_.width;
  const int h = info_.height;
  frame.width = w;
  frame.height = h;
  frame.format = PixelFormat::kI420;
  frame.y = s.i420.data;
  frame.y_stride = w;
  frame.u = s.i420.data + static_cast<size_t>(w) * h;
  frame.v = frame.u + static_cast<size_t>(w / 2) * (h / 2);
  frame.chroma_stride = w / 2;
  frame.sequence = s.next;
  frame.timestamp_us = static_cast<int64_t>(static_cast<double>(s.next) * 1e6 / s.fps + 0.5);
  ++s.next;
  return ReadResult::kFrame;
}

Status VideoFileSource::Restart() {
  // Reopening works for every container; seeking to frame 0 does not in all of them.
  Impl& s = *impl_;
  s.next = 0;
  if (!s.capture.open(s.path, s.api) || !s.capture.read(s.bgr) || s.bgr.empty()) {
    s.bgr.release();
    return Status::NotFound("cannot reopen video " + s.path + " to play it again (was it moved?)");
  }
  return {};
}

}  // namespace fs::drivers
