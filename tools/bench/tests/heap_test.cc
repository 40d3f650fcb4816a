// Zero heap allocations per frame in the hot loop, counted at the malloc boundary of the whole
// process (support/heap_guard.cc interposes every malloc-family function).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <thread>
#include <vector>

#include "fs/bench/bench.h"
#include "fs/drivers/voice.h"
#include "fs/firmware/clock.h"
#include "fs/firmware/frame_mailbox.h"
#include "fs/firmware/loop.h"
#include "fs/firmware/web.h"
#include "fs/vision/analyzer.h"
#include "support/heap_guard.h"
#include "support/http_client.h"
#include "support/synthetic.h"
#include "support/test_images.h"

namespace fs {
namespace {

TEST(HeapGuard, CountsAllocationsFromNewAndFromLibraries) {
  testing::ArmHeapGuard();
  auto* v = new std::vector<int>(100);
  delete v;
  std::string s(1000, 'x');
  EXPECT_GE(testing::DisarmHeapGuard(), 4);  // new, vector storage, string, and their frees
}

// A frame analyzer on a generated scene, past its warm-up (the window full), for the hot loops
// below. The analyzer's buffers are spans into `memory`.
struct WarmAnalyzer {
  std::vector<testing::I420Frame> frames;
  std::vector<std::byte> memory;
  vision::FrameAnalyzer analyzer;

  [[nodiscard]] bool Start(const testing::SceneSpec& spec, const vision::AnalyzerParams& params) {
    for (const cv::Mat& f : testing::MakeScene(spec)) frames.push_back(testing::ToI420(f));
    memory.resize(vision::FrameAnalyzer::BytesNeeded(640, 480, params));
    vision::Arena arena(memory);
    if (analyzer.Init(640, 480, params, arena) != vision::InitError::kNone) return false;
    for (int i = 0; i < 20; ++i) (void)analyzer.Process(frames[i].view, i * 33333);
    return true;
  }
  vision::FrameAnalysis Process(int i) {
    return analyzer.Process(frames[i % frames.size()].view, i * 33333);
  }
};

// The defaults, and the steel-tool settings (persistent edges, tip support, held-tip rule),
// whose buffers are also taken at start-up.
void ExpectNoAllocationPerFrame(const vision::AnalyzerParams& params) {
  WarmAnalyzer w;
  ASSERT_TRUE(w.Start({.frames = 40}, params));

  constexpr int kFrames = 2000;
  int tracked = 0;
  testing::ArmHeapGuard();
  for (int i = 0; i < kFrames; ++i) tracked += w.Process(i).tool.has_tool();
  EXPECT_EQ(testing::DisarmHeapGuard(), 0) << "allocations in " << kFrames << " frames";
  EXPECT_GT(tracked, 0);  // the loop did real work
}

TEST(HotLoop, FrameAnalyzerAllocatesNothingOverManySteadyStateFrames) {
  ExpectNoAllocationPerFrame({});
}

TEST(HotLoop, FrameAnalyzerWithPersistentEdgesAllocatesNothingPerFrame) {
  vision::AnalyzerParams steel;
  steel.tool.edge_persist = true;
  steel.tool.min_tip_support = 0.75;
  steel.tool.keep_surer = true;
  ExpectNoAllocationPerFrame(steel);
}

// The world's shift around the target, which the pipeline measures near contact: stack only.
TEST(HotLoop, TheWorldShiftAroundTheTargetAllocatesNothing) {
  WarmAnalyzer w;
  ASSERT_TRUE(w.Start({.frames = 40, .target = true, .target_at = {300, 160}}, {}));

  constexpr int kFrames = 200;
  int known = 0;
  testing::ArmHeapGuard();
  for (int i = 0; i < kFrames; ++i) {
    const vision::FrameAnalysis a = w.Process(i);
    known += w.analyzer.WorldShiftAroundTarget(a).known;
  }
  EXPECT_EQ(testing::DisarmHeapGuard(), 0) << "allocations in " << kFrames << " frames";
  EXPECT_GT(known, 0);  // measured, not skipped
}

class BenchHotLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() / "fs_heap_test_clip.avi";
    cv::VideoWriter writer(path_.string(), cv::CAP_OPENCV_MJPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, {640, 480});
    ASSERT_TRUE(writer.isOpened());
    for (const cv::Mat& f : testing::MakeScene({.frames = 30})) writer.write(f);
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::filesystem::path path_;
};

TEST_F(BenchHotLoop, PreloadedRepeatAllocatesNothingWhateverTheRepeatCount) {
  std::unique_ptr<bench::Bench> bench;
  auto bench_made = bench::Bench::Open({.video = path_.string(), .preload = true}, {});
  ASSERT_TRUE(bench_made.ok()) << bench_made.status().message();
  bench = std::move(bench_made).value();
  ASSERT_TRUE(bench->Preload().ok());
  ASSERT_EQ(bench->records().size(), 30u);
  for (int repeat : {1, 10}) {
    testing::ArmHeapGuard();
    bench->RunPreloaded(repeat);
    EXPECT_EQ(testing::DisarmHeapGuard(), 0) << "repeat " << repeat;
  }
  EXPECT_EQ(bench->processing().count(), 30u * 11u);
}

}  // namespace
}  // namespace fs

