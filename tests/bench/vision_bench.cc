// Google Benchmarks of each kernel and of the whole per-frame pipeline at 640x480, side by side
// with the plain OpenCV version of the same steps, in the same process. The table at the end
// gives OpenCV time / our time for each pair (higher is better for us).
//
// Input: a real photo (opencv-doc's left01.jpg) panned across the frame like a waving hand, with
// a light "spoon" fixed in the image and a red target on the desk. The same frames as packed BGR
// time the libcamera module's RGB888 to I420 conversion (drivers/src/rgb_to_i420.h) against
// cv::cvtColor.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "fs/vision/analyzer.h"
#include "rgb_to_i420.h"
#include "support/opencv_reference.h"
#include "support/test_images.h"

namespace fs::vision {
namespace {

constexpr int kW = 640;
constexpr int kH = 480;
constexpr int kFrames = 32;

struct Clip {
  std::vector<cv::Mat> bgr;
  std::vector<cv::Mat> gray;
  std::vector<testing::I420Frame> yuv;
};

const Clip& TheClip() {
  static const Clip clip = [] {
    Clip c;
    cv::Mat photo = cv::imread("/usr/share/doc/opencv-doc/examples/data/left01.jpg");
    if (photo.empty()) {
      std::fprintf(stderr, "vision_bench: opencv-doc photos missing (run tools/dev deps)\n");
      std::exit(2);
    }
    cv::resize(photo, photo, {2 * kW, 2 * kH});
    cv::RNG rng(7);
    for (int f = 0; f < kFrames; ++f) {
      const double t = f / 30.0;
      const int ox = kW / 2 + static_cast<int>(250 * std::sin(t * 5.1));
      const int oy = kH / 2 + static_cast<int>(200 * std::sin(t * 6.9 + 1));
      cv::Mat frame = photo(cv::Rect(ox, oy, kW, kH)).clone();
      cv::circle(frame, {kW - ox / 2, kH - oy / 2}, 25, {40, 40, 200}, cv::FILLED);
      cv::line(frame, {kW, kH}, {380, 250}, {210, 210, 210}, 24, cv::LINE_AA);
      cv::ellipse(frame, {370, 240}, {30, 20}, 40, 0, 360, {220, 220, 220}, cv::FILLED,
                  cv::LINE_AA);
      cv::Mat noise(frame.size(), CV_16SC3);
      rng.fill(noise, cv::RNG::NORMAL, 0, 3);
      cv::add(frame, noise, frame, cv::noArray(), CV_8UC3);
      c.bgr.push_back(frame);
      cv::Mat gray;
      cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
      c.gray.push_back(gray);
      c.yuv.push_back(testing::ToI420(frame));
    }
    return c;
  }();
  return clip;
}

struct Memory {
  std::vector<std::byte> bytes;
  Arena arena;
  explicit Memory(size_t n) : bytes(n), arena(bytes) {}
};

// ---- ours ----

void RunPipeline(benchmark::State& state, const AnalyzerParams& params) {
  const Clip& clip = TheClip();
  Memory mem(FrameAnalyzer::BytesNeeded(kW, kH, params));
  FrameAnalyzer analyzer;
  if (analyzer.Init(kW, kH, params, mem.arena) != InitError::kNone) state.SkipWithError("init");
  int f = 0;
  int64_t t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(analyzer.Process(clip.yuv[f].view, t));
    f = (f + 1) % kFrames;
    t += 33333;
  }
}

void BM_Pipeline(benchmark::State& state) { RunPipeline(state, {}); }
BENCHMARK(BM_Pipeline);

// The steel-tool settings: persistent edges (an edge mask, a dilation and an AND of four planes
// per frame) and the tip support.
void BM_PipelineSteelTool(benchmark::State& state) {
  AnalyzerParams steel;
  steel.tool.edge_persist = true;
  steel.tool.min_tip_support = 0.75;
  steel.tool.keep_surer = true;
  RunPipeline(state, steel);
}
BENCHMARK(BM_PipelineSteelTool);

void BM_MeanAndMask(benchmark::State& state) {
  const Clip& clip = TheClip();
  Memory mem(MeanWindow::BytesNeeded(kW, kH, 10));
  MeanWindow window;
  if (window.Init(kW, kH, 10, mem.arena) != InitError::kNone) state.SkipWithError("init");
  testing::OwnedBits bits(kW, kH);
  int f = 0;
  for (auto _ : state) {
    window.PushAndMask(testing::View(clip.gray[f]), 13, bits.image);
    benchmark::DoNotOptimize(bits.words.data());
    f = (f + 1) % kFrames;
  }
}
BENCHMARK(BM_MeanAndMask);

// A realistic mask to open: the stationary mask of the clip's last frame.
testing::OwnedBits ClipMask() {
  const Clip& clip = TheClip();
  Memory mem(MeanWindow::BytesNeeded(kW, kH, 10));
  MeanWindow window;
  (void)window.Init(kW, kH, 10, mem.arena);
  testing::OwnedBits bits(kW, kH);
  for (int f = 0; f < 10; ++f) window.PushAndMask(testing::View(clip.gray[f]), 13, bits.image);
  return bits;
}

void BM_Open(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const testing::OwnedBits in = ClipMask();
  testing::OwnedBits out(kW, kH);
  Memory mem(Morphology::BytesNeeded(kW, kH));
  Morphology morph;
  if (morph.Init(kW, kH, mem.arena) != InitError::kNone) state.SkipWithError("init");
  for (auto _ : state) {
    morph.Open(in.image, out.image, k);
    benchmark::DoNotOptimize(out.words.data());
  }
}
BENCHMARK(BM_Open)->Arg(11)->Arg(17)->Arg(23)->Arg(63);

void BM_ComponentsAndTip(benchmark::State& state) {
  const testing::OwnedBits mask = ClipMask();
  testing::OwnedBits opened(kW, kH);
  Memory mem(Morphology::BytesNeeded(kW, kH) + Components::BytesNeeded(kW, kH));
  Morphology morph;
  Components cc;
  if (morph.Init(kW, kH, mem.arena) != InitError::kNone ||
      cc.Init(kW, kH, mem.arena) != InitError::kNone) {
    state.SkipWithError("init");
  }
  morph.Open(mask.image, opened.image, 11);
  for (auto _ : state) {
    const Blob b = cc.Largest(opened.image);
    benchmark::DoNotOptimize(cc.FarthestFromCorner(b, Hand::kRight));
  }
}
BENCHMARK(BM_ComponentsAndTip);

void BM_BlockMotion(benchmark::State& state) {
  const testing::OwnedBits mask = ClipMask();
  for (auto _ : state) benchmark::DoNotOptimize(CountMovingBlocks(mask.image, 40));
}
BENCHMARK(BM_BlockMotion);

void BM_OpenCv_BlockMotion(benchmark::State& state) {
  const Clip& clip = TheClip();
  testing::OpenCvToolDetector detector(10, 13, 11, true);
  for (int f = 0; f < 10; ++f) (void)detector.Process(clip.gray[f]);
  for (auto _ : state) benchmark::DoNotOptimize(detector.MovingBlocks(40));
}
BENCHMARK(BM_OpenCv_BlockMotion);

void BM_Target(benchmark::State& state) {
  const Clip& clip = TheClip();
  Memory mem(TargetFinder::BytesNeeded(kW, kH));
  TargetFinder finder;
  if (finder.Init(kW, kH, TargetParams{}, mem.arena) != InitError::kNone) {
    state.SkipWithError("init");
  }
  int f = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(finder.Process(clip.yuv[f].view));
    f = (f + 1) % kFrames;
  }
}
BENCHMARK(BM_Target);

