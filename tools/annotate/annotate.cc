#include "fs/annotate/annotate.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <vector>

#include "fs/base/frame_size.h"
#include "fs/bench/clip_time.h"
#include "fs/drivers/video_file_source.h"
#include "fs/firmware/frame_view.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/ring_geometry.h"
#include "fs/vision/analyzer.h"
#include "painter.h"

namespace fs::annotate {
namespace {

using bench::ClipTimeUs;
using firmware::Cue;
using firmware::FrameRecord;
using firmware::LineOf;
using firmware::Motion;
using vision::ToolReason;
using vision::ToolState;

// How long a cue stays drawn after the frame that started it: a direction pulse is 90 ms and
// repeats every 500 ms; sequences and the alert last up to about a second.
constexpr double kDirectionShowS = 0.4;
constexpr double kSequenceShowS = 1.0;
constexpr double kMotionShowS = 1.2;  // the verdict label, from the verdict frame on

const cv::Scalar kBlack{0, 0, 0};
const cv::Scalar kWhite{255, 255, 255};
const cv::Scalar kGrey{150, 150, 150};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Extension(const std::string& path) {
  return Lower(std::filesystem::path(path).extension().string());
}

// "" when the directory `path` would be written into exists.
std::string MissingDirectory(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (parent.empty() || std::filesystem::is_directory(parent, ec)) return {};
  return parent.string();
}

// Per line, the [on, off) intervals of the edge log.
class TactorTimeline {
 public:
  explicit TactorTimeline(std::span<const drivers::Edge> edges) {
    std::array<int64_t, kTactorCount> on_at{};
    std::array<bool, kTactorCount> on{};
    for (const drivers::Edge& e : edges) {
      if (e.line >= kTactorCount) continue;
      if (e.on && !on[e.line]) {
        on[e.line] = true;
        on_at[e.line] = e.t_us;
      } else if (!e.on && on[e.line]) {
        on[e.line] = false;
        intervals_[e.line].push_back({on_at[e.line], e.t_us});
      }
    }
    for (size_t l = 0; l < on.size(); ++l) {
      if (on[l]) intervals_[l].push_back({on_at[l], INT64_MAX});
    }
  }
  // Whether the line was on at any time in [t0, t1).
  bool OnDuring(int line, int64_t t0, int64_t t1) const {
    for (const auto& [on, off] : intervals_[static_cast<size_t>(line)]) {
      if (on < t1 && off > t0) return true;
    }
    return false;
  }