namespace fs {
namespace {

// A camera in memory that arms the heap guard once the loop is in steady state and disarms it
// 1000 frames later, so the count covers whole frames of the board loop: Read, vision, policy,
// Submit, and the tactor thread's edges (the guard counts every thread).
class CountingCamera final : public drivers::FrameSource {
 public:
  CountingCamera() {
    for (cv::Mat bgr : testing::MakeScene({.frames = 30, .target = true})) {  // cues happen
      frames_.push_back(testing::ToI420(bgr));
    }
  }
  const drivers::SourceInfo& info() const override { return info_; }
  const std::string& last_error() const override { return error_; }
  drivers::ReadResult Read(drivers::Frame& f) override {
    if (n_ == kWarmup) thread_only ? testing::ArmHeapGuardOnThisThread() : testing::ArmHeapGuard();
    if (n_ == kWarmup + kCounted) {
      allocations_ =
          thread_only ? testing::DisarmHeapGuardOnThisThread() : testing::DisarmHeapGuard();
      return drivers::ReadResult::kEnd;
    }
    // The wearer's presses, posted from the loop's own thread (Read runs on it): pause, resume,
    // then "tell me again" (a cue and, with a voice, the scene in words).
    if (loop != nullptr && n_ == kWarmup + 100) (void)loop->Post(firmware::Command::kPauseToggle);
    if (loop != nullptr && n_ == kWarmup + 300) (void)loop->Post(firmware::Command::kPauseToggle);
    if (loop != nullptr && n_ == kWarmup + 500) (void)loop->Post(firmware::Command::kRepeat);
    // 1 ms a frame: the run outlasts "ready" (700 ms) and the cues that wait for its end play.
    firmware::SleepUntilUs(firmware::MonotonicUs() + 1000);
    const vision::YuvView& v = frames_[n_ % frames_.size()].view;
    f = {};
    f.y = v.y.data;
    f.u = v.u;
    f.v = v.v;
    f.y_stride = v.y.stride;
    f.chroma_stride = v.chroma_stride;
    f.width = 640;
    f.height = 480;
    f.sequence = n_++;
    return drivers::ReadResult::kFrame;
  }
  static constexpr uint64_t kWarmup = 20;
  static constexpr uint64_t kCounted = 1000;
  int64_t allocations() const { return allocations_; }
  firmware::Loop* loop = nullptr;  // set: post the presses above
  bool thread_only = false;        // count the loop thread's allocations only

