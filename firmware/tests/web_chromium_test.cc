// The setup page as a fitter's browser meets it: Debian's headless Chromium loads the page from
// the real loop and server (a moving scene, the recording tactor backend), twice, and the two
// screenshots differ (the live view moved); --dump-dom shows the page's buttons, the ones its
// script made included, and the state its script fetched. A click needs scripting, which would
// mean the DevTools protocol; instead the test sends the request the page's script sends for
// "Up" (tested as JavaScript would send it) and finds the pulse in the edge log.
//
// Skipped, with the reason, where chromium is not installed (`tools/dev test` installs it; a
// build run by hand may not have it). FS_SCREENSHOT_DIR, when set, keeps the two screenshots there (docs/setup_page_*.png).
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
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

constexpr char kToken[] = "00112233445566778899aabbccddeeff";
constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kUp = 0;  // fs::Tactor::kUp
constexpr int kPatch = 60;
// The patch's move per frame: slow enough never to wrap within the test (~10 s, 300 frames),
// so the two shots (3 to 4 s apart) never catch it in the same place.
constexpr int kStepPx = 1;
// Where the view is in a shot of the page in a 480 px wide window: the first thing under the
// heading, 464 x 348 at (8, 81). Compared inside a margin, so the summary text below it (which
// changes too: the frame count) cannot make two shots differ.
constexpr int kViewX0 = 16, kViewX1 = 464, kViewY0 = 90, kViewY1 = 420;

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

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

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

// Headless, as root in a container (no sandbox), no GPU; --timeout stops the endless MJPEG
// load after 4 s so the page counts as loaded and the shot is taken.
int RunChromium(const std::string& chromium, const std::string& what, const std::string& url,
                const std::filesystem::path& out) {
  const std::string command = "timeout 90 " + chromium +
                              " --headless --no-sandbox --disable-gpu --hide-scrollbars "
                              "--no-first-run --disable-dev-shm-usage --window-size=480,1750 "
                              "--timeout=4000 " +
                              what + " '" + url + "' > '" + out.string() + ".out' 2>&1";
  return std::system(command.c_str());
}

TEST(WebChromium, ThePageLoadsItsViewUpdatesAndItsButtonsAreThere) {
  const std::string chromium = Chromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium): the headless "
                    "browser test of the setup page is skipped";
  }
  MovingCamera camera;
  std::vector<drivers::Edge> storage(1 << 14);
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
  o.stream_fps = 10;
  auto started = WebServer::Start(o, mailbox, loop->page_commands());
  ASSERT_TRUE(started.ok()) << started.status().message();
  std::unique_ptr<WebServer> web = std::move(started.value());
  std::atomic<bool> stop{false};
  Status run;
  std::thread loop_thread([&] { run = loop->Run({}, stop, nullptr); });

  const auto dir =
      std::filesystem::temp_directory_path() / ("fs_web_chromium_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string url = "http://127.0.0.1:" + std::to_string(web->port()) + "/?token=" + kToken;
  const auto shot1 = dir / "setup_page_1.png", shot2 = dir / "setup_page_2.png";
  const auto dom = dir / "dom.html";
  EXPECT_EQ(RunChromium(chromium, "--screenshot=" + shot1.string(), url, shot1), 0)
      << ReadFile(shot1.string() + ".out");
  EXPECT_EQ(RunChromium(chromium, "--screenshot=" + shot2.string(), url, shot2), 0)
      << ReadFile(shot2.string() + ".out");
  EXPECT_EQ(RunChromium(chromium, "--dump-dom", url, dom), 0);
  // The request the page's "Up" button sends (web_page.cc: fetch("/action", POST, the token
  // header)).
  const testing::HttpReply up =
      testing::Post(web->port(), "/action", "action=pulse&tactor=up",
                    std::string("X-FingerSight-Token: ") + kToken + "\r\n");
  EXPECT_EQ(up.status, 200) << up.body;
  SleepUntilUs(MonotonicUs() + 300'000);  // the pulse plays out
  stop.store(true);
  loop_thread.join();
  web->Stop();
  ASSERT_TRUE(run.ok()) << run.message();

  const std::string png1 = ReadFile(shot1), png2 = ReadFile(shot2);
  ASSERT_GT(png1.size(), 1000u) << "no screenshot: " << ReadFile(shot1.string() + ".out");
  ASSERT_GT(png2.size(), 1000u);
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
  EXPECT_GT(changed, 500) << "the live view did not change between the two loads";
  // The DOM after the script ran: the tactor buttons, the state-pattern buttons it made, and
  // the summary it filled from /state.json.
  const std::string html = ReadFile(dom.string() + ".out");
  EXPECT_NE(html.find("data-tactor=\"up\""), std::string::npos) << html;
  EXPECT_NE(html.find("data-state=\"camera_lost\""), std::string::npos) << "the script ran";
  EXPECT_NE(html.find("loop running"), std::string::npos) << "the state was fetched";
  EXPECT_NE(html.find("id=\"view\""), std::string::npos);
  // The pulse: the up line on, then off.
  int ups = 0;
  for (const drivers::Edge& e : recorder.edges()) ups += e.line == kUp && e.on;
  EXPECT_GE(ups, 3) << "ready (up, up) and the page's pulse";
  bool all_off = true;
  std::array<bool, 4> on{};
  for (const drivers::Edge& e : recorder.edges()) {
    if (e.line < 4) on[static_cast<size_t>(e.line)] = e.on;
  }
  for (bool b : on) all_off &= !b;
  EXPECT_TRUE(all_off);
  if (const char* keep = std::getenv("FS_SCREENSHOT_DIR"); keep != nullptr && *keep != '\0') {
    std::filesystem::copy_file(shot1, std::filesystem::path(keep) / "setup_page_1.png",
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::copy_file(shot2, std::filesystem::path(keep) / "setup_page_2.png",
                               std::filesystem::copy_options::overwrite_existing);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fs::firmware
