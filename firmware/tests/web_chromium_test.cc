// The setup page as a fitter's browser meets it: Debian's headless Chromium, driven over the
// DevTools protocol (tests/support/cdp_client.h), loads the page from the real loop and server
// (a moving scene, the recording tactor backend). Two screenshots 3 s apart differ (the live view
// moved); the DOM has the page's buttons, the ones its script made included, and the state its
// script fetched. Then "Up" is clicked through the browser's input pipeline, as a finger would:
// the up line plays one guidance pulse in the edge log and the page says so. A second page
// without the token clicks "Up" too: the server refuses, the page shows the refusal, no edge.
//
// Skipped, with the reason, where chromium is not installed (`tools/dev test` installs it; a
// build run by hand may not have it). FS_SCREENSHOT_DIR, when set, keeps the two screenshots
// there (docs/setup_page_*.png).
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "fs/drivers/tactors.h"
#include "fs/firmware/clock.h"
#include "fs/firmware/frame_mailbox.h"
#include "fs/firmware/loop.h"
#include "fs/firmware/web.h"
#include "support/cdp_client.h"

namespace fs::firmware {
namespace {

constexpr char kToken[] = "00112233445566778899aabbccddeeff";
constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kUp = 0;  // fs::Tactor::kUp
constexpr int kPatch = 60;
// The patch's move per frame: slow enough never to wrap within the test (~10 s, 300 frames),
// so the two shots (3 s apart) never catch it in the same place.
constexpr int kStepPx = 1;
// Where the view is in a shot of the page in a 480 px wide window: the first thing under the
// heading, 464 x 348 at (8, 81). Compared inside a margin, so the summary text below it (which
// changes too: the frame count) cannot make two shots differ.
constexpr int kViewX0 = 16, kViewX1 = 464, kViewY0 = 90, kViewY1 = 420;
// The window the docs' shots are taken in: a phone's width, the whole page's height.
constexpr int kWindowWidth = 480, kWindowHeight = 1750;
constexpr int64_t kShotGapUs = 3'000'000;
// Bounds on the browser, generous for a loaded 2-core machine: a page's script run, a frame
// shown, a message after a click (the server answers in a few ms).
constexpr int kPageDeadlineMs = 15'000;
// A pulse plays out in 90 ms once the loop has the command (a frame, 33 ms, at most).
constexpr int64_t kPulseDeadlineUs = 1'000'000;
// How late the tactor thread may wake for the off edge: sub-millisecond on an idle machine,
// a few ms with Chromium rendering on the other core.
constexpr int64_t kWakeSlackUs = 10'000;

// A red patch (it passes the default target test) sliding across a shaded table at 30 fps,
// until stopped.
class MovingCamera final : public drivers::FrameSource {
 public:
  MovingCamera() : y_(kWidth * kHeight), u_(kWidth * kHeight / 4), v_(kWidth * kHeight / 4) {}
  const drivers::SourceInfo& info() const override { return info_; }
  const std::string& last_error() const override { return error_; }
  drivers::ReadResult Read(drivers::Frame& f) override {
    SleepUntilUs(MonotonicUs() + 33'000);
    const int x0 = static_cast<int>((n_ * kStepPx) % (kWidth - kPatch));
    for (int r = 0; r < kHeight; ++r) {
      for (int c = 0; c < kWidth; ++c) {
        const bool patch = c >= x0 && c < x0 + kPatch && r >= 200 && r < 200 + kPatch;
        y_[static_cast<size_t>(r) * kWidth + c] =
            patch ? 90 : static_cast<uint8_t>(60 + (r + c) * 100 / (kWidth + kHeight));
      }
    }
    for (int r = 0; r < kHeight / 2; ++r) {
      for (int c = 0; c < kWidth / 2; ++c) {
        const bool patch =
            2 * c >= x0 && 2 * c < x0 + kPatch && 2 * r >= 200 && 2 * r < 200 + kPatch;
        u_[static_cast<size_t>(r) * (kWidth / 2) + c] = patch ? 100 : 128;
        v_[static_cast<size_t>(r) * (kWidth / 2) + c] = patch ? 200 : 128;
      }
    }
    f = {};
    f.y = y_.data();
    f.u = u_.data();
    f.v = v_.data();
    f.y_stride = kWidth;
    f.chroma_stride = kWidth / 2;
    f.width = kWidth;
    f.height = kHeight;
    f.format = drivers::PixelFormat::kI420;
    f.sequence = n_++;
    return drivers::ReadResult::kFrame;
  }

 private:
  drivers::SourceInfo info_{"moving scene", kWidth, kHeight, 30, -1, 0, 0, ""};
  std::string error_;
  std::vector<uint8_t> y_, u_, v_;
  uint64_t n_ = 0;
};

std::string Chromium() {
  for (const char* path : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (::access(path, X_OK) == 0) return path;
  }
  return {};
}

// The recording backend behind a lock: the tactor thread writes the edge log while the test
// reads it (RecordingTactors itself is for one thread).
class LockedRecorder final : public drivers::TactorOutput {
 public:
  explicit LockedRecorder(std::span<drivers::Edge> storage) : recorder_(storage) {}
  bool Set(int line, bool on, int64_t t_us) override {
    const std::lock_guard lock(mutex_);
    return recorder_.Set(line, on, t_us);
  }
  bool AllOff(int64_t t_us) override {
    const std::lock_guard lock(mutex_);
    return recorder_.AllOff(t_us);
  }
  std::vector<drivers::Edge> Edges() const {
    const std::lock_guard lock(mutex_);
    const std::span<const drivers::Edge> e = recorder_.edges();
    return {e.begin(), e.end()};
  }

