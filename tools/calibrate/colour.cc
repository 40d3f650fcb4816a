// `fingersight calibrate --colour` (calibrate.h): the target's colour into the wearer profile.
#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "frames.h"
#include "fs/calibrate/calibrate.h"
#include "fs/drivers/video_file_source.h"
#include "fs/firmware/frame_view.h"
#include "fs/firmware/wearer_profile.h"
#include "fs/vision/image.h"

namespace fs::calibrate {
namespace {

constexpr int kMaxFrames = 100'000;

Status CheckColourOptions(const ColourOptions& o) {
  if (o.frames < 0 || o.frames > kMaxFrames) {
    return Status::OutOfRange("--frames " + std::to_string(o.frames) + " is out of range (0.." +
                              std::to_string(kMaxFrames) + "; 0 reads to the end of the clip)");
  }
  if (o.frame < -1 || o.frame > kMaxFrames) {
    return Status::OutOfRange("--frame " + std::to_string(o.frame) + " is out of range (0.." +
                              std::to_string(kMaxFrames) + ")");
  }
  if ((o.at_x < 0) != (o.at_y < 0)) {
    return Status::InvalidArgument("--at needs both coordinates (--at X,Y in frame pixels)");
  }
  return {};
}

// The middle value (the upper of the two middles); 0 for none.
template <class T>
T Median(std::vector<T> v) {
  if (v.empty()) return T{};
  const auto middle = v.begin() + static_cast<ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

}  // namespace

Status RunColourCalibrate(const ColourOptions& options, std::FILE* out, ColourResult& result) {
  result = ColourResult{};
  if (Status s = CheckColourOptions(options); !s.ok()) return s;
  if (options.video.empty()) {
    return Status::InvalidArgument("no calibration clip (pass --video CLIP)");
  }
  FS_TRY_ASSIGN(std::unique_ptr<drivers::VideoFileSource> source,
                drivers::VideoFileSource::Open(options.video, vision::kMaxWidth, vision::kMaxHeight,
                                               options.config.camera.fit_width,
                                               options.config.camera.fit_height));
  return RunColourCalibrate(options, *source, out, result);
}

Status RunColourCalibrate(const ColourOptions& options, drivers::FrameSource& source,
                          std::FILE* out, ColourResult& result, const std::atomic<bool>* stop) {
  result = ColourResult{};
  if (Status s = CheckColourOptions(options); !s.ok()) return s;
  const std::string& name = source.info().name;
  vision::ColourLearnParams learn = options.learn;
  learn.min_area = options.config.vision.target.min_area;
  if (options.config.vision.target.max_area > 0)
    learn.max_area = options.config.vision.target.max_area;

  std::vector<std::byte> scratch;
  std::vector<vision::LearntColour> learnt;
  vision::Point at;
  for (;;) {
    if (options.frames > 0 && result.frames >= options.frames) break;
    if (options.frame >= 0 && result.frames > options.frame) break;
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    drivers::Frame frame;
    FS_TRY_ASSIGN(const bool more, ReadCalibrationFrame(source, result.frames, frame));
    if (!more) break;
    if (result.frames == 0) {
      result.width = frame.width;
      result.height = frame.height;
      at = options.at_x >= 0 ? vision::Point{options.at_x, options.at_y}
                             : vision::Point{frame.width / 2, frame.height / 2};
      if (at.x >= frame.width || at.y >= frame.height) {
        return Status::OutOfRange("--at " + std::to_string(at.x) + "," + std::to_string(at.y) +
                                  " is outside the " + std::to_string(frame.width) + "x" +
                                  std::to_string(frame.height) + " frames of " + name +
                                  " (give a point inside the frame)");
      }
      scratch.resize(vision::ColourLearnBytesNeeded(frame.width, frame.height));
    } else {
      FS_TRY(CheckSameSize(name, result.frames, frame, result.width, result.height));
    }
    const int index = result.frames++;
    if (options.frame >= 0 && index != options.frame) continue;
    const vision::LearntColour c =
        vision::LearnColour(firmware::ToYuvView(frame), at, learn, scratch);
    if (!c.ok()) {
      result.last_refusal = c.error;
      continue;
    }
    learnt.push_back(c);
  }
  result.used = static_cast<int>(learnt.size());
  if (options.frame >= 0 && result.frames <= options.frame) {
    return Status::OutOfRange("--frame " + std::to_string(options.frame) + ": " + name +
                              " has only " + std::to_string(result.frames) +
                              " frames (give a frame of the clip)");
  }
  if (learnt.empty()) {
    if (result.frames == 0) {
      return Status::FailedPrecondition(name + " gave no frames (record the calibration again)");
    }
    return Status::FailedPrecondition(
        std::string("no colour learnt at (") + std::to_string(at.x) + ", " + std::to_string(at.y) +
        ") in " + std::to_string(result.frames) + " frames of " + name + ": " +
        vision::Describe(result.last_refusal) +
        " (hold the food where the ring looks, close enough to fill a thumbnail, on a plate "
        "of another colour)");
  }
  // The median of each bound over the frames: one frame with the hand passing or a highlight
  // cannot widen the range.
  const auto median_of = [&](auto member) {
    std::vector<uint8_t> v;
    for (const vision::LearntColour& c : learnt) v.push_back(c.*member);
    return Median(std::move(v));
  };
  vision::LearntColour& c = result.colour;
  c.y_min = median_of(&vision::LearntColour::y_min);
  c.y_max = median_of(&vision::LearntColour::y_max);
  c.u_min = median_of(&vision::LearntColour::u_min);
  c.u_max = median_of(&vision::LearntColour::u_max);
  c.v_min = median_of(&vision::LearntColour::v_min);
  c.v_max = median_of(&vision::LearntColour::v_max);
  c.seed_u = median_of(&vision::LearntColour::seed_u);
  c.seed_v = median_of(&vision::LearntColour::seed_v);
  std::vector<int> areas, elsewhere;
  for (const vision::LearntColour& l : learnt) {
    areas.push_back(l.area);
    elsewhere.push_back(l.elsewhere);
  }
  c.area = Median(std::move(areas));
  c.elsewhere = Median(std::move(elsewhere));

  if (out != nullptr) {
    std::fprintf(out,
                 "calibrate --colour: %s, %dx%d: colour learnt at (%d, %d) on %d of %d frames\n",
                 name.c_str(), result.width, result.height, at.x, at.y, result.used, result.frames);
    std::fprintf(out,
                 "target: y %d..%d, u %d..%d, v %d..%d; the food %d px, other pixels in view "
                 "of its colour %d px\n",
                 c.y_min, c.y_max, c.u_min, c.u_max, c.v_min, c.v_max, c.area, c.elsewhere);
    if (c.elsewhere > c.area / 2) {
      std::fprintf(out,
                   "warning: much else in view has this colour; the ring may take it for the "
                   "target (calibrate on a plate of another colour)\n");
    }
  }
  if (!options.profile_out.empty()) {
    const std::string where = "on " + std::to_string(result.used) + " frames of " + name;
    if (Status s = firmware::WriteTargetColour(options.profile_out, c.range(), where); !s.ok()) {
      return s;
    }
    if (out != nullptr) {
      std::fprintf(out, "profile: %s ([target] y_min .. v_max; its other keys kept)\n",
                   options.profile_out.c_str());
    }
  }
  if (out != nullptr) std::fflush(out);
  return {};
}

}  // namespace fs::calibrate
