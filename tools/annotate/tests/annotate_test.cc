// The bench's annotated video (tools/annotate): every frame written at the clip's rate and size,
// and each overlay where the run puts it: the tip marker on the tip, the tint on the stationary
// tool, the lit tactor when the edge log has it on, the quadrants and the verdict at contact, and
// nothing but the HUD where the ring saw nothing.
#include "fs/annotate/annotate.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fs/bench/bench.h"
#include "fs/clipgen/clipgen.h"
#include "support/synthetic.h"

namespace fs::annotate {
namespace {

using bench::Bench;
using firmware::FrameRecord;
using vision::ToolState;

constexpr int kFrames = 45;
constexpr double kFps = 30;
const cv::Point kTargetCentre{150, 120};

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("fs_annotate_test_" + name);
}

// Writes frames as the clips the bench reads (MJPG AVI).
std::string WriteClip(const std::string& name, const std::vector<cv::Mat>& frames) {
  const std::string path = TempPath(name + ".avi").string();
  cv::VideoWriter writer(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         kFps, frames.front().size());
  EXPECT_TRUE(writer.isOpened()) << path;
  for (const cv::Mat& f : frames) writer.write(f);
  return path;
}

// A waving photo with the tool and a red target: the ring finds both and cues.
// The target lies on the table near kTargetCentre and moves with the background.
std::vector<cv::Mat> SceneWithTarget(testing::SceneSpec spec = {.frames = kFrames}) {
  spec.target = true;
  spec.target_at = kTargetCentre;
  return testing::MakeScene(spec);
}

struct BenchRun {
  std::unique_ptr<Bench> bench;
  firmware::Config config;
};

BenchRun RunBench(const std::string& clip) {
  BenchRun run;
  auto bench_made = Bench::Open({.video = clip, .preload = true}, run.config);
  const Status opened = bench_made.status();
  if (bench_made.ok()) run.bench = std::move(bench_made).value();
  EXPECT_TRUE(opened.ok()) << opened.message();
  if (!opened.ok()) return run;
  EXPECT_TRUE(run.bench->Preload().ok());
  run.bench->RunPreloaded(1);
  return run;
}

RunLog LogOf(const BenchRun& run) { return {run.bench->records(), run.bench->edges()}; }

cv::Vec3b Bgr(const cv::Scalar& s) {
  return {static_cast<uint8_t>(s[0]), static_cast<uint8_t>(s[1]), static_cast<uint8_t>(s[2])};
}

cv::Point At(vision::Point p) { return {p.x, p.y}; }

TEST(Annotate, WritesEveryFrameAtTheClipsRateAndSize) {
  const std::string clip = WriteClip("rate", SceneWithTarget());
  const BenchRun run = RunBench(clip);
  for (const char* ext : {".avi", ".mp4"}) {
    const std::string out = TempPath(std::string("rate_out") + ext).string();
    AnnotateResult result;
    const Status s = Annotate({.video = clip, .out = out}, run.config, LogOf(run), &result);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(result.frames, kFrames);
    EXPECT_EQ(result.mismatched_frames, 0) << "the second pass saw what the run saw";
    // An .mp4 without an MP4 encoder falls back to an .avi beside it, and says so.
    if (result.video != out) {
      EXPECT_FALSE(result.note.empty());
    }
    cv::VideoCapture readback(result.video);
    ASSERT_TRUE(readback.isOpened()) << result.video;
    EXPECT_DOUBLE_EQ(readback.get(cv::CAP_PROP_FPS), kFps) << ext;
    EXPECT_EQ(readback.get(cv::CAP_PROP_FRAME_WIDTH), 640) << ext;
    EXPECT_EQ(readback.get(cv::CAP_PROP_FRAME_HEIGHT), 480) << ext;
    int decoded = 0;
    for (cv::Mat f; readback.read(f);) ++decoded;
    EXPECT_EQ(decoded, kFrames) << ext;
    std::filesystem::remove(result.video);
  }
  std::filesystem::remove(clip);
}

TEST(Annotate, ASeenTipIsAFilledDiscOnTheTip) {
  const std::string clip = WriteClip("seen", SceneWithTarget());
  const BenchRun run = RunBench(clip);
  int seen = 0;
  AnnotateOptions options{.video = clip};
  options.on_frame = [&](int i, const cv::Mat&, const cv::Mat& annotated) {
    const FrameRecord& r = run.bench->records()[static_cast<size_t>(i)];
    if (r.tool != ToolState::kTracking) return;
    ++seen;
    EXPECT_EQ(annotated.at<cv::Vec3b>(At(r.tip)), Bgr(kTipColour)) << "frame " << i;
    EXPECT_EQ(annotated.at<cv::Vec3b>(At(r.tip) + cv::Point(3, 3)), Bgr(kTipColour))
        << "frame " << i;
  };
  ASSERT_TRUE(Annotate(options, run.config, LogOf(run)).ok());
  // Not every frame: on this light tool over a real photo the outline gate (tool.min_edge_support)
  // refuses the frames where the outline has no contrast. Each seen frame is checked exactly.
  EXPECT_GE(seen, 10);
  std::filesystem::remove(clip);
}

TEST(Annotate, AHeldTipIsAHollowRingAndCross) {
  // The hand stops at frame 30: the background stops moving, and the last tip is held.
  const std::string clip = WriteClip("held", testing::MakeScene({.frames = 60, .stop_after = 30}));
  const BenchRun run = RunBench(clip);
  int held = 0;
  int untinted = 0;
  AnnotateOptions options{.video = clip};
  options.on_frame = [&](int i, const cv::Mat& plain, const cv::Mat& annotated) {
    const FrameRecord& r = run.bench->records()[static_cast<size_t>(i)];
    if (r.tool != ToolState::kHeld) return;
    ++held;
    const cv::Point inside = At(r.tip) + cv::Point(3, 3);  // inside the ring, off the cross
    const cv::Point arm = At(r.tip) + cv::Point(0, 9);     // the cross reaches past the ring
    EXPECT_EQ(annotated.at<cv::Vec3b>(At(r.tip)), Bgr(kTipColour)) << "frame " << i;
    EXPECT_NE(annotated.at<cv::Vec3b>(inside), Bgr(kTipColour)) << "hollow, frame " << i;
    if (r.reason == vision::ToolReason::kStillBackground) {  // no tint: the picture itself
      EXPECT_EQ(annotated.at<cv::Vec3b>(inside), plain.at<cv::Vec3b>(inside)) << "frame " << i;
      ++untinted;
    }
    EXPECT_EQ(annotated.at<cv::Vec3b>(arm), Bgr(kTipColour)) << "frame " << i;
  };
  ASSERT_TRUE(Annotate(options, run.config, LogOf(run)).ok());
  EXPECT_GE(held, 10);
  EXPECT_GE(untinted, 5);
  std::filesystem::remove(clip);
}

TEST(Annotate, TheStationaryToolIsTinted) {
  const std::string clip = WriteClip("tint", SceneWithTarget());
  const BenchRun run = RunBench(clip);
  const cv::Point bowl = testing::SceneSpec{}.tip + cv::Point(14, 14);  // well inside the tool
  int pixels = 0;
  int tinted = 0;
  AnnotateOptions options{.video = clip};
  options.on_frame = [&](int i, const cv::Mat& plain, const cv::Mat& annotated) {
    if (run.bench->records()[static_cast<size_t>(i)].tool != ToolState::kTracking) return;
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        const cv::Point p = bowl + cv::Point(dx, dy);
        const cv::Vec3b a = annotated.at<cv::Vec3b>(p);
        const cv::Vec3b o = plain.at<cv::Vec3b>(p);
        bool blended = true;
        for (int c = 0; c < 3; ++c) {
          const double want = (1 - kTintAlpha) * o[c] + kTintAlpha * kStationaryTint[c];
          blended = blended && std::abs(a[c] - want) <= 1.0;
        }
        ++pixels;
        tinted += blended;
      }
    }
  };
  ASSERT_TRUE(Annotate(options, run.config, LogOf(run)).ok());
  ASSERT_GT(pixels, 0);
  EXPECT_GE(tinted, pixels * 9 / 10) << tinted << " of " << pixels;
  std::filesystem::remove(clip);
}

