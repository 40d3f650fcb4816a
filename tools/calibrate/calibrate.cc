#include "fs/calibrate/calibrate.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>

#include "frames.h"
#include "fs/base/frame_size.h"
#include "fs/drivers/video_file_source.h"
#include "fs/firmware/aim.h"
#include "fs/firmware/frame_view.h"
#include "fs/firmware/wearer_profile.h"
#include "fs/vision/image.h"
#include "fs/vision/target.h"

namespace fs::calibrate {
namespace {

constexpr int kMaxOffsetPx = 480;  // guidance.aim_dy's range; aim_dx's is 640
constexpr int kMaxFrames = 100'000;

Status CheckOptions(const CalibrateOptions& o) {
  if (o.deadband_px < 0 || o.deadband_px > kMaxOffsetPx) {
    return Status::OutOfRange("--deadband-px " + std::to_string(o.deadband_px) +
                              " is out of range (0.." + std::to_string(kMaxOffsetPx) + " px)");
  }
  if (o.max_px < 1 || o.max_px > kMaxOffsetPx) {
    return Status::OutOfRange("--max-px " + std::to_string(o.max_px) + " is out of range (1.." +
                              std::to_string(kMaxOffsetPx) + " px, the range of guidance.aim_dy)");
  }
  if (o.deadband_px > o.max_px) {
    return Status::OutOfRange("--deadband-px " + std::to_string(o.deadband_px) +
                              " is above --max-px " + std::to_string(o.max_px) +
                              " (every offset would be zeroed; lower the deadband)");
  }
  if (o.max_spread_px < 1 || o.max_spread_px > kMaxOffsetPx) {
    return Status::OutOfRange("--max-spread-px " + std::to_string(o.max_spread_px) +
                              " is out of range (1.." + std::to_string(kMaxOffsetPx) + " px)");
  }
  if (o.min_frames < 1 || o.min_frames > kMaxFrames) {
    return Status::OutOfRange("--min-frames " + std::to_string(o.min_frames) +
                              " is out of range (1.." + std::to_string(kMaxFrames) + ")");
  }
  if (o.frames < 0 || o.frames > kMaxFrames) {
    return Status::OutOfRange("--frames " + std::to_string(o.frames) + " is out of range (0.." +
                              std::to_string(kMaxFrames) + "; 0 reads to the end of the clip)");
  }
  if (o.frames > 0 && o.frames < o.min_frames) {
    return Status::InvalidArgument("--frames " + std::to_string(o.frames) +
                                   " is below --min-frames " + std::to_string(o.min_frames) +
                                   " (read more frames)");
  }
  return {};
}

std::string Signed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f", v);
  return buf;
}

}  // namespace

Result<bool> ReadCalibrationFrame(drivers::FrameSource& source, int read, drivers::Frame& frame) {
  const drivers::ReadResult r = source.Read(frame);
  if (r == drivers::ReadResult::kEnd) return false;
  if (r == drivers::ReadResult::kTimeout) {
    return Status::Unavailable("no frame from " + source.info().name + " after " +
                               std::to_string(read) + " frames (check the camera and its cable)");
  }
  if (r == drivers::ReadResult::kError) return Status::Unavailable(source.last_error());
  return true;
}

Status CheckSameSize(const std::string& name, int index, const drivers::Frame& frame, int width,
                     int height) {
  if (frame.width == width && frame.height == height) return {};
  return Status::InvalidArgument(name + ": frame " + std::to_string(index) +
                                 " changes size (record the calibration at one size)");
}

Status RunCalibrate(const CalibrateOptions& options, std::FILE* out, CalibrateResult& result) {
  result = CalibrateResult{};
  if (Status s = CheckOptions(options); !s.ok()) return s;
  if (options.video.empty()) {
    return Status::InvalidArgument("no calibration clip (pass --video CLIP)");
  }
  FS_TRY_ASSIGN(std::unique_ptr<drivers::VideoFileSource> source,
                drivers::VideoFileSource::Open(options.video, vision::kMaxWidth, vision::kMaxHeight,
                                               options.config.camera.fit_width,
                                               options.config.camera.fit_height));
  return RunCalibrate(options, *source, out, result);
}