 private:
  mutable std::mutex mutex_;
  drivers::RecordingTactors recorder_;
};

int UpOns(const std::vector<drivers::Edge>& edges) {
  return static_cast<int>(std::count_if(
      edges.begin(), edges.end(), [](const drivers::Edge& e) { return e.line == kUp && e.on; }));
}

bool AllOff(const std::vector<drivers::Edge>& edges) { return drivers::LinesOnAfter(edges) == 0; }

// The edge log once `done` holds of it, or as it is after timeout_us.
template <class Done>
std::vector<drivers::Edge> EdgesOnce(const LockedRecorder& recorder, Done done,
                                     int64_t timeout_us) {
  const int64_t end_us = MonotonicUs() + timeout_us;
  for (;;) {
    std::vector<drivers::Edge> edges = recorder.Edges();
    if (done(edges) || MonotonicUs() >= end_us) return edges;
    SleepUntilUs(MonotonicUs() + 10'000);
  }
}

// The loop on its own thread, stopped and joined on every way out of the test.
class RunningLoop {
 public:
  explicit RunningLoop(Loop& loop)
      : thread_([this, &loop] { run_ = loop.Run({}, stop_, nullptr); }) {}
  ~RunningLoop() { (void)Stop(); }
  Status Stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    return run_;
  }

 private:
  std::atomic<bool> stop_{false};
  Status run_;
  std::thread thread_;
};

// The shot as RGB (libpng's simplified reader); empty when it is not a PNG.
std::vector<uint8_t> DecodePng(const std::string& bytes, int& width, int& height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) == 0) return {};
  image.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> pixels(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr) == 0) return {};
  width = static_cast<int>(image.width);
  height = static_cast<int>(image.height);
  return pixels;
}

// Opens `url` in a new page and waits until the page's script has made its buttons; the page
// holds an endless MJPEG <img>, so its load event may never come and is not waited for.
Result<std::string> OpenSetupPage(testing::CdpBrowser& browser, const std::string& url) {
  FS_TRY_ASSIGN(std::string page, browser.OpenPage(kWindowWidth, kWindowHeight));
  FS_TRY(browser.Call("Page.navigate", {{"url", url}}, page));
  FS_TRY(browser.WaitFor(page,
                         "document.querySelector('[data-tactor=up]') !== null && "
                         "document.querySelector('[data-state=fault]') !== null",
                         kPageDeadlineMs));
  return page;
}

// Scrolls "Up" into view and clicks its centre through the input pipeline (not element.click()).
Status ClickUp(testing::CdpBrowser& browser, const std::string& page) {
  FS_TRY_ASSIGN(const nlohmann::json centre,
                browser.Evaluate(page,
                                 "(() => { const b = document.querySelector('[data-tactor=up]');"
                                 " b.scrollIntoView({block: 'center'});"
                                 " const r = b.getBoundingClientRect();"
                                 " return [r.left + r.width / 2, r.top + r.height / 2]; })()"));
  if (!centre.is_array() || centre.size() != 2 || !centre[0].is_number() ||
      !centre[1].is_number()) {
    return Status::Internal("the Up button has no box: " + centre.dump());
  }
  return browser.Click(page, centre[0].get<double>(), centre[1].get<double>());
}