TEST(Annotate, WhereTheRingSawNothingOnlyTheHudIsDrawn) {
  // A plain surface and no tool: nothing moves against anything, so the ring sees nothing.
  const std::string clip =
      WriteClip("plain", testing::MakeScene({.frames = kFrames, .plain = true, .tool = false}));
  const BenchRun run = RunBench(clip);
  const Layout hud = HudLayout({640, 480});
  int frames = 0;
  AnnotateOptions options{.video = clip};
  options.on_frame = [&](int i, const cv::Mat& plain, const cv::Mat& annotated) {
    ++frames;
    cv::Mat differs;
    cv::compare(plain, annotated, differs, cv::CMP_NE);
    cv::Mat any;
    cv::reduce(differs.reshape(1, plain.rows * plain.cols), any, 1, cv::REDUCE_MAX);
    any = any.reshape(1, plain.rows);
    EXPECT_GT(cv::countNonZero(any(hud.top_bar)), 100) << "the HUD text, frame " << i;
    EXPECT_GT(cv::countNonZero(any(hud.legend)), 100) << "the legend, frame " << i;
    any(hud.top_bar).setTo(0);
    any(hud.legend).setTo(0);
    any(hud.tactor_panel).setTo(0);
    EXPECT_EQ(cv::countNonZero(any), 0) << "drawn outside the HUD on frame " << i;
  };
  ASSERT_TRUE(Annotate(options, run.config, LogOf(run)).ok());
  EXPECT_EQ(frames, kFrames);
  std::filesystem::remove(clip);
}