 private:
  drivers::SourceInfo info_{"memory camera", 640, 480, 30, -1, 0, 0, ""};
  std::string error_;
  std::vector<testing::I420Frame> frames_;
  uint64_t n_ = 0;
  int64_t allocations_ = -1;
};

TEST(HotLoop, BoardLoopAllocatesNothingPerFrameWithTactorsRunning) {
  CountingCamera camera;
  std::vector<drivers::Edge> storage(1 << 14);
  drivers::RecordingTactors recorder(storage);
  std::unique_ptr<firmware::Loop> loop;
  auto loop_made = firmware::Loop::Create({}, camera, recorder, {});
  ASSERT_TRUE(loop_made.ok()) << loop_made.status().message();
  loop = std::move(loop_made).value();
  std::atomic<bool> stop{false};
  ASSERT_TRUE(loop->Run({}, stop, nullptr).ok());
  EXPECT_EQ(camera.allocations(), 0) << "allocations in " << CountingCamera::kCounted << " frames";
  EXPECT_EQ(loop->counters().frames, CountingCamera::kWarmup + CountingCamera::kCounted);
  EXPECT_GT(loop->counters().cues, 0u);  // the policy and the tactor thread did real work
  EXPECT_EQ(loop->counters().state_patterns, 1u);  // ready
  EXPECT_GT(recorder.edges().size(), 0u);
}

// With the voice on, the voice thread synthesizes (espeak-ng allocates): the guard counts the
// loop thread alone, which builds the phrases and hands them over (Voice::Say copies into a
// fixed queue). Paused, resumed and a double press in the counted frames: three phrases.
TEST(HotLoop, TheLoopThreadAllocatesNothingPerFrameWithTheVoiceOn) {
  const auto wav = std::filesystem::temp_directory_path() /
                   ("fs_heap_test_voice_" + std::to_string(getpid()) + ".wav");
  firmware::Config config;
  config.voice.enabled = true;
  config.voice.device = wav.string();
  auto voice_made = drivers::Voice::Open(config.voice);
  ASSERT_TRUE(voice_made.ok()) << voice_made.status().message();
  std::unique_ptr<drivers::Voice> voice = std::move(voice_made).value();
  voice->Start();
  CountingCamera camera;
  camera.thread_only = true;
  std::vector<drivers::Edge> storage(1 << 14);
  drivers::RecordingTactors recorder(storage);
  auto loop_made = firmware::Loop::Create(config, camera, recorder, {});
  ASSERT_TRUE(loop_made.ok()) << loop_made.status().message();
  std::unique_ptr<firmware::Loop> loop = std::move(loop_made).value();
  loop->set_voice(voice.get());
  camera.loop = loop.get();
  std::atomic<bool> stop{false};
  ASSERT_TRUE(loop->Run({}, stop, nullptr).ok());
  voice->Stop();
  EXPECT_EQ(camera.allocations(), 0) << "loop-thread allocations in " << CountingCamera::kCounted
                                     << " frames with the voice on";
  EXPECT_EQ(loop->counters().commands, 3u);
  EXPECT_EQ(loop->counters().state_patterns, 3u);  // ready, paused, resumed
  // ready, paused, resumed and the scene: all four said (none dropped, none failed).
  EXPECT_EQ(voice->counters().said, 4u);
  EXPECT_GT(std::filesystem::file_size(wav), 44u) << "a WAV with speech in it";
  std::filesystem::remove(wav);
}

// The setup page open and streaming: the loop thread publishes every frame into the mailbox
// (the plane downscaled, the state) and serves the page's pulses, and allocates nothing; the
// web threads read, draw, encode and answer (they may allocate: the guard counts the loop's
// thread alone).
TEST(HotLoop, TheLoopThreadAllocatesNothingPerFrameWithThePageStreaming) {
  CountingCamera camera;
  camera.thread_only = true;
  std::vector<drivers::Edge> storage(1 << 14);
  drivers::RecordingTactors recorder(storage);
  auto loop_made = firmware::Loop::Create({}, camera, recorder, {});
  ASSERT_TRUE(loop_made.ok()) << loop_made.status().message();
  std::unique_ptr<firmware::Loop> loop = std::move(loop_made).value();
  camera.loop = loop.get();
  firmware::FrameMailbox mailbox(640, 480);
  loop->set_mailbox(&mailbox, 1);
  firmware::WebOptions o;
  o.token = "00112233445566778899aabbccddeeff";
  o.stream_fps = 30;
  o.log = nullptr;
  auto started = firmware::WebServer::Start(o, mailbox, loop->page_commands());
  ASSERT_TRUE(started.ok()) << started.status().message();
  std::unique_ptr<firmware::WebServer> web = std::move(started.value());

  std::atomic<bool> running{true};
  size_t streamed = 0;
  std::thread viewer([&] {  // until the server closes the stream at Stop()
    streamed = testing::SendRaw(web->port(), "GET /stream HTTP/1.1\r\nHost: x\r\n\r\n",
                                size_t{1} << 26, 10'000)
                   .body.size();
  });
  int pulses = 0;
  std::thread fitter([&] {  // the state and an action every 50 ms, as the page's buttons would:
                            // a pulse, then a state pattern to play, in turn
    const std::string bodies[] = {"action=pulse&tactor=right&token=" + o.token,
                                  "action=state&state=ready&token=" + o.token};
    for (size_t i = 0; running.load(); ++i) {
      (void)testing::Get(web->port(), "/state.json");
      if (testing::Post(web->port(), "/action", bodies[i % 2]).status == 200) ++pulses;
      firmware::SleepUntilUs(firmware::MonotonicUs() + 50'000);
    }
  });
  std::atomic<bool> stop{false};
  ASSERT_TRUE(loop->Run({}, stop, nullptr).ok());
  running.store(false);
  fitter.join();
  web->Stop();
  viewer.join();
  EXPECT_EQ(camera.allocations(), 0) << "loop-thread allocations in " << CountingCamera::kCounted
                                     << " frames with the page streaming";
  EXPECT_GT(pulses, 0);
  EXPECT_GE(loop->counters().commands, 3u + static_cast<uint64_t>(pulses) - 1u);
  EXPECT_GE(web->counters().frames_encoded, 2u) << "the stream showed new frames";
  EXPECT_GT(streamed, 1000u);
}

}  // namespace
}  // namespace fs