std::string MessageShown(testing::CdpBrowser& browser, const std::string& page) {
  const Result<nlohmann::json> msg =
      browser.Evaluate(page, "document.getElementById('msg').textContent");
  return msg.ok() && msg->is_string() ? msg->get<std::string>() : msg.status().message();
}

TEST(WebChromium, ThePageLoadsItsViewUpdatesAndAClickOnUpPlaysThePulse) {
  const std::string chromium = Chromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium): the headless "
                    "browser test of the setup page is skipped";
  }
  MovingCamera camera;
  std::vector<drivers::Edge> storage(1 << 14);
  LockedRecorder recorder(storage);
  Config config;
  // The scene has no tool: the out-of-view alert (up, down, every 1.5 s) would mix with the
  // click's pulse. Not within the test's ~10 s.
  config.guidance.lost_ms = 60'000;
  auto made = Loop::Create(config, camera, recorder, {});
  ASSERT_TRUE(made.ok()) << made.status().message();
  std::unique_ptr<Loop> loop = std::move(made).value();
  FrameMailbox mailbox(kWidth, kHeight);
  loop->set_mailbox(&mailbox);
  WebOptions o;
  o.token = kToken;
  o.log = nullptr;
  o.stream_fps = 10;
  auto started = WebServer::Start(o, mailbox, loop->page_commands());
  ASSERT_TRUE(started.ok()) << started.status().message();
  std::unique_ptr<WebServer> web = std::move(started.value());
  RunningLoop running(*loop);

  // Headless, as root in a container (no sandbox), no GPU; the shots as the docs show them.
  auto launched = testing::CdpBrowser::Launch(
      chromium,
      {"--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run",
       "--disable-dev-shm-usage",
       "--window-size=" + std::to_string(kWindowWidth) + "," + std::to_string(kWindowHeight)});
  ASSERT_TRUE(launched.ok()) << launched.status().message();
  std::unique_ptr<testing::CdpBrowser> owned = std::move(launched).value();
  testing::CdpBrowser& browser = *owned;
  const std::string base = "http://127.0.0.1:" + std::to_string(web->port()) + "/";
  auto opened = OpenSetupPage(browser, base + "?token=" + kToken);
  ASSERT_TRUE(opened.ok()) << opened.status().message() << "\n" << browser.log();
  const std::string page = *opened;
  // The shots once the view shows a frame and the script has fetched the state.
  const Status shown =
      browser.WaitFor(page,
                      "document.getElementById('view').naturalWidth > 0 && "
                      "document.getElementById('summary').textContent.startsWith('loop')",
                      kPageDeadlineMs);
  ASSERT_TRUE(shown.ok()) << shown.message();
  auto shot1 = browser.Screenshot(page);
  ASSERT_TRUE(shot1.ok()) << shot1.status().message();
  SleepUntilUs(MonotonicUs() + kShotGapUs);
  auto shot2 = browser.Screenshot(page);
  ASSERT_TRUE(shot2.ok()) << shot2.status().message();
  const std::string& png1 = *shot1;
  const std::string& png2 = *shot2;
  int w1 = 0, h1 = 0, w2 = 0, h2 = 0;
  const std::vector<uint8_t> rgb1 = DecodePng(png1, w1, h1), rgb2 = DecodePng(png2, w2, h2);
  ASSERT_FALSE(rgb1.empty()) << "not a PNG";
  ASSERT_FALSE(rgb2.empty());
  ASSERT_EQ(w1, w2);
  ASSERT_GE(h1, kViewY1);
  ASSERT_GE(w1, kViewX1);
  int changed = 0;  // pixels of the view that moved (JPEG noise is a few levels)
  for (int y = kViewY0; y < kViewY1; ++y) {
    for (int x = kViewX0; x < kViewX1; ++x) {
      const size_t i =
          3 * (static_cast<size_t>(y) * static_cast<size_t>(w1) + static_cast<size_t>(x));
      int most = 0;
      for (size_t c = 0; c < 3; ++c) most = std::max(most, std::abs(rgb1[i + c] - rgb2[i + c]));
      changed += most > 40;
    }
  }
  EXPECT_GT(changed, 500) << "the live view did not change between the two shots";
  if (const char* keep = std::getenv("FS_SCREENSHOT_DIR"); keep != nullptr && *keep != '\0') {
    std::ofstream(std::filesystem::path(keep) / "setup_page_1.png", std::ios::binary) << png1;
    std::ofstream(std::filesystem::path(keep) / "setup_page_2.png", std::ios::binary) << png2;
  }
  // The DOM after the script ran: the tactor buttons, the state-pattern buttons it made, and
  // the summary it filled from /state.json.
  auto dom = browser.Evaluate(page, "document.documentElement.outerHTML");
  ASSERT_TRUE(dom.ok() && dom->is_string()) << dom.status().message();
  const std::string html = dom->get<std::string>();
  EXPECT_NE(html.find("data-tactor=\"up\""), std::string::npos) << html;
  EXPECT_NE(html.find("data-state=\"camera_lost\""), std::string::npos) << "the script ran";
  EXPECT_NE(html.find("loop running"), std::string::npos) << "the state was fetched";
  EXPECT_NE(html.find("id=\"view\""), std::string::npos);

  // The ready pattern (up, up) has played by now; the click's pulse is counted past it.
  const std::vector<drivers::Edge> before = EdgesOnce(
      recorder, [](const auto& e) { return UpOns(e) >= 2 && AllOff(e); }, kPulseDeadlineUs);
  ASSERT_GE(UpOns(before), 2) << "the ready pattern did not play";
  ASSERT_TRUE(AllOff(before));
  const Status clicked = ClickUp(browser, page);
  ASSERT_TRUE(clicked.ok()) << clicked.message();
  const std::vector<drivers::Edge> after = EdgesOnce(
      recorder, [&](const auto& e) { return UpOns(e) > UpOns(before) && AllOff(e); },
      kPulseDeadlineUs);
  ASSERT_EQ(UpOns(after), UpOns(before) + 1)
      << "a click on Up did not play one pulse on the up line; the page's message: \""
      << MessageShown(browser, page) << "\"";
  // Its edges: the up line on, then off, and nothing else.
  ASSERT_EQ(after.size(), before.size() + 2);
  const drivers::Edge& on = after[before.size()];
  const drivers::Edge& off = after[before.size() + 1];
  EXPECT_TRUE(on.line == kUp && on.on && off.line == kUp && !off.on);
  // The tactor thread stamps an edge when it wakes for it (stamp_due_time false): the on edge
  // starts the pulse, so the pulse is never shorter than asked and longer by the off edge's
  // wake-up only.
  const int64_t pulse_us = int64_t{config.guidance.pulse_ms} * 1000;
  EXPECT_GE(off.t_us - on.t_us, pulse_us) << "on at " << on.t_us << " us, off at " << off.t_us;
  EXPECT_LE(off.t_us - on.t_us, pulse_us + kWakeSlackUs)
      << "on at " << on.t_us << " us, off at " << off.t_us;
  const Status done = browser.WaitFor(
      page, "document.getElementById('msg').textContent === 'done: pulse up'", kPageDeadlineMs);
  EXPECT_TRUE(done.ok()) << done.message();

  // Without the token: the page shows the server's refusal and nothing plays.
  auto bare = OpenSetupPage(browser, base);
  ASSERT_TRUE(bare.ok()) << bare.status().message();
  const Status refused_click = ClickUp(browser, *bare);
  ASSERT_TRUE(refused_click.ok()) << refused_click.message();
  const Status shows_refusal =
      browser.WaitFor(*bare,
                      "document.getElementById('msg').textContent.startsWith("
                      "'403: an action needs the token')",
                      kPageDeadlineMs);
  EXPECT_TRUE(shows_refusal.ok()) << shows_refusal.message();
  const std::vector<drivers::Edge> refused = EdgesOnce(
      recorder, [&](const auto& e) { return e.size() > after.size(); }, kPulseDeadlineUs);
  EXPECT_EQ(refused.size(), after.size()) << "an edge after a refused click";

  owned.reset();  // the browser's streams end before the server stops
  const Status run = running.Stop();
  web->Stop();
  ASSERT_TRUE(run.ok()) << run.message();
  EXPECT_TRUE(AllOff(recorder.Edges()));
}

}  // namespace
}  // namespace fs::firmware
