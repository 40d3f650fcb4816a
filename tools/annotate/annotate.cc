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

namespace fs::annotate {
namespace {

using bench::ClipTimeUs;
using firmware::Cue;
using firmware::LineOf;
using firmware::FrameRecord;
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

bool IsDirection(Cue c) {
  return c == Cue::kUp || c == Cue::kRight || c == Cue::kDown || c == Cue::kLeft;
}

// The image direction a ring-frame cue stands for: the policy's mounting, undone.
cv::Point2d ImageVector(Cue c, const firmware::GuidanceParams& g) {
  const firmware::Vec2 v = firmware::RingToImage(firmware::TactorVector(static_cast<Tactor>(LineOf(c))),
                                                 {g.rotation, g.mirror});
  return {v.x, v.y};
}

// A tactor's direction on the ring diagram.
cv::Point2d RingVector(Cue c) {
  const firmware::Vec2 v = firmware::TactorVector(static_cast<Tactor>(LineOf(c)));
  return {v.x, v.y};
}

const char* Maneuver(Motion m) {
  switch (m) {
    case Motion::kMiss:
      return "move hand back";
    case Motion::kBump:
      return "move hand forward";
    case Motion::kRollLeft:
      return "twist hand left";
    case Motion::kRollRight:
      return "twist hand right";
    case Motion::kNone:
      break;
  }
  return "";
}

const char* ShortCue(Cue c) {
  switch (c) {
    case Cue::kOutOfView:
      return "lost";
    case Cue::kMiss:
      return "miss";
    case Cue::kBump:
      return "bump";
    case Cue::kRollLeft:
      return "roll L";
    case Cue::kRollRight:
      return "roll R";
    default:
      return firmware::CueName(c);
  }
}

// Text with a dark outline, readable on any background.
void Text(cv::Mat& img, const std::string& text, cv::Point org, double scale, const cv::Scalar& c,
          int thickness = 1) {
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, thickness + 2, cv::LINE_AA);
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, c, thickness, cv::LINE_AA);
}

void Darken(cv::Mat& img, cv::Rect r, double keep) {
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() <= 0) return;
  cv::Mat roi = img(r);
  roi *= keep;
}