void BM_RgbToI420(benchmark::State& state) {
  const Clip& clip = TheClip();
  std::vector<uint8_t> i420(kW * kH * 3 / 2);
  uint8_t* y = i420.data();
  int f = 0;
  for (auto _ : state) {
    const cv::Mat& bgr = clip.bgr[f];
    drivers::RgbToI420(bgr.data, static_cast<int>(bgr.step[0]), kW, kH, drivers::RgbOrder::kBgr, y,
                       kW, y + kW * kH, y + kW * kH * 5 / 4, kW / 2);
    benchmark::DoNotOptimize(i420.data());
    benchmark::ClobberMemory();
    f = (f + 1) % kFrames;
  }
}
BENCHMARK(BM_RgbToI420);

// ---- OpenCV, the obvious way ----

void BM_OpenCv_Pipeline(benchmark::State& state) {
  // The same steps as FrameAnalyzer: tool (steps 1-5), the block test, the colour target.
  const Clip& clip = TheClip();
  testing::OpenCvToolDetector detector(10, 13, 11, true);
  const TargetParams t;
  int f = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.Process(clip.gray[f]));
    benchmark::DoNotOptimize(detector.MovingBlocks(40));
    benchmark::DoNotOptimize(testing::OpenCvTargetCentroid(clip.yuv[f].yuv,
                                                          cv::Scalar(t.y_min, t.u_min, t.v_min),
                                                          cv::Scalar(t.y_max, t.u_max, t.v_max)));
    f = (f + 1) % kFrames;
  }
}
BENCHMARK(BM_OpenCv_Pipeline);

