// The setup page's server as a browser and a stranger would meet it: on 127.0.0.1 at an
// ephemeral port, over raw sockets (tests/support/http_client.h), with a fake clock for the
// rate limit. Commands go to a recording sink here; web_loop_test.cc takes one through the loop.
#include "fs/firmware/web.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <sys/stat.h>
#include <turbojpeg.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fs/firmware/config.h"
#include "support/http_client.h"

namespace fs::firmware {
namespace {

using testing::Get;
using testing::Post;
using testing::SendRaw;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";
constexpr char kTokenHeader[] = "X-FingerSight-Token: 0123456789abcdef0123456789abcdef\r\n";
constexpr int kGrey = 128;
constexpr int kTipX = 200;  // camera pixels; the view is half that (640x480 -> 320x240)
constexpr int kTipY = 100;

// A red patch (camera pixels) on the grey scene: its chroma, for learning the colour.
constexpr int kPatchX0 = 300, kPatchY0 = 200, kPatchSide = 80;
constexpr uint8_t kPatchU = 100, kPatchV = 200, kPatchY = 90;

class RecordingSink final : public PageSink {
 public:
  bool Post(Command command) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (full) return false;
    commands_.push_back(command);
    return true;
  }
  bool PlayState(Cue state) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (full) return false;
    states_.push_back(state);
    return true;
  }
  bool SetTargetColour(const vision::ColourRange& colour) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (full) return false;
    colours_.push_back(colour);
    return true;
  }
  std::vector<Command> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::vector<Cue> states() {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_;
  }
  std::vector<vision::ColourRange> colours() {
    std::lock_guard<std::mutex> lock(mutex_);
    return colours_;
  }
  bool full = false;

 private:
  std::mutex mutex_;
  std::vector<Command> commands_;
  std::vector<Cue> states_;
  std::vector<vision::ColourRange> colours_;
};

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A wearer profile with a comment and a key of its own (which saving must keep), in /tmp.
std::filesystem::path WearersProfile(const std::string& prefix) {
  const auto profile =
      std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()) + ".toml");
  std::ofstream f(profile);
  f << "# the wearer's\n[guidance]\npulse_ms = 120\n";
  return profile;
}

class WebServerTest : public ::testing::Test {
 protected:
  void StartServer(bool view_token = false, std::string profile = {}) {
    WebOptions o;
    o.profile = std::move(profile);
    o.port = 0;
    o.token = kToken;
    o.view_token = view_token;
    o.aim_ms = aim_ms_;
    o.now_us = [this] { return now_us_; };
    o.log = log_ = std::tmpfile();
    auto started = WebServer::Start(o, mailbox_, sink_);
    ASSERT_TRUE(started.ok()) << started.status().message();
    server_ = std::move(started.value());
    port_ = server_->port();
    ASSERT_GT(port_, 0);
  }
  void TearDown() override {
    if (server_ != nullptr) server_->Stop();
    if (log_ != nullptr) std::fclose(log_);
  }
  // A grey frame with the tip and a target in it, in reach mode and paused.
  void PublishScene() {
    std::vector<uint8_t> y(640 * 480, kGrey);
    LoopSnapshot s;
    s.has_frame = true;
    s.t_us = 5'000'000;
    s.state = LoopState::kRunning;
    s.mode = Mode::kReach;
    s.paused = true;
    s.counters.frames = 42;
    s.counters.cues = 3;
    s.record.frame = 41;
    s.record.tool = vision::ToolState::kTracking;
    s.record.tip = {kTipX, kTipY};
    s.record.target = true;
    s.record.target_x = 500;
    s.record.target_y = 300;
    s.record.target_area = 2000;
    s.last_cue = Cue::kUp;
    s.last_cue_us = 4'900'000;
    mailbox_.Publish(s, y.data(), 640);
  }
  // The grey scene with a red patch, as an I420 frame (chroma and all).
  void PublishPatch() {
    std::vector<uint8_t> y(640 * 480, kGrey), u(320 * 240, 128), v(320 * 240, 128);
    for (int r = kPatchY0; r < kPatchY0 + kPatchSide; ++r) {
      for (int c = kPatchX0; c < kPatchX0 + kPatchSide; ++c) {
        y[static_cast<size_t>(r) * 640 + c] = kPatchY;
        u[static_cast<size_t>(r / 2) * 320 + c / 2] = kPatchU;
        v[static_cast<size_t>(r / 2) * 320 + c / 2] = kPatchV;
      }
    }
    LoopSnapshot s;
    s.has_frame = true;
    s.state = LoopState::kRunning;
    const vision::YuvView frame{{y.data(), 640, 480, 640}, u.data(), v.data(), 320, 1};
    mailbox_.Publish(s, frame);
  }
  std::string Log() {
    std::fflush(log_);
    std::rewind(log_);
    std::string text;
    char buf[512];
    while (std::fgets(buf, sizeof buf, log_) != nullptr) text += buf;
    return text;
  }