TEST(Annotate, TheTactorThatTheEdgeLogHasOnIsLit) {
  const std::string clip = WriteClip("tactors", SceneWithTarget());
  const BenchRun run = RunBench(clip);
  const auto edges = run.bench->edges();
  ASSERT_GE(edges.size(), 2u);
  const Layout hud = HudLayout({640, 480});
  const auto on_during = [&](int line, int64_t t0, int64_t t1) {
    bool on = false;
    int64_t since = 0;
    for (const drivers::Edge& e : edges) {
      if (e.line != line) continue;
      if (e.on) {
        on = true;
        since = e.t_us;
      } else if (on) {
        on = false;
        if (since < t1 && e.t_us > t0) return true;
      }
    }
    return on && since < t1;
  };
  const auto clip_us = [](int i) {
    return static_cast<int64_t>(static_cast<double>(i) * 1e6 / kFps + 0.5);
  };
  int lit = 0;
  AnnotateOptions options{.video = clip};
  options.on_frame = [&](int i, const cv::Mat&, const cv::Mat& annotated) {
    for (int line = 0; line < kTactorCount; ++line) {
      const bool want = on_during(line, clip_us(i), clip_us(i + 1));
      const bool drawn = annotated.at<cv::Vec3b>(TactorCentre(hud, line)) == Bgr(kTactorOn);
      EXPECT_EQ(drawn, want) << "frame " << i << " tactor " << TactorName(line);
      lit += drawn;
    }
  };
  ASSERT_TRUE(Annotate(options, run.config, LogOf(run)).ok());
  EXPECT_GE(lit, 3);
  std::filesystem::remove(clip);
}

TEST(Annotate, ThePngIsTheAnnotatedFrameLosslessly) {
  const std::string clip = WriteClip("png", SceneWithTarget());
  const BenchRun run = RunBench(clip);
  const std::string png = TempPath("still.png").string();
  for (int chosen : {40, -1}) {
    cv::Mat drawn;
    AnnotateOptions options{.video = clip, .png = png, .png_frame = chosen};
    AnnotateResult result;
    const int want = chosen >= 0 ? chosen : InterestingFrame(run.bench->records());
    options.on_frame = [&](int i, const cv::Mat&, const cv::Mat& annotated) {
      if (i == want) drawn = annotated.clone();
    };
    ASSERT_TRUE(Annotate(options, run.config, LogOf(run), &result).ok());
    EXPECT_EQ(result.png_frame, want);
    const cv::Mat still = cv::imread(png, cv::IMREAD_COLOR);
    ASSERT_FALSE(still.empty());
    ASSERT_EQ(still.size(), drawn.size());
    EXPECT_EQ(cv::norm(still, drawn, cv::NORM_INF), 0) << "frame " << want;
  }
  // With a tip, a target and cues in view, the still shows them.
  const FrameRecord& r =
      run.bench->records()[static_cast<size_t>(InterestingFrame(run.bench->records()))];
  EXPECT_EQ(r.tool, ToolState::kTracking);
  EXPECT_TRUE(r.target);
  std::filesystem::remove(png);
  std::filesystem::remove(clip);
}

