// fs_pipeline_count: the per-frame vision pipeline on N synthetic 640x480 frames, for counting
// instructions under QEMU (tools/perf/insn_plugin.c, `tools/dev insn-count`) or timing on a board.
//
//   fs_pipeline_count [--frames N] [--photo FILE.jpg]
//
// The frames are the bench's (tests/bench/vision_bench.cc): a real photo (opencv-doc's
// left01.jpg; a generated texture when it cannot be read) panned across the frame like a waving
// hand, a light spoon still in the image, a red target on the desk and a little noise, made in
// memory frame by frame (no video files: the board build has no videoio).
//
// Each frame goes through, each between its own marker instructions (tools/perf/insn_markers.h):
//   1 the whole vision pipeline, fs::vision::FrameAnalyzer::Process (tool, gate, target)
//   2 the firmware Pipeline::Process (the analyzer, the quadrant sums near contact, the policy)
//   3-7 the analyzer's stages on their own: mean window + stationary mask, opening (k = 11),
//     components + tip, block motion test, colour target
//   8 the libcamera module's RGB888 to I420 conversion (drivers/src/rgb_to_i420.h) of the same
//     frame as packed BGR, which a camera without 4:2:0 costs before bucket 1 (not in 3-7)
// Making the frames is outside every marker (bucket 0). Everything runs on one thread.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "fs/firmware/config.h"
#include "fs/firmware/pipeline.h"
#include "fs/vision/analyzer.h"
#include "insn_markers.h"
#include "rgb_to_i420.h"

extern "C" {
#include <jpeglib.h>  // after <cstdio>: it uses FILE
}

namespace fs::perf {
namespace {

constexpr int kW = 640;
constexpr int kH = 480;
constexpr const char* kDefaultPhoto = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";

enum Bucket : int {
  kOutside = 0,
  kAnalyzer = 1,
  kPipeline = 2,
  kMeanMask = 3,
  kOpening = 4,
  kComponents = 5,
  kBlockMotion = 6,
  kTarget = 7,
  kRgbToI420 = 8,
  kBuckets = 9,
};
constexpr const char* kBucketNames[kBuckets] = {
    "outside",        "vision_pipeline", "firmware_pipeline", "mean_window_mask", "opening_k11",
    "components_tip", "block_motion",    "colour_target",     "rgb888_to_i420"};

cv::Mat DecodeJpeg(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return {};
  jpeg_decompress_struct info{};
  jpeg_error_mgr error{};
  info.err = jpeg_std_error(&error);  // a corrupt file exits; the default photo is not one
  jpeg_create_decompress(&info);
  jpeg_stdio_src(&info, file);
  jpeg_read_header(&info, TRUE);
  info.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&info);
  cv::Mat img(static_cast<int>(info.output_height), static_cast<int>(info.output_width), CV_8UC3);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = img.ptr<uint8_t>(static_cast<int>(info.output_scanline));
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  std::fclose(file);
  return img;
}

// A desk-like texture when there is no photo: smooth blotches with a printed checkerboard.
cv::Mat GeneratedTexture() {
  cv::RNG rng(11);
  cv::Mat small(48, 64, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, 40, 220);
  cv::Mat big;
  cv::resize(small, big, {2 * kW, 2 * kH}, 0, 0, cv::INTER_CUBIC);
  for (int y = 0; y < big.rows; y += 40) {
    for (int x = (y / 40) % 2 * 40; x < big.cols; x += 80) {
      cv::rectangle(big, cv::Rect(x, y, 40, 40), {30, 30, 30}, cv::FILLED);
    }
  }
  return big;
}

class Scene {
 public:
  explicit Scene(const std::string& photo_path) {
    cv::Mat photo = DecodeJpeg(photo_path);
    if (photo.empty()) {
      std::printf("photo: %s not readable, using a generated texture\n", photo_path.c_str());
      photo_ = GeneratedTexture();
    } else {
      std::printf("photo: %s\n", photo_path.c_str());
      cv::resize(photo, photo_, {2 * kW, 2 * kH});
    }
  }

