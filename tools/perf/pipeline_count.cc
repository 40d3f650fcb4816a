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
//   9-20 a second tool tracker fed the same frames, its stages marked from inside
//     ToolTracker::Process by its stage probe (tool_tracker.h): exposure, mean window + mask,
//     opening, thin parts, block motion, persistent edges, support map, components + tip, the
//     tine walk, the outline gate, the tip-outline gate, the decision; together the tracker's
//     part of bucket 1
//   21 a second colour target fed the same frames as the analyzer calls it, with the held-red
//     exclusion (bucket 7 has none); 9-21 give the same results as bucket 1 (checked)
// Making the frames is outside every marker (bucket 0). Everything runs on one thread.
//
//   fs_pipeline_count --video CLIP [--repeat PASSES]
//
// times the bench's own per-frame path on a clip instead (host builds; the board build has no
// video files): the clip preloaded as I420 as `fingersight bench --preload` does, then each
// pass (fresh window, policy, ring state and scheduler, as the bench's) once through the real
// calls with one clock around the pass, once with the same calls opened up and a clock between
// each, and once through the tracker's stages on their own. Prints a Markdown table of the
// medians over the passes: microseconds per frame and share of the path. No markers.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fs/drivers/tactors.h"
#include "fs/drivers/video_file_source.h"
#include "fs/firmware/config.h"
#include "fs/firmware/frame_view.h"
#include "fs/firmware/pipeline.h"
#include "fs/firmware/ring_state.h"
#include "fs/firmware/scheduler.h"
#include "fs/firmware/stats.h"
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
  kTrackExposure = 9,  // 9-20 in the order of ToolTracker::Stage
  kTrackMeanMask,
  kTrackOpening,
  kTrackThinParts,
  kTrackBlockMotion,
  kTrackEdges,
  kTrackSupport,
  kTrackComponents,
  kTrackTines,
  kTrackOutline,
  kTrackTipOutline,
  kTrackDecision,
  kHeldTarget = 21,
  kBuckets = 22,  // at most 32 (insn_markers.h)
};
constexpr const char* kBucketNames[kBuckets] = {
    "outside",           "vision_pipeline",     "firmware_pipeline",   "mean_window_mask",
    "opening_k11",       "components_tip",      "block_motion",        "colour_target",
    "rgb888_to_i420",    "tracker_exposure",    "tracker_mean_mask",   "tracker_opening",
    "tracker_thin_parts", "tracker_block_motion", "tracker_edges",      "tracker_support_map",
    "tracker_components", "tracker_tine_walk",   "tracker_outline_gate", "tracker_tip_outline",
    "tracker_decision",   "target_held_red"};