TEST(Annotate, ErrorsNameTheFileAndTheFix) {
  const std::string clip = WriteClip("errors", SceneWithTarget({.frames = 12}));
  const BenchRun run = RunBench(clip);
  const auto message = [&](AnnotateOptions o) {
    o.video = clip;
    const Status s = Annotate(o, run.config, LogOf(run));
    EXPECT_FALSE(s.ok());
    return s.message();
  };
  const std::string mkv = TempPath("x.mkv").string();
  EXPECT_NE(message({.out = mkv}).find(mkv), std::string::npos);
  EXPECT_NE(message({.out = mkv}).find("use --annotate OUT.mp4 or OUT.avi"), std::string::npos);
  EXPECT_NE(message({.out = "/nonexistent-dir/x.avi"}).find("no directory /nonexistent-dir"),
            std::string::npos);
  EXPECT_NE(message({.png = TempPath("x.jpg").string()}).find("not a .png path"),
            std::string::npos);
  EXPECT_NE(message({.png = TempPath("x.png").string(), .png_frame = 12}).find("pick 0..11"),
            std::string::npos);
  std::filesystem::remove(clip);
  const Status missing = Annotate({.video = clip}, run.config, LogOf(run));
  EXPECT_NE(missing.message().find(clip), std::string::npos) << missing.message();
}

TEST(Annotate, AtContactTheQuadrantsAndTheVerdictAreDrawn) {
  const Result<clipgen::ClipSpec> spec = clipgen::FindInSuite("contact_roll_left");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  const std::string clip = TempPath("contact.avi").string();
  const std::string truth = TempPath("contact.csv").string();
  const Result<clipgen::WriteReport> written = clipgen::WriteClip(spec.value(), clip, truth);
  ASSERT_TRUE(written.ok()) << written.status().message();
  const BenchRun run = RunBench(clip);
  int verdict = -1;
  for (const FrameRecord& r : run.bench->records()) {
    if (r.motion != firmware::Motion::kNone) {
      verdict = r.frame;
      break;
    }
  }
  ASSERT_GE(verdict, 0) << "the ring gave no verdict";
  const Layout hud = HudLayout({640, 480});
  // Under the legend (whose tip swatch is the verdict's yellow too).
  const cv::Rect label_band(0, hud.legend.br().y, 640, 45);
  const int fade = static_cast<int>(2 * kFps);  // the label is gone 2 s later
  int checked = 0;
  AnnotateOptions options{.video = clip};
  options.on_frame = [&](int i, const cv::Mat& plain, const cv::Mat& annotated) {
    const FrameRecord& r = run.bench->records()[static_cast<size_t>(i)];
    cv::Mat label;
    cv::inRange(annotated(label_band), kMotionColour, kMotionColour, label);
    if (i == verdict) {
      ++checked;
      EXPECT_TRUE(r.contact);
      EXPECT_GT(cv::countNonZero(label), 100) << "the verdict label";
      EXPECT_GT(cv::norm(plain(hud.quadrant_panel), annotated(hud.quadrant_panel), cv::NORM_L1), 0)
          << "the quadrant panel";
    } else if (i < verdict || i > verdict + fade) {
      EXPECT_EQ(cv::countNonZero(label), 0) << "a verdict label on frame " << i;
    }
  };
  ASSERT_TRUE(Annotate(options, run.config, LogOf(run)).ok());
  EXPECT_EQ(checked, 1);
  std::filesystem::remove(clip);
  std::filesystem::remove(truth);
}

}  // namespace
}  // namespace fs::annotate