void BM_OpenCv_MeanAndMask(benchmark::State& state) {
  const Clip& clip = TheClip();
  cv::Mat sum = cv::Mat::zeros(kH, kW, CV_32F);
  int f = 0;
  for (auto _ : state) {
    cv::accumulate(clip.gray[f], sum);
    cv::Mat old;
    clip.gray[(f + kFrames - 10) % kFrames].convertTo(old, CV_32F);
    sum -= old;
    cv::Mat mean = sum / 10.0;
    cv::Mat current, diff, mask;
    clip.gray[f].convertTo(current, CV_32F);
    cv::absdiff(current, mean, diff);
    cv::threshold(diff, mask, 13, 255, cv::THRESH_BINARY_INV);
    mask.convertTo(mask, CV_8U);
    benchmark::DoNotOptimize(mask.data);
    f = (f + 1) % kFrames;
  }
}
BENCHMARK(BM_OpenCv_MeanAndMask);

void BM_OpenCv_Open(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const cv::Mat mask = testing::Unpack(ClipMask().image) * 255;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {k, k});
  for (auto _ : state) {
    cv::Mat eroded, opened;
    cv::erode(mask, eroded, kernel);
    cv::dilate(eroded, opened, kernel);
    benchmark::DoNotOptimize(opened.data);
  }
}
BENCHMARK(BM_OpenCv_Open)->Arg(11)->Arg(17)->Arg(23)->Arg(63);

void BM_OpenCv_ComponentsAndTip(benchmark::State& state) {
  cv::Mat mask = testing::Unpack(ClipMask().image) * 255;
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {11, 11}));
  for (auto _ : state) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    double best = -1;
    size_t bi = 0;
    for (size_t i = 0; i < contours.size(); ++i) {
      const double a = cv::contourArea(contours[i]);
      if (a > best) {
        best = a;
        bi = i;
      }
    }
    benchmark::DoNotOptimize(contours.empty() ? nullptr : contours[bi].data());
  }
}
BENCHMARK(BM_OpenCv_ComponentsAndTip);

void BM_OpenCv_Target(benchmark::State& state) {
  const Clip& clip = TheClip();
  const TargetParams t;
  int f = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(testing::OpenCvTargetCentroid(clip.yuv[f].yuv,
                                                          cv::Scalar(t.y_min, t.u_min, t.v_min),
                                                          cv::Scalar(t.y_max, t.u_max, t.v_max)));
    f = (f + 1) % kFrames;
  }
}
BENCHMARK(BM_OpenCv_Target);

void BM_OpenCv_RgbToI420(benchmark::State& state) {
  const Clip& clip = TheClip();
  cv::Mat i420(kH * 3 / 2, kW, CV_8U);  // the right size already: cvtColor allocates nothing
  int f = 0;
  for (auto _ : state) {
    cv::cvtColor(clip.bgr[f], i420, cv::COLOR_BGR2YUV_I420);
    benchmark::DoNotOptimize(i420.data);
    benchmark::ClobberMemory();
    f = (f + 1) % kFrames;
  }
}
BENCHMARK(BM_OpenCv_RgbToI420);

// Whether a run failed or was skipped. Google Benchmark 1.8 replaced Run::error_occurred (1.7,
// Debian 12) by Run::skipped, and 1.9 (Debian 13) dropped the old name; there is no version
// macro, so ask the type.
template <typename RunT>
bool FailedOrSkipped(const RunT& r) {
  if constexpr (requires { r.skipped; }) {
    return static_cast<int>(r.skipped) != 0;  // internal::NotSkipped
  } else {
    return r.error_occurred;
  }
}

// Prints "name: ours X us, OpenCV Y us, ratio Y/X" for every pair after the normal report.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration && !FailedOrSkipped(r)) {
        // Adjusted time is in the run's unit; the multiplier is units per second.
        times_[r.benchmark_name()] =
            r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e6;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    std::printf("\n%-26s %12s %12s %8s\n", "step (640x480)", "ours us", "OpenCV us", "ratio");
    for (const auto& [name, ours] : times_) {
      if (name.rfind("BM_OpenCv_", 0) == 0) continue;
      const std::string twin = "BM_OpenCv_" + name.substr(3);
      const auto it = times_.find(twin);
      if (it == times_.end()) continue;
      std::printf("%-26s %12.2f %12.2f %7.1fx\n", name.substr(3).c_str(), ours, it->second,
                  it->second / ours);
    }
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace
}  // namespace fs::vision

int main(int argc, char** argv) {
  // One thread for OpenCV too: ours are single-threaded, and the Pi's cores are busy elsewhere.
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  fs::vision::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