 private:
  std::array<std::vector<std::pair<int64_t, int64_t>>, kTactorCount> intervals_;
};

// The video writer for `path`, with the codec chain for its extension.
struct Writer {
  cv::VideoWriter video;
  std::string path;
  std::string codec;
  std::string note;
};

Status OpenWriter(const std::string& path, double fps, cv::Size size, Writer& w) {
  const std::string ext = Extension(path);
  const auto try_open = [&](const std::string& p, int api, const char* fourcc) {
    // MJPG at the clip generator's quality; the FFmpeg encoders keep their defaults.
    const std::vector<int> params = api == cv::CAP_OPENCV_MJPEG
                                        ? std::vector<int>{cv::VIDEOWRITER_PROP_QUALITY, 90}
                                        : std::vector<int>{};
    w.video.open(p, api, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
                 size, params);
    if (!w.video.isOpened()) return false;
    w.path = p;
    w.codec = fourcc;
    return true;
  };
  if (ext == ".avi") {
    if (try_open(path, cv::CAP_OPENCV_MJPEG, "MJPG")) return {};
    return Status::Unavailable("cannot write " + path +
                               ": OpenCV's MJPG writer would not open it (check the --annotate "
                               "directory is writable)");
  }
  if (ext != ".mp4") {
    return Status::InvalidArgument("cannot write " + path + ": unknown video type '" + ext +
                                   "' (use --annotate OUT.mp4 or OUT.avi)");
  }
  // H.264 plays in browsers and players everywhere; MPEG-4 part 2 is the fallback encoder that
  // OpenCV's FFmpeg backend nearly always has.
  if (try_open(path, cv::CAP_FFMPEG, "avc1") || try_open(path, cv::CAP_FFMPEG, "mp4v")) return {};
  const std::string avi = std::filesystem::path(path).replace_extension(".avi").string();
  if (try_open(avi, cv::CAP_OPENCV_MJPEG, "MJPG")) {
    w.note = "cannot write " + path + ": this OpenCV has no MP4 encoder (H.264 or MPEG-4); wrote " +
             avi + " (MJPG) instead (install OpenCV with FFmpeg for .mp4)";
    return {};
  }
  return Status::Unavailable("cannot write " + path +
                             ": no MP4 encoder in this OpenCV and the MJPG fallback " + avi +
                             " would not open either (check the --annotate directory is writable)");
}

}  // namespace

Status Annotate(const AnnotateOptions& options, const firmware::Config& config, const RunLog& run,
                AnnotateResult* result) {
  AnnotateResult local;
  AnnotateResult& res = result != nullptr ? *result : local;
  res = {};
  for (const auto& [path, flag] :
       {std::pair{options.out, "--annotate"}, std::pair{options.png, "--annotate-png"}}) {
    if (path.empty()) continue;
    if (const std::string dir = MissingDirectory(path); !dir.empty()) {
      return Status::NotFound("cannot write " + path + ": no directory " + dir +
                              " (create it or fix " + flag + ")");
    }
  }
  if (!options.png.empty() && Extension(options.png) != ".png") {
    return Status::InvalidArgument("cannot write " + options.png +
                                   ": not a .png path (use --annotate-png " + "OUT.png)");
  }
  FS_TRY_ASSIGN(std::unique_ptr<drivers::VideoFileSource> source,
                drivers::VideoFileSource::Open(options.video, vision::kMaxWidth, vision::kMaxHeight,
                                               config.camera.fit_width, config.camera.fit_height));
  const drivers::SourceInfo& info = source->info();
  const cv::Size size(info.width, info.height);
  res.fps = info.fps;

  // Vision again, on exactly the frames the bench decoded, for the masks and the blob.
  const size_t bytes = vision::FrameAnalyzer::BytesNeeded(info.width, info.height, config.vision);
  std::vector<std::byte> memory(bytes);
  vision::Arena arena(memory);
  vision::FrameAnalyzer analyzer;
  if (vision::InitError e = analyzer.Init(info.width, info.height, config.vision, arena);
      e != vision::InitError::kNone) {
    return Status::InvalidArgument("cannot annotate " + options.video + ": " + vision::Describe(e) +
                                   " (check the tool.* and target.* settings)");
  }
  // Only for Reference(): the point the quadrants are taken around (tip or aim point).
  const firmware::Policy policy(config.guidance, config.contact, config.vision.tool.hand,
                                info.width, info.height);

  res.png_frame = options.png.empty() ? -1
                                      : (options.png_frame >= 0 ? options.png_frame
                                                                : InterestingFrame(run.records));
  if (!options.png.empty() && info.frame_count > 0 && res.png_frame >= info.frame_count) {
    return Status::OutOfRange("--annotate-frame " + std::to_string(res.png_frame) + ": " +
                              options.video + " has " + std::to_string(info.frame_count) +
                              " frames (pick 0.." + std::to_string(info.frame_count - 1) + ")");
  }

  Writer writer;
  if (!options.out.empty()) {
    if (Status s = OpenWriter(options.out, info.fps, size, writer); !s.ok()) return s;
    res.video = writer.path;
    res.codec = writer.codec;
    res.note = writer.note;
  }

  const TactorTimeline tactors(run.edges);
  Painter painter(size, config);
  const auto frames_for = [&info](double seconds) {
    return std::max(1, static_cast<int>(std::lround(seconds * info.fps)));
  };
  cv::Mat i420(info.height * 3 / 2, info.width, CV_8U);
  cv::Mat plain;
  cv::Mat annotated;
  Cue last_cue = Cue::kNone;
  int last_cue_frame = -1;
  Motion last_motion = Motion::kNone;
  int last_motion_frame = -1;
  bool png_written = false;
  drivers::Frame f;
  int i = 0;
  for (;; ++i) {
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) {
      if (writer.video.isOpened()) writer.video.release();
      return Status::Cancelled("annotation stopped at frame " + std::to_string(i) +
                               (options.out.empty()
                                    ? std::string()
                                    : "; " + writer.path + " holds the frames before it"));
    }
    const drivers::ReadResult r = source->Read(f);
    if (r == drivers::ReadResult::kEnd) break;
    if (r != drivers::ReadResult::kFrame) return Status::Unavailable(source->last_error());
    firmware::CopyToI420(f, i420.data);
    vision::YuvView view;
    view.y = {i420.data, info.width, info.height, info.width};
    view.u = i420.data + static_cast<size_t>(info.width) * info.height;
    view.v = view.u + static_cast<size_t>(info.width / 2) * (info.height / 2);
    view.chroma_stride = info.width / 2;
    view.chroma_step = 1;
    const int64_t t_us = ClipTimeUs(i, info.fps);
    const vision::FrameAnalysis a = analyzer.Process(view, t_us);
    cv::cvtColor(i420, plain, cv::COLOR_YUV2BGR_I420);
    annotated = plain.clone();

    const FrameRecord* record = static_cast<size_t>(i) < run.records.size()
                                    ? &run.records[static_cast<size_t>(i)]
                                    : nullptr;
    FrameExtras x;
    x.tool = &a.tool;
    x.tracker = &analyzer.tool();
    x.target = &analyzer.target();
    x.frame = i;
    x.fps = info.fps;
    for (int line = 0; line < kTactorCount; ++line) {
      x.tactors[static_cast<size_t>(line)] =
          tactors.OnDuring(line, t_us, ClipTimeUs(i + 1, info.fps));
    }
    if (record != nullptr) {
      if (record->tool != a.tool.state ||
          (record->tool != ToolState::kNone && record->tip != a.tool.tip)) {
        ++res.mismatched_frames;
      }
      if (record->cue != Cue::kNone) {
        last_cue = record->cue;
        last_cue_frame = i;
      }
      if (record->motion != Motion::kNone) {
        last_motion = record->motion;
        last_motion_frame = i;
      }
      if (record->contact) {
        vision::FrameAnalysis recorded;
        recorded.tool.state = record->tool;
        recorded.tool.tip = record->tip;
        if (const vision::Point ref = policy.Reference(recorded); ref.x >= 0) x.reference = ref;
      }
      const int show = frames_for(IsDirection(last_cue) ? kDirectionShowS : kSequenceShowS);
      if (last_cue_frame >= 0 && i - last_cue_frame < show) x.active_cue = last_cue;
      if (last_motion_frame >= 0 && i - last_motion_frame < frames_for(kMotionShowS)) {
        x.recent_motion = last_motion;
      }
    }
    painter.Draw(annotated, record, x);

    if (writer.video.isOpened()) writer.video.write(annotated);
    if (i == res.png_frame) {
      bool ok = false;
      try {
        ok = cv::imwrite(options.png, annotated);
      } catch (const cv::Exception&) {
        ok = false;
      }
      if (!ok) {
        return Status::DataLoss("cannot write " + options.png +
                                ": PNG encoding failed (check the --annotate-png directory is "
                                "writable)");
      }
      png_written = true;
    }
    if (options.on_frame) options.on_frame(i, plain, annotated);
    if (options.progress != nullptr) options.progress->Update("annotate", i + 1, info.frame_count);
  }
  res.frames = i;
  if (writer.video.isOpened()) writer.video.release();
  if (!options.png.empty() && !png_written) {
    return Status::OutOfRange("--annotate-frame " + std::to_string(res.png_frame) + ": " +
                              options.video + " has " + std::to_string(i) + " frames (pick 0.." +
                              std::to_string(i - 1) + ")");
  }
  if (!options.out.empty()) {
    std::error_code ec;
    if (std::filesystem::file_size(writer.path, ec) == 0 || ec) {
      return Status::DataLoss("cannot write " + writer.path + ": the " + writer.codec +
                              " encoder wrote nothing (try --annotate OUT.avi)");
    }
  }
  return {};
}

}  // namespace fs::annotate