  // Frame f at 30 fps, as packed I420 (kH * 3 / 2 rows of kW bytes).
  void Make(int f, cv::Mat& i420) {
    const double t = f / 30.0;
    const int ox = kW / 2 + static_cast<int>(250 * std::sin(t * 5.1));
    const int oy = kH / 2 + static_cast<int>(200 * std::sin(t * 6.9 + 1));
    photo_(cv::Rect(ox, oy, kW, kH)).copyTo(frame_);
    cv::circle(frame_, {kW - ox / 2, kH - oy / 2}, 25, {40, 40, 200}, cv::FILLED);
    cv::line(frame_, {kW, kH}, {380, 250}, {210, 210, 210}, 24, cv::LINE_AA);
    cv::ellipse(frame_, {370, 240}, {30, 20}, 40, 0, 360, {220, 220, 220}, cv::FILLED, cv::LINE_AA);
    noise_.create(frame_.size(), CV_16SC3);
    rng_.fill(noise_, cv::RNG::NORMAL, 0, 3);
    cv::add(frame_, noise_, frame_, cv::noArray(), CV_8UC3);
    cv::cvtColor(frame_, i420, cv::COLOR_BGR2YUV_I420);
  }

  // The last frame before its conversion: what an RGB888 camera would have handed over.
  const cv::Mat& bgr() const { return frame_; }