  FrameMailbox mailbox_{640, 480};
  RecordingSink sink_;
  std::unique_ptr<WebServer> server_;
  int port_ = 0;
  int64_t now_us_ = 0;
  int aim_ms_ = 300;  // action=aim watches the publications this long
  std::FILE* log_ = nullptr;
};

// Publishes a frame every 2 ms until destroyed: the target at (cx + dx, cy + dy) of a 640x480
// camera, moved by `drift` px on each publication (0: still, as the wearer holds it).
class AimPublisher {
 public:
  AimPublisher(FrameMailbox& mailbox, double dx, double dy, double drift, bool target = true)
      : thread_([this, &mailbox, dx, dy, drift, target] {
          std::vector<uint8_t> y(640 * 480, kGrey);
          LoopSnapshot s;
          s.has_frame = true;
          s.state = LoopState::kRunning;
          s.source_width = 640;
          s.source_height = 480;
          s.record.target = target;
          for (int i = 0; !stop_.load(); ++i) {
            // A tremor of +-1 px around the point, and the drift.
            s.record.target_x = static_cast<float>(320 + dx + (i % 3 - 1) + drift * i);
            s.record.target_y = static_cast<float>(240 + dy + ((i / 3) % 3 - 1));
            mailbox.Publish(s, y.data(), 640);
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          }
        }) {}
  ~AimPublisher() {
    stop_.store(true);
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST_F(WebServerTest, ThePageLoadsFromTheBinary) {
  StartServer();
  const testing::HttpReply r = Get(port_, "/");
  ASSERT_EQ(r.status, 200);
  EXPECT_NE(r.Header("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(r.body.find("<title>FingerSight setup</title>"), std::string::npos);
  EXPECT_NE(r.body.find("/action"), std::string::npos);
  EXPECT_NE(r.body.find("/stream"), std::string::npos);
}

TEST_F(WebServerTest, StateJsonSaysWhatTheLoopPublished) {
  StartServer();
  {
    const nlohmann::json before = nlohmann::json::parse(Get(port_, "/state.json").body);
    EXPECT_FALSE(before["published"].get<bool>());
  }
  PublishScene();
  const testing::HttpReply r = Get(port_, "/state.json");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.Header("Content-Type"), "application/json");
  const nlohmann::json j = nlohmann::json::parse(r.body);
  EXPECT_TRUE(j["published"].get<bool>());
  EXPECT_EQ(j["mode"], "reach");
  EXPECT_TRUE(j["paused"].get<bool>());
  EXPECT_EQ(j["state"], "running");
  EXPECT_EQ(j["counters"]["frames"], 42);
  EXPECT_EQ(j["counters"]["cues"], 3);
  EXPECT_EQ(j["last_cue"]["cue"], CueName(Cue::kUp));
  EXPECT_EQ(j["frame"]["tip"]["x"], kTipX);
  EXPECT_EQ(j["frame"]["tool"], "tracking");
  EXPECT_EQ(j["view"]["width"], 320);
}

// Decoded back to RGB: the view's size, grey where nothing is drawn, the tip's green cross
// where the tip is.
TEST_F(WebServerTest, FrameJpegDecodesToTheViewWithTheTipDrawn) {
  StartServer();
  EXPECT_EQ(Get(port_, "/frame.jpg").status, 503);  // nothing published yet
  PublishScene();
  const testing::HttpReply r = Get(port_, "/frame.jpg");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.Header("Content-Type"), "image/jpeg");
  tjhandle tj = tjInitDecompress();
  int w = 0, h = 0, sub = 0, space = 0;
  auto* data = reinterpret_cast<const unsigned char*>(r.body.data());
  ASSERT_EQ(tjDecompressHeader3(tj, data, r.body.size(), &w, &h, &sub, &space), 0);
  ASSERT_EQ(w, 320);
  ASSERT_EQ(h, 240);
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  ASSERT_EQ(tjDecompress2(tj, data, r.body.size(), rgb.data(), w, 0, h, TJPF_RGB, 0), 0);
  tjDestroy(tj);
  const auto at = [&](int x, int y, int c) {
    return int{rgb[(static_cast<size_t>(y) * w + x) * 3 + c]};
  };
  // Far from every mark: the frame's grey (JPEG is lossy: within a few levels).
  EXPECT_NEAR(at(20, 220, 0), kGrey, 6);
  EXPECT_NEAR(at(20, 220, 1), kGrey, 6);
  // On the cross, a little off its centre (the arrow from the view's centre is elsewhere).
  const int x = kTipX / 2 + 4, y = kTipY / 2;
  EXPECT_GT(at(x, y, 1), 200) << "green";
  EXPECT_LT(at(x, y, 0), 90) << "not grey";
}

TEST_F(WebServerTest, StreamSendsJpegPartsOfTheNewestFrame) {
  StartServer();
  PublishScene();
  // Read a little of the endless answer: the header and the first part or two.
  const testing::HttpReply r =
      SendRaw(port_, "GET /stream HTTP/1.1\r\nHost: x\r\n\r\n", /*max_bytes=*/8000, 2000);
  ASSERT_EQ(r.status, 200);
  EXPECT_NE(r.Header("Content-Type").find("multipart/x-mixed-replace; boundary="),
            std::string::npos);
  EXPECT_EQ(r.body.rfind("--fingersightframe\r\nContent-Type: image/jpeg\r\n", 0), 0u);
  const size_t jpeg = r.body.find("\r\n\r\n");
  ASSERT_NE(jpeg, std::string::npos);
  EXPECT_EQ(static_cast<uint8_t>(r.body[jpeg + 4]), 0xff);  // SOI
  EXPECT_EQ(static_cast<uint8_t>(r.body[jpeg + 5]), 0xd8);
}

TEST_F(WebServerTest, AnActionWithoutTheTokenIsRefusedAndPostsNothing) {
  StartServer();
  EXPECT_EQ(Post(port_, "/action", "action=pulse&tactor=up").status, 403);
  EXPECT_EQ(Post(port_, "/action", "action=pulse&tactor=up&token=wrong").status, 403);
  EXPECT_EQ(Post(port_, "/action", "action=pause", "X-FingerSight-Token: 0123\r\n").status, 403);
  EXPECT_TRUE(sink_.commands().empty());
  EXPECT_NE(Log().find("fingersight: web: 403 POST /action from 127.0.0.1"), std::string::npos);
}

TEST_F(WebServerTest, ActionsWithTheTokenReachTheCommandQueue) {
  StartServer();
  EXPECT_EQ(Post(port_, "/action", "action=pulse&tactor=left", kTokenHeader).status, 200);
  EXPECT_EQ(Post(port_, "/action", std::string("action=pause&token=") + kToken).status, 200);
  EXPECT_EQ(Post(port_, "/action", "action=resume", kTokenHeader).status, 200);
  EXPECT_EQ(Post(port_, "/action", "action=mode&mode=reach", kTokenHeader).status, 200);
  EXPECT_EQ(sink_.commands(), (std::vector<Command>{Command::kPulseLeft, Command::kPause,
                                                    Command::kResume, Command::kModeReach}));
  sink_.full = true;
  EXPECT_EQ(Post(port_, "/action", "action=pause", kTokenHeader).status, 503);
}

TEST_F(WebServerTest, MalformedRequestsGet400AndOneLogLine) {
  StartServer();
  EXPECT_EQ(Post(port_, "/action", "action=dance", kTokenHeader).status, 400);
  EXPECT_EQ(Post(port_, "/action", "action=pulse&tactor=middle", kTokenHeader).status, 400);
  EXPECT_EQ(Post(port_, "/action", "action=pulse", kTokenHeader).status, 400);
  EXPECT_EQ(Post(port_, "/action", "nothing", kTokenHeader).status, 400);
  EXPECT_EQ(SendRaw(port_, "BLAH\r\n\r\n").status, 400);  // no request line civetweb can read
  EXPECT_TRUE(sink_.commands().empty());
  const std::string log = Log();
  EXPECT_NE(log.find("400 POST /action from 127.0.0.1: action= takes"), std::string::npos) << log;
  EXPECT_NE(log.find("fingersight: web: 400 from"), std::string::npos) << log;
}

TEST_F(WebServerTest, AnOversizedBodyGets413) {
  StartServer();
  const std::string big = "action=pause&pad=" + std::string(2000, 'x');
  EXPECT_EQ(Post(port_, "/action", big, kTokenHeader).status, 413);
  // No length given: read up to the limit, refused past it.
  const std::string chunked = "POST /action HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n" +
                              std::string(kTokenHeader) + "\r\n7d0\r\n" + std::string(2000, 'x') +
                              "\r\n0\r\n\r\n";
  EXPECT_EQ(SendRaw(port_, chunked).status, 413);
  EXPECT_TRUE(sink_.commands().empty());
}

TEST_F(WebServerTest, ABurstOfActionsIsCutOffAndTimeLetsMoreThrough) {
  StartServer();
  int ok = 0, limited = 0;
  for (int i = 0; i < 15; ++i) {
    const int status = Post(port_, "/action", "action=pulse&tactor=up", kTokenHeader).status;
    ok += status == 200;
    limited += status == 429;
  }
  EXPECT_EQ(ok, 10);  // action_burst
  EXPECT_EQ(limited, 5);
  now_us_ += 1'000'000;  // five a second refill
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(Post(port_, "/action", "action=pulse&tactor=up", kTokenHeader).status, 200);
  }
  EXPECT_EQ(Post(port_, "/action", "action=pulse&tactor=up", kTokenHeader).status, 429);
  EXPECT_EQ(sink_.commands().size(), 15u);
}

TEST_F(WebServerTest, NoFileIsServedAndUnknownPathsGet404) {
  StartServer();
  EXPECT_EQ(Get(port_, "/etc/passwd").status, 404);
  const int up = Get(port_, "/../../../../etc/passwd").status;
  EXPECT_TRUE(up == 404 || up == 400) << up;
  EXPECT_EQ(Get(port_, "/index.html").status, 404);
  EXPECT_EQ(Get(port_, "/action").status, 405);
  EXPECT_EQ(Post(port_, "/state.json", "", kTokenHeader).status, 405);
}

TEST_F(WebServerTest, WithViewTokenTheViewNeedsTheTokenToo) {
  StartServer(/*view_token=*/true);
  PublishScene();
  EXPECT_EQ(Get(port_, "/state.json").status, 403);
  EXPECT_EQ(Get(port_, "/").status, 403);
  EXPECT_EQ(Get(port_, std::string("/state.json?token=") + kToken).status, 200);
  EXPECT_EQ(Get(port_, "/frame.jpg", kTokenHeader).status, 200);
}

TEST_F(WebServerTest, AStatePatternIsAskedForByItsName) {
  StartServer();
  EXPECT_EQ(Post(port_, "/action", "action=state&state=camera_lost", kTokenHeader).status, 200);
  EXPECT_EQ(Post(port_, "/action", "action=state&state=mode_reach", kTokenHeader).status, 200);
  EXPECT_EQ(Post(port_, "/action", "action=state&state=dance", kTokenHeader).status, 400);
  EXPECT_EQ(Post(port_, "/action", "action=state", kTokenHeader).status, 400);
  EXPECT_EQ(Post(port_, "/action", "action=state&state=ready").status, 403);
  EXPECT_EQ(sink_.states(), (std::vector<Cue>{Cue::kCameraLost, Cue::kModeReach}));
  EXPECT_TRUE(sink_.commands().empty());
}

// The tap is in view pixels (the 640x480 camera is shown at 320x240): the patch's middle.
TEST_F(WebServerTest, ATapLearnsTheColourThereFromThePublishedChroma) {
  StartServer();
  PublishPatch();
  const int tap_x = (kPatchX0 + kPatchSide / 2) / 2, tap_y = (kPatchY0 + kPatchSide / 2) / 2;
  const testing::HttpReply r =
      Post(port_, "/action",
           "action=learn&x=" + std::to_string(tap_x) + "&y=" + std::to_string(tap_y), kTokenHeader);
  ASSERT_EQ(r.status, 200) << r.body;
  const nlohmann::json j = nlohmann::json::parse(r.body);
  EXPECT_LE(j["u"][0].get<int>(), kPatchU);
  EXPECT_GE(j["u"][1].get<int>(), kPatchU);
  EXPECT_LE(j["v"][0].get<int>(), kPatchV);
  EXPECT_GE(j["v"][1].get<int>(), kPatchV);
  EXPECT_LE(j["y"][0].get<int>(), kPatchY);
  EXPECT_GE(j["y"][1].get<int>(), kPatchY);
  EXPECT_GT(j["v"][0].get<int>(), 128) << "the grey around it is not in the range";
  // In camera pixels: the patch, within the edge of one chroma sample at the view's scale.
  EXPECT_NEAR(j["area_px"].get<int>(), kPatchSide * kPatchSide, 4 * kPatchSide * 4);
  EXPECT_EQ(j["elsewhere_px"], 0);
  // Used live: the same six bounds to the loop.
  EXPECT_EQ(Post(port_, "/action", "action=colour_use", kTokenHeader).status, 200);
  ASSERT_EQ(sink_.colours().size(), 1u);
  EXPECT_EQ(sink_.colours()[0].v_min, j["v"][0].get<int>());
  // On the grey: refused with the reason, and nothing new to use.
  const testing::HttpReply grey = Post(port_, "/action", "action=learn&x=20&y=20", kTokenHeader);
  EXPECT_EQ(grey.status, 422);
  EXPECT_NE(grey.body.find("no colour learnt at (20, 20)"), std::string::npos) << grey.body;
  EXPECT_EQ(Post(port_, "/action", "action=learn&x=320&y=5", kTokenHeader).status, 400);
  EXPECT_EQ(Post(port_, "/action", "action=learn&x=1", kTokenHeader).status, 400);
}

TEST_F(WebServerTest, SavingWithoutAProfileIsAConflictThatNamesTheKey) {
  StartServer();
  EXPECT_EQ(Post(port_, "/action", "action=colour_save", kTokenHeader).status, 409);  // none yet
  PublishPatch();
  ASSERT_EQ(Post(port_, "/action", "action=learn&x=170&y=120", kTokenHeader).status, 200);
  const testing::HttpReply r = Post(port_, "/action", "action=colour_save", kTokenHeader);
  EXPECT_EQ(r.status, 409);
  EXPECT_NE(r.body.find("set wearer.profile"), std::string::npos) << r.body;
  const testing::HttpReply m =
      Post(port_, "/action", "action=mounting&rotation=90&mirror=true", kTokenHeader);
  EXPECT_EQ(m.status, 409);
}

// The profile as `calibrate --colour` and the runtime read it: LoadConfigFile takes the saved
// keys, and the keys already there stay.
TEST_F(WebServerTest, SaveWritesTheColourAndTheMountingIntoTheWearerProfile) {
  const auto profile = WearersProfile("fs_web_profile_");
  StartServer(false, profile.string());
  PublishPatch();
  const testing::HttpReply learnt =
      Post(port_, "/action", "action=learn&x=170&y=120", kTokenHeader);
  ASSERT_EQ(learnt.status, 200) << learnt.body;
  const nlohmann::json j = nlohmann::json::parse(learnt.body);
  ASSERT_EQ(Post(port_, "/action", "action=colour_save", kTokenHeader).status, 200);
  ASSERT_EQ(sink_.colours().size(), 1u) << "saved and used live";
  ASSERT_EQ(Post(port_, "/action", "action=mounting&rotation=270&mirror=true", kTokenHeader).status,
            200);
  EXPECT_EQ(Post(port_, "/action", "action=mounting&rotation=45&mirror=true", kTokenHeader).status,
            400);
  EXPECT_EQ(Post(port_, "/action", "action=mounting&rotation=90&mirror=yes", kTokenHeader).status,
            400);
  Config config;
  const Status loaded = LoadConfigFile(config, profile.string());
  ASSERT_TRUE(loaded.ok()) << loaded.message() << "\n" << ReadFile(profile);
  EXPECT_EQ(config.vision.target.v_min, j["v"][0].get<int>());
  EXPECT_EQ(config.vision.target.u_max, j["u"][1].get<int>());
  EXPECT_EQ(config.guidance.rotation, 270);
  EXPECT_TRUE(config.guidance.mirror);
  EXPECT_EQ(config.guidance.pulse_ms, 120);
  EXPECT_NE(ReadFile(profile).find("# the wearer's"), std::string::npos);
  std::filesystem::remove(profile);
}

TEST_F(WebServerTest, AimMeasuresTheTargetsOffsetOnThePublicationsAndSavesIt) {
  const auto profile = WearersProfile("fs_web_aim_");
  StartServer(false, profile.string());
  EXPECT_EQ(Post(port_, "/action", "action=aim_save", kTokenHeader).status, 409)
      << "nothing measured yet";
  nlohmann::json j;
  {
    const AimPublisher still(mailbox_, 24, -16, 0);
    const testing::HttpReply r = Post(port_, "/action", "action=aim", kTokenHeader);
    ASSERT_EQ(r.status, 200) << r.body;
    j = nlohmann::json::parse(r.body);
  }
  EXPECT_EQ(j["aim_dx"].get<int>(), 24);
  EXPECT_EQ(j["aim_dy"].get<int>(), -16);
  EXPECT_LE(j["spread_px"].get<double>(), 2.0);
  EXPECT_GE(j["used"].get<int>(), 15);
  EXPECT_EQ(j["used"].get<int>(), j["frames"].get<int>());
  ASSERT_EQ(Post(port_, "/action", "action=aim_save", kTokenHeader).status, 200);
  Config config;
  const Status loaded = LoadConfigFile(config, profile.string());
  ASSERT_TRUE(loaded.ok()) << loaded.message() << "\n" << ReadFile(profile);
  EXPECT_EQ(config.guidance.aim_dx, 24);
  EXPECT_EQ(config.guidance.aim_dy, -16);
  EXPECT_EQ(config.guidance.pulse_ms, 120);
  EXPECT_NE(ReadFile(profile).find("on the setup page: target in"), std::string::npos);
  std::filesystem::remove(profile);
}

TEST_F(WebServerTest, AimRefusesAMovingTargetAndOneNotInView) {
  StartServer();
  {
    const AimPublisher rolling(mailbox_, 0, 0, 0.5);  // rolls 0.5 px a publication
    const testing::HttpReply r = Post(port_, "/action", "action=aim", kTokenHeader);
    EXPECT_EQ(r.status, 422) << r.body;
    EXPECT_NE(r.body.find("the target moved during the measurement"), std::string::npos) << r.body;
    EXPECT_NE(r.body.find("hold the ring and the target still"), std::string::npos) << r.body;
  }
  {
    const AimPublisher none(mailbox_, 0, 0, 0, /*target=*/false);
    const testing::HttpReply r = Post(port_, "/action", "action=aim", kTokenHeader);
    EXPECT_EQ(r.status, 422) << r.body;
    EXPECT_NE(r.body.find("too few frames with the target: target in 0 of"), std::string::npos)
        << r.body;
  }
  EXPECT_EQ(Post(port_, "/action", "action=aim_save", kTokenHeader).status, 409)
      << "a refused measurement is not kept";
}

// civetweb's master thread looks at its stop flag between 2 s polls; Stop() wakes it with
// connections to its own port. Counted, not timed: mg_stop returned within a few wake-ups (20 ms
// apart; an unwoken poll would take about a hundred), and the open stream was ended.
TEST_F(WebServerTest, StopEndsAnOpenStreamAfterAFewWakeUps) {
  StartServer();
  PublishScene();
  testing::HttpReply stream;
  std::thread viewer(
      [&] { stream = SendRaw(port_, "GET /stream HTTP/1.1\r\nHost: x\r\n\r\n", 1 << 22, 20000); });
  for (int i = 0; i < 500 && server_->counters().frames_encoded == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  server_->Stop();
  viewer.join();
  EXPECT_EQ(stream.status, 200);
  EXPECT_NE(stream.body.find("--fingersightframe"), std::string::npos);
  const uint64_t wakeups = server_->counters().stop_wakeups;
  EXPECT_GE(wakeups, 1u);
  EXPECT_LE(wakeups, 25u) << "mg_stop waited for its master thread's poll";
}

TEST(WebOverlay, TheTactorDiagramFillsTheLineOfAPulseStillPlaying) {
  LoopSnapshot s;
  s.has_frame = true;
  s.width = 320;
  s.height = 240;
  s.scale = 2;
  s.t_us = 1'000'000;
  s.last_cue = Cue::kLeft;
  s.last_cue_us = s.t_us - 20'000;
  s.last_cue_duration_us = 90'000;
  std::vector<uint8_t> luma(320 * 240, kGrey), rgb(320 * 240 * 3);
  const auto pixel = [&](const TactorDisc& d, int c) {
    return int{rgb[(static_cast<size_t>(d.y) * 320 + d.x) * 3 + c]};
  };
  DrawOverlay(s, luma.data(), nullptr, nullptr, rgb.data());
  const TactorDisc left = TactorDiscOf(s, LineOf(Tactor::kLeft));
  const TactorDisc up = TactorDiscOf(s, LineOf(Tactor::kUp));
  EXPECT_LT(left.x, up.x);
  EXPECT_GT(left.y, up.y);
  EXPECT_EQ(pixel(left, 0), 255) << "left filled orange";
  EXPECT_EQ(pixel(left, 2), 0);
  EXPECT_LT(pixel(up, 0), kGrey) << "up's middle: the panel's darkened grey";
  s.t_us = s.last_cue_us + 100'000;  // the pulse is over
  DrawOverlay(s, luma.data(), nullptr, nullptr, rgb.data());
  EXPECT_LT(pixel(left, 0), kGrey);
}

TEST(WebOverlay, WhatPassesTheColourTestIsTintedRed) {
  LoopSnapshot s;
  s.has_frame = true;
  s.width = 320;
  s.height = 240;
  s.target_colour = {0, 255, 0, 120, 170, 255};
  std::vector<uint8_t> luma(320 * 240, kGrey), u(160 * 120, 128), v(160 * 120, 128),
      rgb(320 * 240 * 3);
  u[60 * 160 + 40] = 100;  // view pixels (80..81, 120..121)
  v[60 * 160 + 40] = 200;
  DrawOverlay(s, luma.data(), u.data(), v.data(), rgb.data());
  const auto at = [&](int x, int y, int c) {
    return int{rgb[(static_cast<size_t>(y) * 320 + x) * 3 + c]};
  };
  EXPECT_GT(at(81, 121, 0), at(81, 121, 1) + 60) << "tinted";
  EXPECT_EQ(at(10, 10, 0), kGrey) << "grey fails the test: untouched";
  EXPECT_EQ(at(10, 10, 1), kGrey);
}

TEST(WebToken, IsThirtyTwoHexDigitsAndNewEachTime) {
  auto a = MakeToken();
  auto b = MakeToken();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->size(), 32u);
  EXPECT_EQ(a->find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(*a, *b);
}

TEST(WebToken, FileIsReadableByItsOwnerOnly) {
  const auto path =
      std::filesystem::temp_directory_path() / ("fs_web_token_" + std::to_string(::getpid()));
  {
    std::ofstream wide(path);  // there before, with the umask's wider mode
  }
  ::chmod(path.c_str(), 0644);
  ASSERT_TRUE(WriteTokenFile(path.string(), kToken).ok());
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, kToken);
  std::filesystem::remove(path);
  const Status s = WriteTokenFile("/nonexistent-dir/web-token", kToken);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("web.token_file: cannot write /nonexistent-dir/web-token"),
            std::string::npos);
}