Status RunCalibrate(const CalibrateOptions& options, drivers::FrameSource& source, std::FILE* out,
                    CalibrateResult& result, const std::atomic<bool>* stop) {
  result = CalibrateResult{};
  if (Status s = CheckOptions(options); !s.ok()) return s;
  const firmware::Config& config = options.config;

  const std::string& name = source.info().name;
  std::unique_ptr<std::byte[]> memory;
  vision::TargetFinder finder;
  std::vector<double> xs;
  std::vector<double> ys;
  for (;;) {
    if (options.frames > 0 && result.frames >= options.frames) break;
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    drivers::Frame frame;
    FS_TRY_ASSIGN(const bool more, ReadCalibrationFrame(source, result.frames, frame));
    if (!more) break;
    if (result.frames == 0) {
      result.width = frame.width;
      result.height = frame.height;
      const size_t bytes = vision::TargetFinder::BytesNeeded(frame.width, frame.height);
      memory = std::make_unique<std::byte[]>(bytes);
      vision::Arena arena({memory.get(), bytes});
      if (vision::InitError e = finder.Init(frame.width, frame.height, config.vision.target, arena);
          e != vision::InitError::kNone) {
        return Status::InvalidArgument("cannot look for the target in " + name + ": " +
                                       vision::Describe(e) + " (check the target.* settings)");
      }
      xs.reserve(options.frames > 0 ? static_cast<size_t>(options.frames) : 512);
      ys.reserve(xs.capacity());
    } else {
      FS_TRY(CheckSameSize(name, result.frames, frame, result.width, result.height));
    }
    ++result.frames;
    const vision::TargetEstimate t = finder.Process(firmware::ToYuvView(frame));
    if (!t.found) continue;
    // The aim point is the runtime's image centre, (width / 2, height / 2) in whole pixels.
    xs.push_back(t.x - result.width / 2);
    ys.push_back(t.y - result.height / 2);
  }
  result.used = static_cast<int>(xs.size());
  if (result.frames == 0) {
    return Status::FailedPrecondition(name +
                                      " gave no frames (record the calibration gesture again)");
  }
  const firmware::AimParams params{options.deadband_px, options.max_px, options.min_frames,
                                   options.max_spread_px};
  const firmware::AimMeasure m = firmware::MeasureAim(xs, ys, result.width, params);
  if (m.too_few) {
    return Status::FailedPrecondition(
        "the target was found in only " + std::to_string(result.used) + " of " +
        std::to_string(result.frames) + " frames of " + name + " (need " +
        std::to_string(options.min_frames) +
        "): point the ring at the red target straight ahead, keep it in view, "
        "and record again (or adjust target.* with --set)");
  }
  result.dx = m.dx;
  result.dy = m.dy;
  result.spread_px = m.spread_px;
  if (m.moved) {
    char figure[32];
    std::snprintf(figure, sizeof figure, "%.0f", result.spread_px);
    return Status::FailedPrecondition(
        "the target moved during the measurement: its offset spread over " + std::string(figure) +
        " px (interquartile range at 640x480; at most " + std::to_string(options.max_spread_px) +
        " px): hold the ring and the target still and "
        "record again (or raise --max-spread-px)");
  }
  result.aim_dx = m.aim_dx;
  result.aim_dy = m.aim_dy;
  result.zeroed = m.zeroed;
  result.clamped = m.clamped;

  char note[160];
  std::snprintf(note, sizeof note, "target in %d of %d frames, offset (%s, %s), spread %.1f%s%s",
                result.used, result.frames, Signed(result.dx).c_str(), Signed(result.dy).c_str(),
                result.spread_px, result.zeroed ? ", zeroed (deadband)" : "",
                result.clamped ? ", clamped (max)" : "");
  if (out != nullptr) {
    std::fprintf(out, "calibrate: %s, %dx%d: target in %d of %d frames\n", name.c_str(),
                 result.width, result.height, result.used, result.frames);
    std::fprintf(
        out,
        "offset: dx = %s, dy = %s px at 640x480 (interquartile mean), length %.1f px, spread "
        "%.1f px\n",
        Signed(result.dx).c_str(), Signed(result.dy).c_str(), std::hypot(result.dx, result.dy),
        result.spread_px);
    std::fprintf(out, "aim: aim_dx = %d, aim_dy = %d", result.aim_dx, result.aim_dy);
    if (result.zeroed) {
      std::fprintf(out, " (zeroed: shorter than the %d px deadband)", options.deadband_px);
    }
    if (result.clamped) std::fprintf(out, " (clamped to %d px)", options.max_px);
    std::fprintf(out, "\n");
  }
  if (!options.profile_out.empty()) {
    if (Status s = firmware::WriteAimProfile(options.profile_out, result.aim_dx, result.aim_dy, note);
        !s.ok()) {
      return s;
    }
    if (out != nullptr) {
      std::fprintf(out, "profile: %s ([guidance] aim_dx, aim_dy; its other keys kept)\n",
                   options.profile_out.c_str());
    }
  }
  if (out != nullptr) std::fflush(out);
  return {};
}

}  // namespace fs::calibrate