// ToolTracker's stage probe: each stage's instructions into its bucket (9-20), the rest outside.
void MarkTrackerStage(vision::ToolTracker::Stage stage) {
  using S = vision::ToolTracker::Stage;
  switch (stage) {  // FS_INSN_MARK takes a constant
    case S::kExposure: FS_INSN_MARK(kTrackExposure); return;
    case S::kMeanMask: FS_INSN_MARK(kTrackMeanMask); return;
    case S::kOpening: FS_INSN_MARK(kTrackOpening); return;
    case S::kThinParts: FS_INSN_MARK(kTrackThinParts); return;
    case S::kBlockMotion: FS_INSN_MARK(kTrackBlockMotion); return;
    case S::kEdges: FS_INSN_MARK(kTrackEdges); return;
    case S::kSupport: FS_INSN_MARK(kTrackSupport); return;
    case S::kComponents: FS_INSN_MARK(kTrackComponents); return;
    case S::kTines: FS_INSN_MARK(kTrackTines); return;
    case S::kOutline: FS_INSN_MARK(kTrackOutline); return;
    case S::kTipOutline: FS_INSN_MARK(kTrackTipOutline); return;
    case S::kDecision: FS_INSN_MARK(kTrackDecision); return;
    case S::kDone: FS_INSN_MARK(kOutside); return;
  }
}
static_assert(static_cast<int>(vision::ToolTracker::Stage::kDecision) ==
              kTrackDecision - kTrackExposure);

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
  // The analyzer's two parts again, the tracker's stages marked (9-20).
  Memory probed_memory(vision::ToolTracker::BytesNeeded(kW, kH, params.tool) +
                       vision::TargetFinder::BytesNeeded(kW, kH));
  vision::ToolTracker probed_tool;
  vision::TargetFinder probed_target;
  if (probed_tool.Init(kW, kH, params.tool, probed_memory.arena) != vision::InitError::kNone ||
      probed_target.Init(kW, kH, params.target, probed_memory.arena) != vision::InitError::kNone) {
    std::fprintf(stderr, "fs_pipeline_count: cannot set up the probed tracker at %dx%d\n", kW, kH);
    return 1;
  }
  probed_tool.set_stage_probe(MarkTrackerStage);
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
    const vision::ToolEstimate pe = probed_tool.Process(yuv.y, t_us);  // marks 9-19 itself
    vision::TargetEstimate pt;
    Stage<kHeldTarget>(spent, [&] { pt = probed_target.Process(yuv, probed_tool.Held(pe)); });
    if (pe.tip.x != a.tool.tip.x || pe.tip.y != a.tool.tip.y || pe.reason != a.tool.reason ||
        pt.area != a.target.area || pt.held_area != a.target.held_area) {
      std::fprintf(stderr, "fs_pipeline_count: frame %d: the probed tracker and target differ "
                   "from FrameAnalyzer::Process\n", f);
      return 1;
    }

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
    if (b >= kTrackExposure && b <= kTrackDecision) {
      std::printf("bucket %d %s: marked inside ToolTracker::Process (no clock)\n", b,
                  kBucketNames[b]);
      continue;
    }
    const double us = std::chrono::duration<double, std::micro>(spent[b]).count() / frames;
    std::printf("bucket %d %s: %.1f us/frame (wall clock; meaningless under emulation)\n", b,
                kBucketNames[b], us);
  }
  return 0;
}


// ---- --video: the bench's per-frame path on a real clip, timed call by call (x86 or a board) ----

