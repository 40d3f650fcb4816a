// The setup page on the real loop: a pulse asked for over HTTP is felt, on the line asked for,
// for the guidance pulse and under the on-time cap, and every line ends off.
#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "fs/drivers/tactors.h"
#include "fs/firmware/clock.h"
#include "fs/firmware/frame_mailbox.h"
#include "fs/firmware/loop.h"
#include "fs/firmware/web.h"
#include "support/http_client.h"

namespace fs::firmware {
namespace {

constexpr char kToken[] = "fedcba9876543210fedcba9876543210";
constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kLeft = 3;  // fs::Tactor::kLeft; no state pattern the loop plays here uses it

// A still grey scene at 100 fps: no tool, no target, so the loop plays "ready" (up, up) and no
// guidance; whatever the left line does comes from the page. Ends after kFrames.
class GreyCamera final : public drivers::FrameSource {
 public:
  static constexpr uint64_t kFrames = 300;
  explicit GreyCamera(uint64_t frames = kFrames)
      : frames_(frames), y_(kWidth * kHeight, 120), uv_(kWidth * kHeight / 4, 128) {}
  const drivers::SourceInfo& info() const override { return info_; }
  const std::string& last_error() const override { return error_; }
  drivers::ReadResult Read(drivers::Frame& f) override {
    if (n_ == frames_) return drivers::ReadResult::kEnd;
    SleepUntilUs(MonotonicUs() + 10'000);
    f = {};
    f.y = y_.data();
    f.u = uv_.data();
    f.v = uv_.data();
    f.y_stride = kWidth;
    f.chroma_stride = kWidth / 2;
    f.width = kWidth;
    f.height = kHeight;
    f.format = drivers::PixelFormat::kI420;
    f.sequence = n_++;
    return drivers::ReadResult::kFrame;
  }

 private:
  drivers::SourceInfo info_{"grey camera", kWidth, kHeight, 100, -1, 0, 0, ""};
  std::string error_;
  uint64_t frames_;
  std::vector<uint8_t> y_, uv_;
  uint64_t n_ = 0;
};

TEST(WebLoop, APulseAskedForOverHttpIsFeltOnThatLine) {
  GreyCamera camera;
  std::vector<drivers::Edge> storage(1 << 12);
  drivers::RecordingTactors recorder(storage);
  Config config;
  auto made = Loop::Create(config, camera, recorder, {});
  ASSERT_TRUE(made.ok()) << made.status().message();
  std::unique_ptr<Loop> loop = std::move(made).value();
  FrameMailbox mailbox(kWidth, kHeight);
  loop->set_mailbox(&mailbox);
  WebOptions o;
  o.token = kToken;
  o.log = nullptr;
  auto started = WebServer::Start(o, mailbox, loop->page_commands());
  ASSERT_TRUE(started.ok()) << started.status().message();
  std::unique_ptr<WebServer> web = std::move(started.value());

  std::atomic<bool> stop{false};
  Status run;
  std::thread loop_thread([&] { run = loop->Run({}, stop, nullptr); });
  // Once the loop has published a frame, as the fitter would: look, then press "Left".
  int64_t frames_seen = 0;
  for (int i = 0; i < 200 && frames_seen == 0; ++i) {
    const testing::HttpReply r = testing::Get(web->port(), "/state.json");
    if (r.status == 200) frames_seen = nlohmann::json::parse(r.body)["counters"]["frames"];
    if (frames_seen == 0) SleepUntilUs(MonotonicUs() + 10'000);
  }
  EXPECT_GT(frames_seen, 0) << "the loop published nothing";
  const testing::HttpReply pressed = testing::Post(
      web->port(), "/action", std::string("action=pulse&tactor=left&token=") + kToken);
  EXPECT_EQ(pressed.status, 200) << pressed.body;
  loop_thread.join();
  web->Stop();
  ASSERT_TRUE(run.ok()) << run.message();

  // The edge log: the left line on once, then off, for the guidance pulse (within the tactor
  // thread's wake-up slack) and never past the cap.
  const std::span<const drivers::Edge> edges = recorder.edges();
  int ons = 0;
  size_t on_at = edges.size();
  for (size_t i = 0; i < edges.size(); ++i) {
    if (edges[i].line == kLeft && edges[i].on) {
      ++ons;
      on_at = i;
    }
  }
  std::string log;
  for (const drivers::Edge& e : edges) {
    log +=
        std::to_string(e.t_us) + "," + std::to_string(e.line) + "," + (e.on ? "on" : "off") + "\n";
  }
  for (const PatternStart& p : loop->pattern_starts()) {
    log += "start " + std::to_string(p.t_us) + " " + CueName(static_cast<Cue>(p.cue)) + "\n";
  }
  SCOPED_TRACE(log);
  ASSERT_EQ(ons, 1) << "one pulse on the left line";
  size_t off_at = on_at + 1;
  while (off_at < edges.size() && !(edges[off_at].line == kLeft && !edges[off_at].on)) ++off_at;
  ASSERT_LT(off_at, edges.size()) << "the left line went off again";
  const int64_t width_us = edges[off_at].t_us - edges[on_at].t_us;
  EXPECT_LE(width_us, int64_t{config.tactors.max_on_ms} * 1000);
  EXPECT_GE(width_us, int64_t{config.guidance.pulse_ms} * 1000);
  EXPECT_EQ(loop->counters().commands, 1u);
  // Every line off at the end.
  std::array<bool, 4> on{};
  for (const drivers::Edge& e : recorder.edges()) {
    if (e.line < 4) on[static_cast<size_t>(e.line)] = e.on;
  }
  EXPECT_EQ(on, (std::array<bool, 4>{}));
}

// The loop, its mailbox and the page; `act` runs (on this thread) once the loop has published a
// frame, and the loop is stopped a second after it (whatever a slow machine made of the start:
// a pattern asked for plays out whole).
template <class Act>
void RunWithPage(drivers::RecordingTactors& recorder, std::unique_ptr<Loop>& loop,
                 std::span<PatternStart> starts, Act act) {
  GreyCamera camera(/*frames=*/1'000'000);
  Config config;
  auto made = Loop::Create(config, camera, recorder, {}, starts);
  ASSERT_TRUE(made.ok()) << made.status().message();
  loop = std::move(made).value();
  FrameMailbox mailbox(kWidth, kHeight);
  loop->set_mailbox(&mailbox);
  WebOptions o;
  o.token = kToken;
  o.log = nullptr;
  auto started = WebServer::Start(o, mailbox, loop->page_commands());
  ASSERT_TRUE(started.ok()) << started.status().message();
  std::unique_ptr<WebServer> web = std::move(started.value());
  std::atomic<bool> stop{false};
  Status run;
  std::thread loop_thread([&] { run = loop->Run({}, stop, nullptr); });
  int64_t frames_seen = 0;
  for (int i = 0; i < 200 && frames_seen == 0; ++i) {
    const testing::HttpReply r = testing::Get(web->port(), "/state.json");
    if (r.status == 200) frames_seen = nlohmann::json::parse(r.body)["counters"]["frames"];
    if (frames_seen == 0) SleepUntilUs(MonotonicUs() + 10'000);
  }
  EXPECT_GT(frames_seen, 0) << "the loop published nothing";
  act(*web);
  SleepUntilUs(MonotonicUs() + 1'000'000);
  stop.store(true);
  loop_thread.join();
  web->Stop();
  ASSERT_TRUE(run.ok()) << run.message();
}

// "mode_reach" is left, left: the only left pulses of this run, each the state pulse long.
TEST(WebLoop, AStatePatternAskedForOverHttpIsFeltAsTheRingPlaysIt) {
  std::vector<drivers::Edge> storage(1 << 12);
  drivers::RecordingTactors recorder(storage);
  std::unique_ptr<Loop> loop;
  std::vector<PatternStart> starts(64);
  RunWithPage(recorder, loop, starts, [](WebServer& web) {
    const testing::HttpReply r = testing::Post(
        web.port(), "/action", std::string("action=state&state=mode_reach&token=") + kToken);
    EXPECT_EQ(r.status, 200) << r.body;
  });
  const Config config;
  const StateParams p = Resolved(config.state, config.guidance.pulse_ms, config.tactors.max_on_ms);
  std::vector<int64_t> widths;
  int64_t on_us = -1;
  for (const drivers::Edge& e : recorder.edges()) {
    if (e.line != kLeft) continue;
    if (e.on) {
      on_us = e.t_us;
    } else if (on_us >= 0) {
      widths.push_back(e.t_us - on_us);
      on_us = -1;
    }
  }
  ASSERT_EQ(widths.size(), 2u) << "left, left";
  // A step's end is planned from its planned start: a step the tactor thread began late by its
  // wake-up slack (poll_us, 1 ms) is that much shorter on the log.
  constexpr int64_t kSlackUs = 1000;
  for (int64_t w : widths) {
    EXPECT_GE(w, int64_t{p.pulse_ms} * 1000 - kSlackUs);
    EXPECT_LE(w, int64_t{config.tactors.max_on_ms} * 1000);
  }
  bool played = false;
  for (const PatternStart& s : loop->pattern_starts()) {
    played |= s.cue == static_cast<uint8_t>(Cue::kModeReach);
  }
  EXPECT_TRUE(played) << "the edge log names it";
  EXPECT_EQ(loop->ring().mode(), Mode::kTool) << "playing a mode's pattern does not switch";
}

// A colour sent to the page's queue is the loop's colour test from the next frame on: the
// loop's own publication says so.
TEST(WebLoop, ATargetColourFromThePageIsUsedBetweenFrames) {
  std::vector<drivers::Edge> storage(1 << 12);
  drivers::RecordingTactors recorder(storage);
  std::unique_ptr<Loop> loop;
  nlohmann::json after;
  RunWithPage(recorder, loop, {}, [&](WebServer& web) {
    ASSERT_TRUE(loop->page_commands().SetTargetColour({10, 200, 90, 110, 180, 220}));
    for (int i = 0; i < 200; ++i) {
      const testing::HttpReply r = testing::Get(web.port(), "/state.json");
      after = nlohmann::json::parse(r.body)["target_colour"];
      if (after["v"][0] == 180) break;
      SleepUntilUs(MonotonicUs() + 10'000);
    }
  });
  EXPECT_EQ(after["y"], (std::vector<int>{10, 200}));
  EXPECT_EQ(after["u"], (std::vector<int>{90, 110}));
  EXPECT_EQ(after["v"], (std::vector<int>{180, 220}));
}

}  // namespace
}  // namespace fs::firmware
