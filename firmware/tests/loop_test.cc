// The board loop on a scripted camera: frames from a synthetic waving scene with a target, and
// faults (stalls, errors, restarts that fail) where the script says. The loop runs on the real
// clock, so these assert what must hold whatever the timing: counters, states, the order of
// edges, and every line off after a fault and at the end. Timing itself is measured by the
// bench, not asserted here.
#include "fs/firmware/loop.h"

#include <gtest/gtest.h>

#include <atomic>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "fs/firmware/clock.h"
#include "support/synthetic.h"

namespace fs::firmware {
namespace {

using drivers::ReadResult;

// What the scripted camera does on one Read().
// kSkip: the camera captures a frame the loop never gets (the sequence number moves on).
enum class Step { kFrame, kSkip, kTimeout, kError, kEnd };

// Frames are the synthetic scene in I420; the script says what each Read() returns. Sleeps
// frame_us per frame so the loop sees a camera rate.
class ScriptedCamera final : public drivers::FrameSource {
 public:
  ScriptedCamera(std::vector<Step> script, int restart_failures, int64_t frame_us = 5'000)
      : script_(std::move(script)), restart_failures_(restart_failures), frame_us_(frame_us) {
    info_ = {"scripted camera", 640, 480, 1e6 / static_cast<double>(frame_us), -1, 0, 0, ""};
    for (cv::Mat bgr : testing::MakeScene({.frames = 30, .target = true})) {
      cv::Mat i420;
      cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
      frames_.push_back(i420);
    }
  }
  const drivers::SourceInfo& info() const override { return info_; }
  const std::string& last_error() const override { return error_; }

  ReadResult Read(drivers::Frame& f) override {
    if (at_ >= script_.size()) return ReadResult::kEnd;
    Step step = script_[at_++];
    while (step == Step::kSkip && at_ < script_.size()) {
      ++sequence_;
      step = script_[at_++];
    }
    SleepUntilUs(MonotonicUs() + frame_us_);
    if (step == Step::kTimeout) timeouts_us_.push_back(MonotonicUs());
    switch (step) {
      case Step::kFrame: {
        const cv::Mat& m = frames_[sequence_ % frames_.size()];
        f.y = m.data;
        f.u = m.data + 640 * 480;
        f.v = f.u + 320 * 240;
        f.y_stride = 640;
        f.chroma_stride = 320;
        f.width = 640;
        f.height = 480;
        f.format = drivers::PixelFormat::kI420;
        f.sequence = sequence_++;
        return ReadResult::kFrame;
      }
      case Step::kSkip:
      case Step::kTimeout:
        return ReadResult::kTimeout;
      case Step::kError:
        error_ = "scripted camera was unplugged";
        return ReadResult::kError;
      case Step::kEnd:
        return ReadResult::kEnd;
    }
    return ReadResult::kEnd;
  }
  Status Restart() override {
    ++restart_calls_;
    if (restart_calls_ <= restart_failures_) {
      return Status::Unavailable("scripted camera is still gone");
    }
    return {};
  }
  int restart_calls() const { return restart_calls_; }
  // CLOCK_MONOTONIC times at which each timeout was returned.
  const std::vector<int64_t>& timeouts_us() const { return timeouts_us_; }

 private:
  std::vector<Step> script_;
  size_t at_ = 0;
  int restart_failures_;
  int restart_calls_ = 0;
  int64_t frame_us_;
  drivers::SourceInfo info_;
  std::string error_;
  std::vector<cv::Mat> frames_;
  uint64_t sequence_ = 0;
  std::vector<int64_t> timeouts_us_;
};

class CountingObserver final : public LoopObserver {
 public:
  void Ready() override { ++ready; }
  void Alive(int64_t) override { ++alive; }
  void Fault(std::string_view what) override { faults.emplace_back(what); }
  void Recovered(std::string_view) override { ++recovered; }
  int ready = 0;
  int alive = 0;
  int recovered = 0;
  std::vector<std::string> faults;
};

std::vector<Step> Frames(int n) { return std::vector<Step>(static_cast<size_t>(n), Step::kFrame); }

std::vector<Step> operator+(std::vector<Step> a, const std::vector<Step>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct LoopRun {
  explicit LoopRun(std::vector<Step> script, int restart_failures = 0,
                   LoopOptions options = {.restart_us = 0})
      : camera(std::move(script), restart_failures), recorder(storage) {
    auto loop_made = Loop::Create({}, camera, recorder, records);
    EXPECT_TRUE(loop_made.ok()) << loop_made.status().message();
    loop = std::move(loop_made).value();
    options.max_backoff_us = 20'000;  // keep the test short
    status = loop->Run(options, stop, &observer);
  }
  ScriptedCamera camera;
  std::array<drivers::Edge, 4096> storage{};
  drivers::RecordingTactors recorder;
  std::array<FrameRecord, 512> records{};
  std::unique_ptr<Loop> loop;
  std::atomic<bool> stop{false};
  CountingObserver observer;
  Status status;
};

TEST(Loop, ProcessesEveryFrameAndEndsWithEveryLineOff) {
  // 200 frames of at least 5 ms: longer than "ready" (0.7 s), after which the cues play.
  LoopRun run(Frames(200));
  ASSERT_TRUE(run.status.ok()) << run.status.message();
  const LoopCounters& c = run.loop->counters();
  EXPECT_EQ(c.frames, 200u);
  EXPECT_EQ(c.dropped, 0u);
  EXPECT_EQ(c.stalls, 0u);
  EXPECT_GE(c.cues, 1u) << "the scene has a tool and a target: the ring should guide";
  EXPECT_EQ(run.loop->records_written(), 200u);
  EXPECT_EQ(run.observer.ready, 1);
  EXPECT_EQ(run.observer.alive, 200);
  EXPECT_EQ(c.state_patterns, 1u) << "ready, once";
  EXPECT_EQ(run.loop->state(), LoopState::kStopped);
  EXPECT_EQ(run.recorder.lines_on(), 0);
  EXPECT_EQ(drivers::LinesOnAfter(run.recorder.edges()), 0);
}

TEST(Loop, CountsFramesTheCameraDeliveredButTheLoopNeverSaw) {
  LoopRun run(Frames(10) + std::vector<Step>{Step::kSkip} + Frames(10) +
              std::vector<Step>{Step::kSkip, Step::kSkip} + Frames(10));
  ASSERT_TRUE(run.status.ok());
  EXPECT_EQ(run.loop->counters().frames, 30u);
  EXPECT_EQ(run.loop->counters().dropped, 3u);
}

TEST(Loop, AStallSilencesTheTactorsOnceAndFramesBringTheRingBack) {
  LoopOptions options;
  options.restart_us = 10'000'000;  // a short stall: no restart
  LoopRun run(Frames(60) + std::vector<Step>(5, Step::kTimeout) + Frames(30), 0, options);
  ASSERT_TRUE(run.status.ok());
  const LoopCounters& c = run.loop->counters();
  EXPECT_EQ(c.timeouts, 5u);
  EXPECT_EQ(c.stalls, 1u) << "one episode, however many timeouts";
  EXPECT_EQ(c.restarts, 0u);
  EXPECT_EQ(run.loop->tactor_counters().silenced, 1u);
  ASSERT_EQ(run.observer.faults.size(), 1u);
  EXPECT_NE(run.observer.faults[0].find("no frame from scripted camera"), std::string::npos)
      << run.observer.faults[0];
  EXPECT_EQ(run.observer.recovered, 1);
  EXPECT_EQ(c.frames, 90u);
  EXPECT_EQ(run.recorder.lines_on(), 0);
}

TEST(Loop, ACameraErrorRestartsItWithBackoffUntilItComesBack) {
  LoopRun run(Frames(40) + std::vector<Step>{Step::kError} + Frames(20), /*restart_failures=*/3);
  ASSERT_TRUE(run.status.ok());
  const LoopCounters& c = run.loop->counters();
  EXPECT_EQ(c.errors, 1u);
  EXPECT_EQ(c.restart_failures, 3u);
  EXPECT_EQ(c.restarts, 1u);
  EXPECT_EQ(run.camera.restart_calls(), 4);
  EXPECT_EQ(c.frames, 60u);
  ASSERT_GE(run.observer.faults.size(), 2u);
  EXPECT_EQ(run.observer.faults[0], "scripted camera was unplugged");
  EXPECT_EQ(run.observer.faults[1], "scripted camera is still gone");
  EXPECT_EQ(run.observer.recovered, 1);
  EXPECT_EQ(run.recorder.lines_on(), 0);
}

TEST(Loop, NoLineTurnsOnWhileTheCameraIsStalled) {
  // Guidance repeats all through the frames; during the 30 timeouts (5 ms each) the ring must
  // stay silent. The silence is served within the tactor thread's 1 ms poll, and a pulse started
  // by the last frame may still be on at the first timeout, so the window checked starts at the
  // third timeout and ends at the last.
  LoopOptions options;
  options.restart_us = 10'000'000;
  LoopRun run(Frames(100) + std::vector<Step>(30, Step::kTimeout) + Frames(100), 0, options);
  ASSERT_TRUE(run.status.ok());
  const std::vector<int64_t>& t = run.camera.timeouts_us();
  ASSERT_EQ(t.size(), 30u);
  const int64_t from = t[2] - run.loop->origin_us();
  const int64_t to = t.back() - run.loop->origin_us();
  int on_before = 0;
  int on_after = 0;
  for (const drivers::Edge& e : run.recorder.edges()) {
    if (!e.on) continue;
    EXPECT_FALSE(e.t_us >= from && e.t_us <= to) << "a line turned on during the stall";
    on_before += e.t_us < from;
    on_after += e.t_us > to;
  }
  EXPECT_GE(on_before, 1) << "the scene should give guidance before the stall";
  EXPECT_GE(on_after, 1) << "and again after it";
  EXPECT_EQ(run.loop->tactor_counters().silenced, 1u);
  EXPECT_EQ(drivers::LinesOnAfter(run.recorder.edges()), 0);
}

TEST(Loop, AStopRequestEndsTheRunWithEveryLineOff) {
  ScriptedCamera camera(Frames(100000), 0);
  std::array<drivers::Edge, 4096> storage{};
  drivers::RecordingTactors recorder(storage);
  std::unique_ptr<Loop> loop;
  auto loop_made = Loop::Create({}, camera, recorder, {});
  ASSERT_TRUE(loop_made.ok()) << loop_made.status().message();
  loop = std::move(loop_made).value();
  std::atomic<bool> stop{false};
  std::thread stopper([&stop] {
    SleepUntilUs(MonotonicUs() + 400'000);
    stop.store(true);
  });
  ASSERT_TRUE(loop->Run({}, stop, nullptr).ok());
  stopper.join();
  EXPECT_LT(loop->counters().frames, 100000u);
  int pulses = 0;
  for (const drivers::Edge& e : recorder.edges()) pulses += e.on;
  EXPECT_GE(pulses, 1) << "the ring must have been guiding when the stop came";
  // 0 when the loop saw the flag and stopped the tactor thread before its next poll did.
  EXPECT_LE(loop->tactor_counters().stop_requests, 1u);
  EXPECT_EQ(recorder.lines_on(), 0);
  EXPECT_EQ(drivers::LinesOnAfter(recorder.edges()), 0);
}

TEST(Loop, ACameraThatChangesSizeIsTreatedAsFailed) {
  // Create for 640x480, then hand over a frame of another size: the loop must not read it.
  class ShrinkingCamera final : public drivers::FrameSource {
   public:
    const drivers::SourceInfo& info() const override { return info_; }
    const std::string& last_error() const override { return error_; }
    ReadResult Read(drivers::Frame& f) override {
      if (reads_++ >= 3) return ReadResult::kEnd;
      f = {};
      f.y = f.u = f.v = pixels_.data();
      f.width = 320;
      f.height = 240;
      f.y_stride = 320;
      f.chroma_stride = 160;
      return ReadResult::kFrame;
    }
    Status Restart() override { return {}; }

   private:
    drivers::SourceInfo info_{"shrinking camera", 640, 480, 30, -1, 0, 0, ""};
    std::string error_;
    std::vector<uint8_t> pixels_ = std::vector<uint8_t>(320 * 240 * 2, 128);
    int reads_ = 0;
  } camera;
  std::array<drivers::Edge, 64> storage{};
  drivers::RecordingTactors recorder(storage);
  std::unique_ptr<Loop> loop;
  auto loop_made = Loop::Create({}, camera, recorder, {});
  ASSERT_TRUE(loop_made.ok()) << loop_made.status().message();
  loop = std::move(loop_made).value();
  std::atomic<bool> stop{false};
  ASSERT_TRUE(loop->Run({.restart_us = 0, .max_backoff_us = 1000}, stop, nullptr).ok());
  EXPECT_EQ(loop->counters().frames, 0u);
  EXPECT_EQ(loop->counters().errors, 3u);
}

// The button's commands reach the loop through Post() from another thread (here the observer,
// on the loop thread, after the frames it counts): what each one started, in order.
TEST(Loop, PostedCommandsPauseResumeAndSwitchTheModeAndEachIsAnswered) {
  class Presser final : public LoopObserver {
   public:
    void Alive(int64_t) override {
      ++frames;
      if (frames == 200 || frames == 330) ok &= loop->Post(Command::kPauseToggle);
      if (frames == 460) ok &= loop->Post(Command::kModeToggle);
    }
    void StatePlayed(Cue state, int64_t) override { said.push_back(state); }
    Loop* loop = nullptr;
    int frames = 0;
    bool ok = true;
    std::vector<Cue> said;
  } presser;
  // 520 frames, at least 5 ms each: ready (0.7 s) has played before the pause, and the pause
  // (130 frames, at least 0.65 s) outlasts a guidance repeat (0.5 s).
  ScriptedCamera camera(Frames(520), 0);
  std::vector<drivers::Edge> storage(4096);
  drivers::RecordingTactors recorder(storage);
  std::vector<PatternStart> starts(512);
  auto made = Loop::Create({}, camera, recorder, {}, starts);
  ASSERT_TRUE(made.ok()) << made.status().message();
  std::unique_ptr<Loop> loop = std::move(made).value();
  presser.loop = loop.get();
  std::atomic<bool> stop{false};
  ASSERT_TRUE(loop->Run({.restart_us = 0}, stop, &presser).ok());
  EXPECT_TRUE(presser.ok);
  EXPECT_EQ(loop->counters().commands, 3u);
  EXPECT_EQ(presser.said,
            (std::vector<Cue>{Cue::kReady, Cue::kPaused, Cue::kResumed, Cue::kModeReach}));
  EXPECT_EQ(loop->counters().state_patterns, 4u);
  EXPECT_EQ(loop->ring().mode(), Mode::kReach);
  // No cue started while paused: from the paused pattern to the resumed one, state patterns only.
  bool paused = false;
  int cues_while_paused = 0, cues_otherwise = 0;
  for (const PatternStart& p : loop->pattern_starts()) {
    const auto cue = static_cast<Cue>(p.cue);
    if (cue == Cue::kPaused) paused = true;
    if (cue == Cue::kResumed) paused = false;
    if (!IsStateCue(cue)) (paused ? cues_while_paused : cues_otherwise) += 1;
  }
  EXPECT_EQ(cues_while_paused, 0);
  EXPECT_GE(cues_otherwise, 1) << "the scene has a tool and a target: the ring guides";
  EXPECT_EQ(drivers::LinesOnAfter(recorder.edges()), 0);
}

TEST(Loop, ACameraGoneLongerThanTheLostTimeIsSaidOnceAndItsReturnToo) {
  Config config;
  config.state.lost_after_ms = 50;
  class Listener final : public LoopObserver {
   public:
    void StatePlayed(Cue state, int64_t) override { said.push_back(state); }
    std::vector<Cue> said;
  } listener;
  // 40 timeouts of 5 ms each: 200 ms without frames, four times lost_after_ms.
  ScriptedCamera camera(Frames(40) + std::vector<Step>(40, Step::kTimeout) + Frames(40), 0);
  std::vector<drivers::Edge> storage(4096);
  drivers::RecordingTactors recorder(storage);
  auto made = Loop::Create(config, camera, recorder, {});
  ASSERT_TRUE(made.ok()) << made.status().message();
  std::unique_ptr<Loop> loop = std::move(made).value();
  std::atomic<bool> stop{false};
  ASSERT_TRUE(loop->Run({.restart_us = 10'000'000}, stop, &listener).ok());
  EXPECT_EQ(listener.said,
            (std::vector<Cue>{Cue::kReady, Cue::kCameraLost, Cue::kCameraBack}));
  EXPECT_EQ(drivers::LinesOnAfter(recorder.edges()), 0);
}

}  // namespace
}  // namespace fs::firmware