// The rows of the clip profile. The first eight are, in order, the calls Bench::Step makes on a
// frame (tools/bench/bench.cc; Pipeline::Process and FrameAnalyzer::Process opened up into
// their calls), so they add up to the whole path; the last four are the tool tracker's stages
// on their own on the same frames, in passes of their own (a breakdown of the first row).
enum ClipRow : int {
  kToolTracker,    // ToolTracker::Process: window, mask, opening, components, tip, gates
  kColourTarget,   // TargetFinder::Process, with the held-red exclusion as the analyzer asks it
  kQuadrants,      // Policy::WantsQuadrants; near contact, TargetFinder::Quadrants, the world shift
  kPolicy,         // Policy::Update
  kRecordFill,     // FrameRecord from the analysis and decision, as Pipeline::Process fills it
  kRingState,      // RingState::OnFrame and the record's cue/state
  kSchedulerHand,  // Scheduler::Submit of the patterns, Scheduler::Advance on clip time
  kProcessingStat, // Bench::Step's two clock reads and LatencyHistogram::Record
  kPathRows,
  kSubMeanMask = kPathRows,
  kSubOpening,
  kSubComponents,
  kSubBlockMotion,
  kClipRows,
};
constexpr const char* kClipRowNames[kClipRows] = {
    "tool tracker (`ToolTracker::Process`)",
    "colour target (`TargetFinder::Process`)",
    "quadrant sums, world shift (near contact only)",
    "policy (`Policy::Update`)",
    "frame record",
    "ring state (`RingState::OnFrame`)",
    "scheduler hand-off (`Submit`, `Advance`)",
    "processing time (clock, histogram)",
    "  of the tracker: mean window + stationary mask",
    "  of the tracker: opening, k = 11",
    "  of the tracker: components + tip",
    "  of the tracker: block motion test",
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

double Us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

int RunClip(const std::string& video, int repeat) {
  cv::setNumThreads(0);
  const firmware::Config config;  // what `fingersight bench` runs with no --config or --set
  Result<std::unique_ptr<drivers::VideoFileSource>> opened = drivers::VideoFileSource::Open(
      video, vision::kMaxWidth, vision::kMaxHeight, config.camera.fit_width,
      config.camera.fit_height);
  if (!opened.ok()) {
    std::fprintf(stderr, "fs_pipeline_count: %s\n", opened.status().message().c_str());
    return 1;
  }
  drivers::VideoFileSource& source = **opened;
  const drivers::SourceInfo info = source.info();
  const int w = info.width;
  const int h = info.height;
  const size_t frame_bytes = static_cast<size_t>(w) * h * 3 / 2;
  // Preloaded as Bench::Preload does: every frame as I420 in one buffer.
  std::vector<uint8_t> frames_i420;
  int frames = 0;
  for (drivers::Frame f; source.Read(f) == drivers::ReadResult::kFrame; ++frames) {
    frames_i420.resize(frame_bytes * static_cast<size_t>(frames + 1));
    firmware::CopyToI420(f, frames_i420.data() + frame_bytes * static_cast<size_t>(frames));
  }
  if (frames == 0) {
    std::fprintf(stderr, "fs_pipeline_count: no frame decoded from %s\n", video.c_str());
    return 1;
  }
  const auto frame_at = [&](int i) {
    return firmware::PackedI420View(frames_i420.data() + frame_bytes * static_cast<size_t>(i), w,
                                    h);
  };
  const auto clip_us = [&](int i) {  // fs::bench::ClipTimeUs
    return static_cast<int64_t>(static_cast<double>(i) * 1e6 / info.fps + 0.5);
  };

  const vision::AnalyzerParams& params = config.vision;
  // The whole path as the bench calls it.
  firmware::Pipeline pipeline;
  // The same path opened up: the analyzer's two parts and the pipeline's policy, made as
  // FrameAnalyzer::Init and Pipeline::SetMode make them.
  vision::ToolTracker tool;
  vision::TargetFinder target;
  std::optional<firmware::Policy> policy;
  // The tracker's stages on their own.
  vision::MeanWindow window;
  vision::Morphology morphology;
  vision::Components components;
  const int words = vision::BitImage::WordsPerRow(w);
  const size_t plane = static_cast<size_t>(words) * h;
  Memory memory(firmware::Pipeline::BytesNeeded(w, h, config) +
                vision::FrameAnalyzer::BytesNeeded(w, h, params) +
                vision::MeanWindow::BytesNeeded(w, h, params.tool.n) +
                vision::Morphology::BytesNeeded(w, h) + vision::Components::BytesNeeded(w, h) +
                2 * vision::Arena::Need<uint64_t>(plane));
  if (pipeline.Init(w, h, config, memory.arena) != vision::InitError::kNone ||
      tool.Init(w, h, params.tool, memory.arena) != vision::InitError::kNone ||
      target.Init(w, h, params.target, memory.arena) != vision::InitError::kNone ||
      window.Init(w, h, params.tool.n, memory.arena) != vision::InitError::kNone ||
      morphology.Init(w, h, memory.arena) != vision::InitError::kNone ||
      components.Init(w, h, memory.arena) != vision::InitError::kNone) {
    std::fprintf(stderr, "fs_pipeline_count: cannot set up the pipeline at %dx%d\n", w, h);
    return 1;
  }
  const vision::BitImage stationary{memory.arena.Take<uint64_t>(plane).data(), w, h, words};
  const vision::BitImage opened_mask{memory.arena.Take<uint64_t>(plane).data(), w, h, words};
  if (memory.arena.failed()) return 1;
  const firmware::Mode mode = config.guidance.mode;
  target.set_exclude_held(params.target.exclude_held && mode == firmware::Mode::kTool);

  // The bench's tactor side: a recording backend, the scheduler, the ring's state machine.
  std::vector<drivers::Edge> edges(static_cast<size_t>(frames) * 2 *
                                       firmware::Pattern::kMaxSteps + 64);
  drivers::RecordingTactors recorder(edges);
  std::vector<firmware::PatternStart> starts(static_cast<size_t>(frames) * 2 + 64);
  std::optional<firmware::Scheduler> scheduler;
  std::optional<firmware::RingState> ring;
  firmware::LatencyHistogram processing;
  std::vector<firmware::FrameRecord> records(static_cast<size_t>(frames));
  std::vector<firmware::FrameRecord> records_whole(static_cast<size_t>(frames));
  const auto begin_pass = [&] {  // Bench::BeginPass, and the opened-up copies' Reset()
    pipeline.Reset();
    pipeline.SetMode(mode);
    tool.Reset();
    target.Reset();
    policy.emplace(config.guidance, config.contact,
                   ToolOrigin{params.tool.hand, params.tool.entry}, w, h);
    window.Reset();
    recorder.Clear();
    scheduler.emplace(recorder, int64_t{config.tactors.max_on_ms} * 1000);
    scheduler->set_start_log(starts);
    ring.emplace(firmware::Resolved(config.state, config.guidance.pulse_ms,
                                    config.tactors.max_on_ms),
                 mode, config.guidance.lost_ms);
  };
  const auto end_pass = [&](int64_t t_us) {  // Bench::EndPass
    for (int64_t next = scheduler->Advance(t_us, true); next != firmware::Scheduler::kIdle;) {
      t_us = next;
      next = scheduler->Advance(t_us, true);
    }
    scheduler->Stop(t_us);
  };
  const auto submit = [&](const firmware::Outgoing& out, int64_t t_us) {
    for (const firmware::Pattern& p : out.list()) (void)scheduler->Submit(p, t_us);
  };

  std::vector<double> whole_us;                      // per pass, per frame
  std::vector<double> row_us[kClipRows];             // per pass, per frame
  int edges_whole = 0;
  int edges_staged = 0;
  uint64_t checksum = 0;
  for (int pass = 0; pass < repeat; ++pass) {
    // The real calls, one clock around the pass: the figure the rows are checked against.
    begin_pass();
    const Clock::time_point t0 = Clock::now();
    for (int i = 0; i < frames; ++i) {
      const int64_t t_us = clip_us(i);
      const Clock::time_point start = Clock::now();
      firmware::FrameRecord& record = records_whole[static_cast<size_t>(i)];
      const firmware::Decision d = pipeline.Process(frame_at(i), i, t_us, record);
      const firmware::Outgoing out =
          ring->OnFrame(d, record.tool != vision::ToolState::kNone, t_us);
      record.cue = out.cue;
      record.state = out.state;
      submit(out, t_us);
      (void)scheduler->Advance(t_us, true);
      processing.Record(
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
    }
    end_pass(clip_us(frames));
    whole_us.push_back(Us(Clock::now() - t0) / frames);
    edges_whole += static_cast<int>(recorder.edges().size());

    // The same calls opened up, a clock around each.
    begin_pass();
    Clock::duration spent[kClipRows] = {};
    for (int i = 0; i < frames; ++i) {
      const vision::YuvView yuv = frame_at(i);
      const int64_t t_us = clip_us(i);
      const Clock::time_point start = Clock::now();  // Bench::Step's first clock read
      Clock::time_point c0 = start;
      const auto lap = [&](int row) {
        const Clock::time_point c1 = Clock::now();
        spent[row] += c1 - c0;
        c0 = c1;
      };
      vision::FrameAnalysis a;
      a.tool = tool.Process(yuv.y, t_us);
      lap(kToolTracker);
      a.target = target.Process(yuv, tool.Held(a.tool));
      lap(kColourTarget);
      vision::QuadrantSums q;
      const bool have_q = policy->WantsQuadrants(a);
      vision::WorldShift world;
      if (have_q) {
        q = target.Quadrants(policy->Reference(a));
        if (policy->WantsWorldShift(a)) world = vision::WorldShiftAroundTarget(tool, a);
      }
      lap(kQuadrants);
      const firmware::Decision d = policy->Update(a, q, have_q, t_us, world);
      lap(kPolicy);
      firmware::FrameRecord& record = records[static_cast<size_t>(i)];
      firmware::FillRecord(record, i, a, d);
      lap(kRecordFill);
      const firmware::Outgoing out =
          ring->OnFrame(d, record.tool != vision::ToolState::kNone, t_us);
      record.cue = out.cue;
      record.state = out.state;
      lap(kRingState);
      submit(out, t_us);
      (void)scheduler->Advance(t_us, true);
      lap(kSchedulerHand);
      processing.Record(
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
      lap(kProcessingStat);
    }
    end_pass(clip_us(frames));
    edges_staged += static_cast<int>(recorder.edges().size());

    // The tracker's stages on their own.
    begin_pass();
    for (int i = 0; i < frames; ++i) {
      const vision::YuvView yuv = frame_at(i);
      Clock::time_point c0 = Clock::now();
      const auto lap = [&](int row) {
        const Clock::time_point c1 = Clock::now();
        spent[row] += c1 - c0;
        c0 = c1;
      };
      window.PushAndMask(yuv.y, params.tool.h, stationary);
      lap(kSubMeanMask);
      morphology.Open(stationary, opened_mask, params.tool.k);
      lap(kSubOpening);
      (void)components.Largest(opened_mask);
      const vision::Blob blob = components.LargestAnchored(params.tool.hand);
      const vision::Point tip = components.FarthestAcrossGaps(
          blob, params.tool.hand, params.tool.merge_gap_px, params.tool.merge_min_area);
      lap(kSubComponents);
      const int moving = vision::CountMovingBlocks(stationary, params.tool.block);
      lap(kSubBlockMotion);
      checksum = checksum * 31 + static_cast<uint64_t>(tip.x + tip.y + moving);
    }
    for (int r = 0; r < kClipRows; ++r) row_us[r].push_back(Us(spent[r]) / frames);
  }
  // The rows time the bench's path only if opening it up changed nothing it decides.
  for (int i = 0; i < frames; ++i) {
    const firmware::FrameRecord& x = records_whole[static_cast<size_t>(i)];
    const firmware::FrameRecord& y = records[static_cast<size_t>(i)];
    if (x.tool != y.tool || x.reason != y.reason || x.tip.x != y.tip.x || x.tip.y != y.tip.y ||
        x.target != y.target || x.target_area != y.target_area || x.contact != y.contact ||
        x.motion != y.motion || x.cue != y.cue || x.state != y.state) {
      std::fprintf(stderr,
                   "fs_pipeline_count: frame %d: the opened-up path's record differs from "
                   "Pipeline::Process's (copy its changes into RunClip)\n",
                   i);
      return 1;
    }
  }
  if (edges_whole != edges_staged) {
    std::fprintf(stderr, "fs_pipeline_count: the opened-up path drove %d tactor edges, the real "
                 "calls %d\n", edges_staged, edges_whole);
    return 1;
  }

  std::printf("clip %s: %d frames, %dx%d, passes of each kind %d; opened up: the same records "
              "and %d tactor edges as the real calls; checksum %016llx\n",
              info.name.c_str(), frames, w, h, repeat, edges_whole / repeat,
              static_cast<unsigned long long>(checksum));
  double path = 0;
  for (int r = 0; r < kPathRows; ++r) path += Median(row_us[r]);
  std::printf("\n| stage (medians of %d passes) | us / frame | share of the path |\n|---|---|---|\n",
              repeat);
  for (int r = 0; r < kClipRows; ++r) {
    const double us = Median(row_us[r]);
    std::printf("| %s | %.2f | %.1f %% |\n", kClipRowNames[r], us, 100 * us / path);
  }
  std::printf("| sum of the path's rows | %.1f | 100 %% |\n", path);
  std::printf("| the real calls, one clock per pass | %.1f | |\n", Median(whole_us));
  return 0;
}

}  // namespace
}  // namespace fs::perf

int main(int argc, char** argv) {
  int frames = 100;
  int repeat = 5;
  std::string photo = fs::perf::kDefaultPhoto;
  std::string video;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (arg == "--photo" && i + 1 < argc) {
      photo = argv[++i];
    } else if (arg == "--video" && i + 1 < argc) {
      video = argv[++i];
    } else if (arg == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: fs_pipeline_count [--frames N] [--photo FILE.jpg]\n"
                   "       fs_pipeline_count --video CLIP [--repeat PASSES]\n");
      return 2;
    }
  }
  if (!video.empty()) {
    if (repeat < 1) {
      std::fprintf(stderr, "fs_pipeline_count: --repeat must be at least 1\n");
      return 2;
    }
    return fs::perf::RunClip(video, repeat);
  }
  if (frames < 1) {
    std::fprintf(stderr, "fs_pipeline_count: --frames must be at least 1\n");
    return 2;
  }
  return fs::perf::Run(frames, photo);
}