 private:
  cv::Mat photo_;
  cv::Mat frame_;
  cv::Mat noise_;
  cv::RNG rng_{7};
};

vision::YuvView View(const cv::Mat& i420) {
  vision::YuvView v;
  v.y = {i420.data, kW, kH, kW};
  v.u = i420.data + kW * kH;
  v.v = v.u + kW * kH / 4;
  v.chroma_stride = kW / 2;
  v.chroma_step = 1;
  return v;
}

struct Memory {
  std::vector<std::byte> bytes;
  vision::Arena arena;
  explicit Memory(size_t n) : bytes(n), arena(bytes) {}
};

using Clock = std::chrono::steady_clock;

// Runs `work` between the markers of bucket B (the clock is read outside them).
template <int B, class Work>
void Stage(Clock::duration (&spent)[kBuckets], Work&& work) {
  const Clock::time_point t0 = Clock::now();
  FS_INSN_MARK(B);
  work();
  FS_INSN_MARK(0);
  spent[B] += Clock::now() - t0;
}

int Run(int frames, const std::string& photo) {
  // One thread: OpenCV's workers (cvtColor, resize) would otherwise still be spinning while the
  // first stage runs, and the plugin counts every thread's instructions in the current bucket.
  cv::setNumThreads(0);
  Scene scene(photo);
  const firmware::Config config;
  const vision::AnalyzerParams& params = config.vision;

  Memory analyzer_memory(vision::FrameAnalyzer::BytesNeeded(kW, kH, params));
  vision::FrameAnalyzer analyzer;
  Memory pipeline_memory(firmware::Pipeline::BytesNeeded(kW, kH, config));
  firmware::Pipeline pipeline;

  // The analyzer's stages on their own, as ToolTracker::Process runs them.
  const int words = vision::BitImage::WordsPerRow(kW);
  const size_t plane = static_cast<size_t>(words) * kH;
  Memory stage_memory(
      vision::MeanWindow::BytesNeeded(kW, kH, params.tool.n) +
      vision::Morphology::BytesNeeded(kW, kH) + vision::Components::BytesNeeded(kW, kH) +
      vision::TargetFinder::BytesNeeded(kW, kH) + 2 * vision::Arena::Need<uint64_t>(plane));
  vision::MeanWindow window;
  vision::Morphology morphology;
  vision::Components components;
  vision::TargetFinder target;
  if (analyzer.Init(kW, kH, params, analyzer_memory.arena) != vision::InitError::kNone ||
      pipeline.Init(kW, kH, config, pipeline_memory.arena) != vision::InitError::kNone ||
      window.Init(kW, kH, params.tool.n, stage_memory.arena) != vision::InitError::kNone ||
      morphology.Init(kW, kH, stage_memory.arena) != vision::InitError::kNone ||
      components.Init(kW, kH, stage_memory.arena) != vision::InitError::kNone ||
      target.Init(kW, kH, params.target, stage_memory.arena) != vision::InitError::kNone) {
    std::fprintf(stderr, "fs_pipeline_count: cannot set up the pipeline at %dx%d\n", kW, kH);
    return 1;
  }
  const vision::BitImage stationary{stage_memory.arena.Take<uint64_t>(plane).data(), kW, kH, words};
  const vision::BitImage opened{stage_memory.arena.Take<uint64_t>(plane).data(), kW, kH, words};
  if (stage_memory.arena.failed()) return 1;
  const Hand hand = params.tool.hand;
  const int merge_gap = params.tool.merge_gap_px;  // 640 wide: no scaling
  const int merge_min_area = params.tool.merge_min_area;

  Clock::duration spent[kBuckets] = {};
  int tracking = 0;
  int targets = 0;
  int cues = 0;
  uint64_t checksum = 0;
  cv::Mat i420;
  std::vector<uint8_t> converted(kW * kH * 3 / 2);  // the module's one I420 buffer
  for (int f = 0; f < frames; ++f) {
    scene.Make(f, i420);
    const vision::YuvView yuv = View(i420);
    const int64_t t_us = static_cast<int64_t>(f) * 33333;

    vision::FrameAnalysis a;
    Stage<kAnalyzer>(spent, [&] { a = analyzer.Process(yuv, t_us); });
    firmware::FrameRecord record;
    firmware::Decision d;
    Stage<kPipeline>(spent, [&] { d = pipeline.Process(yuv, f, t_us, record); });
    Stage<kMeanMask>(spent, [&] { window.PushAndMask(yuv.y, params.tool.h, stationary); });
    Stage<kOpening>(spent, [&] { morphology.Open(stationary, opened, params.tool.k); });
    vision::Blob largest;
    vision::Point tip;
    Stage<kComponents>(spent, [&] {
      largest = components.Largest(opened);
      const vision::Blob blob = components.LargestAnchored(hand);
      tip = components.FarthestAcrossGaps(blob, hand, merge_gap, merge_min_area);
    });
    int moving = 0;
    Stage<kBlockMotion>(spent,
                        [&] { moving = vision::CountMovingBlocks(stationary, params.tool.block); });
    vision::TargetEstimate te;
    Stage<kTarget>(spent, [&] { te = target.Process(yuv); });
    Stage<kRgbToI420>(spent, [&] {
      const cv::Mat& bgr = scene.bgr();
      uint8_t* y = converted.data();
      drivers::RgbToI420(bgr.data, static_cast<int>(bgr.step[0]), kW, kH, drivers::RgbOrder::kBgr,
                         y, kW, y + kW * kH, y + kW * kH * 5 / 4, kW / 2);
    });

    tracking += a.tool.state == vision::ToolState::kTracking;
    targets += a.target.found;
    cues += d.cue != firmware::Cue::kNone;
    checksum = checksum * 1000003u + static_cast<uint64_t>(a.tool.tip.x * 1000 + a.tool.tip.y) +
               static_cast<uint64_t>(largest.area + tip.x + moving + te.area) +
               static_cast<uint64_t>(record.tip.x) +
               converted[static_cast<size_t>(f) % converted.size()];
  }

  std::printf("frames %d, %dx%d: tool tracked on %d, target on %d, cues %d, checksum %016llx\n",
              frames, kW, kH, tracking, targets, cues, static_cast<unsigned long long>(checksum));
  for (int b = 1; b < kBuckets; ++b) {
    const double us = std::chrono::duration<double, std::micro>(spent[b]).count() / frames;
    std::printf("bucket %d %s: %.1f us/frame (wall clock; meaningless under emulation)\n", b,
                kBucketNames[b], us);
  }
  return 0;
}

}  // namespace
}  // namespace fs::perf

int main(int argc, char** argv) {
  int frames = 100;
  std::string photo = fs::perf::kDefaultPhoto;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (arg == "--photo" && i + 1 < argc) {
      photo = argv[++i];
    } else {
      std::fprintf(stderr, "usage: fs_pipeline_count [--frames N] [--photo FILE.jpg]\n");
      return 2;
    }
  }
  if (frames < 1) {
    std::fprintf(stderr, "fs_pipeline_count: --frames must be at least 1\n");
    return 2;
  }
  return fs::perf::Run(frames, photo);
}