// The service's state directory first, then beside the wearer's profile, then a desktop
// session's runtime directory; nothing when none is there (the page says so and stays off).
TEST(WebToken, DefaultFileIsTheStateDirectoryThenBesideTheProfileThenTheRuntimeDirectory) {
  const char* keep_state = std::getenv("STATE_DIRECTORY");
  const char* keep_run = std::getenv("XDG_RUNTIME_DIR");
  const std::string state = keep_state ? keep_state : "", run = keep_run ? keep_run : "";
  ::setenv("STATE_DIRECTORY", "/var/lib/fingersight:/var/lib/other", 1);
  ::setenv("XDG_RUNTIME_DIR", "/run/user/1000", 1);
  EXPECT_EQ(DefaultTokenFile("/home/w/wearer.toml"), "/var/lib/fingersight/web-token");
  ::unsetenv("STATE_DIRECTORY");
  EXPECT_EQ(DefaultTokenFile("/home/w/wearer.toml"), "/home/w/web-token");
  EXPECT_EQ(DefaultTokenFile(""), "/run/user/1000/fingersight-web-token");
  ::unsetenv("XDG_RUNTIME_DIR");
  EXPECT_EQ(DefaultTokenFile(""), "");
  if (keep_state) ::setenv("STATE_DIRECTORY", state.c_str(), 1);
  if (keep_run) ::setenv("XDG_RUNTIME_DIR", run.c_str(), 1);
}

TEST(WebAddress, TakesAPortOrAnAddressAndAPort) {
  std::string addr = "127.0.0.1";
  int port = 0;
  ASSERT_TRUE(ParseWebAddress("8080", addr, port).ok());
  EXPECT_EQ(addr, "127.0.0.1");
  EXPECT_EQ(port, 8080);
  ASSERT_TRUE(ParseWebAddress("0.0.0.0:9000", addr, port).ok());
  EXPECT_EQ(addr, "0.0.0.0");
  EXPECT_EQ(port, 9000);
  ASSERT_TRUE(ParseWebAddress("[::1]:81", addr, port).ok());
  EXPECT_EQ(addr, "::1");
  for (const char* bad : {"", "http", "99999", "1.2.3:80", "localhost:80", "1.2.3.4:"}) {
    const Status s = ParseWebAddress(bad, addr, port);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(s.message().find("takes PORT or ADDR:PORT"), std::string::npos) << bad;
  }
}

}  // namespace
}  // namespace fs::firmware