void Arrow(cv::Mat& img, cv::Point2d from, cv::Point2d to, const cv::Scalar& c, int thickness) {
  cv::arrowedLine(img, from, to, kBlack, thickness + 2, cv::LINE_AA, 0, 0.3);
  cv::arrowedLine(img, from, to, c, thickness, cv::LINE_AA, 0, 0.3);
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

// Everything drawn on one frame that does not come from the record itself.
struct FrameExtras {
  const vision::ToolEstimate* tool = nullptr;  // the re-run's estimate
  const vision::ToolTracker* tracker = nullptr;
  const vision::TargetFinder* target = nullptr;
  std::optional<vision::Point> reference;  // quadrant centre when contact is imminent
  std::array<bool, kTactorCount> tactors{};
  Cue active_cue = Cue::kNone;
  Motion recent_motion = Motion::kNone;
  int frame = 0;
  double fps = 30;
  bool have_record = false;
};

class Painter {
 public:
  Painter(cv::Size size, const firmware::Config& config)
      : size_(size),
        scale_(ReferenceScale(size.width)),
        layout_(HudLayout(size, config.vision.tool.hand)),
        guidance_(config.guidance),
        hand_(config.vision.tool.hand),
        blob_mask_(size, CV_8U) {}

  void Draw(cv::Mat& img, const FrameRecord* record, const FrameExtras& x) {
    if (record != nullptr) {
      DrawVision(img, x);
      if (x.reference) DrawQuadrants(img, *x.reference, *x.target);
      if (record->target) DrawTarget(img, *record);
      const bool has_tip = record->tool != ToolState::kNone;
      if (has_tip && record->target) {
        cv::line(img, Pt(record->tip), cv::Point2d(record->target_x, record->target_y), kGrey, 1,
                 cv::LINE_AA);
      }
      const vision::Point ref = x.reference.value_or(record->tip);
      if (IsDirection(x.active_cue) && ref.x >= 0) {
        const cv::Point2d d = ImageVector(x.active_cue, guidance_) * (70 * scale_);
        Arrow(img, Pt(ref), cv::Point2d(Pt(ref)) + d, kCueColour, Px(3));
      }
      if (has_tip) DrawTip(img, *record);
      if (x.recent_motion != Motion::kNone) DrawMotion(img, x.recent_motion);
    }
    DrawTopBar(img, record, x);
    DrawTactors(img, x);
  }

 private:
  static cv::Point Pt(vision::Point p) { return {p.x, p.y}; }
  int Px(double px) const { return std::max(1, static_cast<int>(std::lround(px * scale_))); }

  // The stationary mask tinted and the tool blob outlined, when the frame's mask means something:
  // while the window fills, or when the background does not move (everything is "stationary"),
  // the top bar says so instead of tinting the whole picture.
  void DrawVision(cv::Mat& img, const FrameExtras& x) {
    const vision::ToolEstimate& e = *x.tool;
    if (e.reason == ToolReason::kWarmingUp || e.reason == ToolReason::kStillBackground) return;
    const vision::BitImage& mask = x.tracker->stationary();
    const double a = kTintAlpha;
    const cv::Vec3d tint(kStationaryTint[0], kStationaryTint[1], kStationaryTint[2]);
    for (int y = 0; y < mask.height; ++y) {
      const uint64_t* words = mask.Row(y);
      cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
      for (int w = 0; w < mask.words_per_row; ++w) {
        for (uint64_t bits = words[w]; bits != 0; bits &= bits - 1) {
          const int px = w * 64 + std::countr_zero(bits);
          cv::Vec3b& p = row[px];
          for (int c = 0; c < 3; ++c) {
            p[c] = cv::saturate_cast<uint8_t>((1 - a) * p[c] + a * tint[c]);
          }
        }
      }
    }
    if (e.blob.area <= 0 || e.reason == ToolReason::kBlobFillsFrame) return;
    x.tracker->components().Render(e.blob, {blob_mask_.data, blob_mask_.cols, blob_mask_.rows,
                                            static_cast<int>(blob_mask_.step)});
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(blob_mask_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(img, contours, -1, e.reason == ToolReason::kOk ? kBlobBelieved : kBlobRejected,
                     Px(2), cv::LINE_AA);
  }

  // The cross through the reference point and the paper's location vector L on the picture; the
  // shares of c(x, y) per quadrant in a panel laid out like the quadrants.
  void DrawQuadrants(cv::Mat& img, vision::Point ref, const vision::TargetFinder& target) {
    const cv::Point c = Pt(ref);
    cv::line(img, {0, c.y}, {size_.width - 1, c.y}, kQuadrantColour, 1, cv::LINE_AA);
    cv::line(img, {c.x, layout_.top_bar.br().y}, {c.x, size_.height - 1}, kQuadrantColour, 1,
             cv::LINE_AA);
    const vision::QuadrantSums q = target.Quadrants(ref);
    const int64_t total = q.Total();
    const cv::Rect p = layout_.quadrant_panel;
    Darken(img, p, 0.35);
    const cv::Point mid(p.x + p.width / 2, p.y + p.width / 2);
    cv::line(img, {p.x + Px(4), mid.y}, {p.br().x - Px(4), mid.y}, kQuadrantColour, 1);
    cv::line(img, {mid.x, p.y + Px(4)}, {mid.x, p.y + p.width - Px(4)}, kQuadrantColour, 1);
    const auto share = [total](int64_t v) {
      if (total <= 0) return std::string("-");
      return std::to_string(static_cast<int>(
          std::lround(100.0 * static_cast<double>(v) / static_cast<double>(total))));
    };
    const double s = 0.38 * scale_;
    const auto cell = [&](const char* name, int64_t v, int col, int row) {
      const int x0 = p.x + col * p.width / 2 + Px(4);
      const int y0 = p.y + row * p.width / 2;
      Text(img, name, {x0, y0 + Px(15)}, s, kQuadrantColour);
      Text(img, share(v) + "%", {x0, y0 + Px(32)}, s, kWhite);
    };
    cell("Q2", q.q2, 0, 0);
    cell("Q1", q.q1, 1, 0);
    cell("Q3", q.q3, 0, 1);
    cell("Q4", q.q4, 1, 1);
    int baseline = 0;
    const cv::Size ts = cv::getTextSize("quadrants", cv::FONT_HERSHEY_SIMPLEX, s, 1, &baseline);
    Text(img, "quadrants", {p.x + (p.width - ts.width) / 2, p.y + p.height - Px(6)}, s, kGrey);
    if (total <= 0) return;
    const double t = static_cast<double>(total);
    const cv::Point2d l(static_cast<double>((q.q1 + q.q4) - (q.q2 + q.q3)) / t,
                        static_cast<double>((q.q3 + q.q4) - (q.q1 + q.q2)) / t);
    if (std::hypot(l.x, l.y) > 0.05) {
      Arrow(img, c, cv::Point2d(c) + l * (50 * scale_), kQuadrantColour, Px(2));
    }
  }

  void DrawTarget(cv::Mat& img, const FrameRecord& r) {
    const cv::Point2d c(r.target_x, r.target_y);
    const double radius = std::sqrt(std::max(r.target_area, 1) / std::numbers::pi);
    cv::circle(img, c, static_cast<int>(std::lround(radius)), kTargetColour, Px(2), cv::LINE_AA);
    const int arm = Px(6);
    cv::line(img, c - cv::Point2d(arm, 0), c + cv::Point2d(arm, 0), kTargetColour, 1, cv::LINE_AA);
    cv::line(img, c - cv::Point2d(0, arm), c + cv::Point2d(0, arm), kTargetColour, 1, cv::LINE_AA);
    // The area on the side away from the hand, where the tool is not.
    const std::string label = std::to_string(r.target_area) + " px";
    const double ts = 0.45 * scale_;
    int baseline = 0;
    const int w = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, ts, 1, &baseline).width;
    const int gap = Px(5);
    const int x = hand_ == Hand::kRight ? static_cast<int>(c.x - radius) - gap - w
                                                : static_cast<int>(c.x + radius) + gap;
    Text(img, label, {x, static_cast<int>(c.y) + Px(5)}, ts, kTargetColour);
  }

  void DrawTip(cv::Mat& img, const FrameRecord& r) {
    const cv::Point c = Pt(r.tip);
    const int radius = Px(6);
    if (r.tool == ToolState::kTracking) {
      cv::circle(img, c, radius + 1, kBlack, 2, cv::LINE_AA);
      cv::circle(img, c, radius, kTipColour, cv::FILLED, cv::LINE_8);
    } else {  // held: where the tip was, not seen now
      cv::circle(img, c, radius + Px(2), kTipColour, Px(2), cv::LINE_AA);
      const int arm = radius + Px(5);
      cv::line(img, c - cv::Point(arm, 0), c + cv::Point(arm, 0), kTipColour, 1, cv::LINE_8);
      cv::line(img, c - cv::Point(0, arm), c + cv::Point(0, arm), kTipColour, 1, cv::LINE_8);
    }
  }

  void DrawMotion(cv::Mat& img, Motion m) {
    const std::string text =
        std::string("contact: ") + firmware::MotionName(m) + " -> " + Maneuver(m);
    const double s = 0.7 * scale_;
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, s, 2, &baseline);
    const cv::Point org((size_.width - ts.width) / 2, layout_.top_bar.br().y + Px(12) + ts.height);
    Darken(img, {org.x - Px(6), org.y - ts.height - Px(6), ts.width + Px(12), ts.height + Px(14)},
           0.4);
    Text(img, text, org, s, kMotionColour, 2);
  }

  void DrawTopBar(cv::Mat& img, const FrameRecord* r, const FrameExtras& x) {
    Darken(img, layout_.top_bar, 0.35);
    char head[64];
    std::snprintf(head, sizeof head, "frame %d  %.2f s", x.frame,
                  static_cast<double>(x.frame) / x.fps);
    std::string text = head;
    if (r == nullptr) {
      text += "  | not run";
    } else {
      if (r->tool == ToolState::kTracking) {
        text += "  | tip seen";
      } else if (r->tool == ToolState::kHeld) {
        text += std::string("  | tip held (") + vision::Describe(r->reason) + ")";
      } else {
        text += std::string("  | no tool (") + vision::Describe(r->reason) + ")";
      }
      text += r->target ? "  | target " + std::to_string(r->target_area) + " px" : "  | no target";
      if (r->contact) text += "  | contact";
      if (x.active_cue != Cue::kNone) text += std::string("  | cue ") + CueName(x.active_cue);
    }
    // Fit the line to the bar.
    double s = 0.45 * scale_;
    int baseline = 0;
    const int room = layout_.top_bar.width - Px(12);
    const int width = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, s, 1, &baseline).width;
    if (width > room) s *= static_cast<double>(room) / width;
    Text(img, text, {layout_.top_bar.x + Px(6), layout_.top_bar.y + layout_.top_bar.height - Px(7)},
         s, kWhite);
  }

  void DrawTactors(cv::Mat& img, const FrameExtras& x) {
    const cv::Rect p = layout_.tactor_panel;
    Darken(img, p, 0.35);
    const cv::Point2d centre(p.x + p.width / 2.0, p.y + p.width / 2.0);
    const int radius = TactorRadius(layout_);
    for (int line = 0; line < kTactorCount; ++line) {
      const cv::Point at = TactorCentre(layout_, line);
      if (x.tactors[static_cast<size_t>(line)]) {
        cv::circle(img, at, radius, kTactorOn, cv::FILLED, cv::LINE_8);
        cv::circle(img, at, radius, kWhite, 1, cv::LINE_AA);
      } else {
        cv::circle(img, at, radius, kGrey, 1, cv::LINE_AA);
      }
    }
    if (IsDirection(x.active_cue)) {
      const cv::Point2d tip =
          centre + RingVector(x.active_cue) * (p.width * 0.32 - radius - 2);
      Arrow(img, centre, tip, kCueColour, Px(2));
    }
    const std::string label =
        x.active_cue == Cue::kNone ? std::string("tactors") : ShortCue(x.active_cue);
    const double s = 0.4 * scale_;
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, s, 1, &baseline);
    Text(img, label, {p.x + (p.width - ts.width) / 2, p.y + p.height - Px(6)}, s,
         x.active_cue == Cue::kNone ? kGrey : kWhite);
  }

  cv::Size size_;
  double scale_;
  Layout layout_;
  firmware::GuidanceParams guidance_;
  Hand hand_;
  cv::Mat blob_mask_;
};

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
    return Status::InvalidArgument("cannot write " + options.png + ": not a .png path (use --annotate-png " +
                         "OUT.png)");
  }
  FS_TRY_ASSIGN(std::unique_ptr<drivers::VideoFileSource> source,
                drivers::VideoFileSource::Open(options.video, vision::kMaxWidth,
                                               vision::kMaxHeight));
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
