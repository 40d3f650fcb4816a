// GpioButton through the real libgpiod, 1.6 or 2.x (whichever this build has), at the kernel
// boundary: the fake GPIO character device (tests/support/fake_gpio_uapi.h) takes the v1 event
// request or the v2 request with edge flags, records its flags, bias and debounce, and queues
// the edges a test pulls on the pin, stamped with the test's times; ppoll/poll and read() of the
// request fd go to it. Then the edges through ButtonGestures, as the loop will do.
//
// The same tests run on both backends; kV2 says which this build has where the two truly
// differ (v1 flags are GPIOHANDLE_REQUEST_* plus GPIOEVENT_REQUEST_*, v2 GPIO_V2_LINE_FLAG_*; only
// v2 has a kernel debounce).
#include <gtest/gtest.h>
#include <linux/gpio.h>
#include <poll.h>
#include <unistd.h>

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/button.h"
#include "support/fake_gpio_uapi.h"
#include "support/heap_guard.h"

#ifndef FS_GPIOD_V2
#error "drivers/CMakeLists.txt defines FS_GPIOD_V2 (0: libgpiod 1.x, 1: libgpiod 2.x)"
#endif

namespace fs::drivers {

// For gtest's messages (found by ADL, so outside the anonymous namespace).
void PrintTo(const ButtonEdge& e, std::ostream* os) {
  *os << "{" << (e.pressed ? "pressed" : "released") << " at " << e.t_us << "us}";
}
void PrintTo(const ButtonGesture& g, std::ostream* os) {
  *os << "{" << GestureName(g.kind) << " at " << g.t_us << "us}";
}

namespace {

namespace fake = fs::testing::fake_gpio;
using fake::K;
using Wait = GpioButton::Wait;

constexpr bool kV2 = FS_GPIOD_V2 != 0;
constexpr int kUapi = kV2 ? 2 : 1;
constexpr unsigned kPin = 26;
constexpr int64_t kMs = 1000;  // us

// What the kernel must see for an input with both edges, in this build's uAPI's vocabulary:
// v1 handleflags (the edges are the request's eventflags), v2 the line's flags.
constexpr uint64_t kInputBothEdges =
    kV2 ? uint64_t{GPIO_V2_LINE_FLAG_INPUT | GPIO_V2_LINE_FLAG_EDGE_RISING |
                   GPIO_V2_LINE_FLAG_EDGE_FALLING}
        : uint64_t{GPIOHANDLE_REQUEST_INPUT};
constexpr uint64_t kActiveLow =
    kV2 ? uint64_t{GPIO_V2_LINE_FLAG_ACTIVE_LOW} : uint64_t{GPIOHANDLE_REQUEST_ACTIVE_LOW};
constexpr uint64_t kPullUp =
    kV2 ? uint64_t{GPIO_V2_LINE_FLAG_BIAS_PULL_UP} : uint64_t{GPIOHANDLE_REQUEST_BIAS_PULL_UP};
constexpr uint64_t kPullDown =
    kV2 ? uint64_t{GPIO_V2_LINE_FLAG_BIAS_PULL_DOWN} : uint64_t{GPIOHANDLE_REQUEST_BIAS_PULL_DOWN};
constexpr uint64_t kBiasDisabled =
    kV2 ? uint64_t{GPIO_V2_LINE_FLAG_BIAS_DISABLED} : uint64_t{GPIOHANDLE_REQUEST_BIAS_DISABLE};

// The usual wiring: a switch from GPIO26 to GND, the pull-up, pressed = low.
ButtonConfig ToGround() {
  ButtonConfig config;
  config.chip = "gpiochip0";
  config.line = kPin;
  return config;
}

std::unique_ptr<GpioButton> OpenOrDie(const ButtonConfig& config) {
  Result<std::unique_ptr<GpioButton>> button = GpioButton::Open(config);
  EXPECT_TRUE(button.ok()) << button.status().message();
  return button.ok() ? std::move(button.value()) : nullptr;
}

Status OpenError(const ButtonConfig& config) {
  Result<std::unique_ptr<GpioButton>> button = GpioButton::Open(config);
  EXPECT_FALSE(button.ok()) << "opened";
  return button.ok() ? Status::Ok() : button.status();
}

const fake::Line& Line(unsigned offset) { return K().chips[0].lines[offset]; }

// The pin pulled low (pressed, to GND) or let go (the pull-up takes it high).
void PinLow(int64_t t_us) { K().PullInput(0, kPin, 0, t_us); }
void PinHigh(int64_t t_us) { K().PullInput(0, kPin, 1, t_us); }

// Every edge the driver hands out until it has none (it waits 0 ms: the fake's time stands).
std::vector<ButtonEdge> Drain(GpioButton& button) {
  std::vector<ButtonEdge> edges;
  ButtonEdge edge;
  while (button.WaitEvent(0, edge) == Wait::kEdge) edges.push_back(edge);
  return edges;
}

class GpioButtonTest : public ::testing::Test {
 protected:
  void SetUp() override { K().Reset(); }
  void TearDown() override {
    EXPECT_TRUE(K().files.empty()) << K().files.size() << " fake fds left open";
  }
};

TEST_F(GpioButtonTest, RequestsTheLineAsAnInputWithBothEdgesPullUpAndActiveLow) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  ASSERT_EQ(K().requests.size(), 1u);
  const fake::Request& r = K().requests[0];
  EXPECT_EQ(r.uapi, kUapi);
  EXPECT_EQ(r.offsets, std::vector<unsigned>{kPin});
  EXPECT_EQ(r.line_flags, std::vector<uint64_t>{kInputBothEdges | kPullUp | kActiveLow});
  EXPECT_TRUE(r.edge_events);
  if (!kV2) {
    EXPECT_EQ(r.event_flags, GPIOEVENT_REQUEST_BOTH_EDGES);
  }
  EXPECT_EQ(r.consumer, "fingersight-button");
  EXPECT_EQ(Line(kPin).consumer, "fingersight-button");
  EXPECT_FALSE(Line(kPin).output);
  EXPECT_EQ(Line(kPin).level, 1) << "the pull-up holds the open switch's pin high";
  EXPECT_EQ(button->chip_name(), "gpiochip0");
}

TEST_F(GpioButtonTest, V2AsksTheKernelToDebounceAndForTheMonotonicClockV1CannotDebounce) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  const fake::Request& r = K().requests[0];
  if (kV2) {
    EXPECT_EQ(r.debounce_us, std::vector<uint32_t>{20'000});
    EXPECT_TRUE(button->kernel_debounce());
    constexpr uint64_t kOtherClocks =
        GPIO_V2_LINE_FLAG_EVENT_CLOCK_REALTIME | GPIO_V2_LINE_FLAG_EVENT_CLOCK_HTE;
    EXPECT_EQ(r.line_flags[0] & kOtherClocks, 0u) << "monotonic is the flagless clock";
  } else {
    EXPECT_EQ(r.debounce_us, std::vector<uint32_t>{0});
    EXPECT_FALSE(button->kernel_debounce());
  }
}

TEST_F(GpioButtonTest, DebounceZeroAsksTheKernelForNone) {
  ButtonConfig config = ToGround();
  config.debounce_ms = 0;
  auto button = OpenOrDie(config);
  ASSERT_NE(button, nullptr);
  EXPECT_EQ(K().requests[0].debounce_us, std::vector<uint32_t>{0});
  EXPECT_FALSE(button->kernel_debounce());
}

TEST_F(GpioButtonTest, EachBiasReachesTheKernelAndActiveHighDropsTheActiveLowFlag) {
  const std::vector<std::pair<ButtonConfig::Bias, uint64_t>> cases = {
      {ButtonConfig::kPullDown, kPullDown},
      {ButtonConfig::kDisabled, kBiasDisabled},
      {ButtonConfig::kAsIs, 0}};
  for (const auto& [bias, flag] : cases) {
    K().Reset();
    ButtonConfig config = ToGround();
    config.bias = bias;
    config.active_low = false;
    auto button = OpenOrDie(config);
    ASSERT_NE(button, nullptr);
    ASSERT_EQ(K().requests.size(), 1u);
    EXPECT_EQ(K().requests[0].line_flags, std::vector<uint64_t>{kInputBothEdges | flag})
        << ButtonBiasName(bias);
  }
}

TEST_F(GpioButtonTest, APressAndItsReleaseArriveAsPressedThenReleasedWithTheKernelTimestamps) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  ButtonEdge edge;
  EXPECT_EQ(button->WaitEvent(0, edge), Wait::kTimeout) << "nothing pressed yet";
  PinLow(1'000 * kMs);
  PinHigh(1'090 * kMs);
  EXPECT_EQ(Drain(*button), (std::vector<ButtonEdge>{{true, 1'000 * kMs}, {false, 1'090 * kMs}}));
  EXPECT_GE(K().polls, 1) << "waited through ppoll on the request fd";
}

TEST_F(GpioButtonTest, AnActiveHighButtonIsPressedWhenThePinGoesHigh) {
  ButtonConfig config = ToGround();
  config.bias = ButtonConfig::kPullDown;
  config.active_low = false;
  auto button = OpenOrDie(config);
  ASSERT_NE(button, nullptr);
  EXPECT_EQ(Line(kPin).level, 0);
  PinHigh(5 * kMs);
  PinLow(80 * kMs);
  EXPECT_EQ(Drain(*button), (std::vector<ButtonEdge>{{true, 5 * kMs}, {false, 80 * kMs}}));
}

TEST_F(GpioButtonTest, TheFdIsReadableExactlyWhenAnEdgeIsQueued) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  pollfd pfd{button->fd(), POLLIN, 0};
  EXPECT_EQ(poll(&pfd, 1, 0), 0);
  PinLow(10 * kMs);
  pfd.revents = 0;
  ASSERT_EQ(poll(&pfd, 1, 0), 1);
  EXPECT_NE(pfd.revents & POLLIN, 0);
  ButtonEdge edge;
  ASSERT_EQ(button->WaitEvent(0, edge), Wait::kEdge);
  pfd.revents = 0;
  EXPECT_EQ(poll(&pfd, 1, 0), 0) << "read: nothing left";
}

TEST_F(GpioButtonTest, TheFdPollsAlongsideTheLoopsOtherFds) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  ASSERT_EQ(write(pipe_fds[1], "x", 1), 1);
  pollfd fds[2] = {{pipe_fds[0], POLLIN, 0}, {button->fd(), POLLIN, 0}};
  EXPECT_EQ(poll(fds, 2, 0), 1) << "only the pipe";
  EXPECT_NE(fds[0].revents & POLLIN, 0);
  EXPECT_EQ(fds[1].revents, 0);
  EXPECT_EQ(fds[1].fd, button->fd()) << "the fd the fake masked for the real call is back";
  PinLow(10 * kMs);
  EXPECT_EQ(poll(fds, 2, 1000), 2) << "both, at once";
  EXPECT_NE(fds[1].revents & POLLIN, 0);
  close(pipe_fds[0]);
  close(pipe_fds[1]);
}

TEST_F(GpioButtonTest, AFailedReadIsAnErrorAndCounted) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  PinLow(10 * kMs);
  K().fail_event_reads = true;
  ButtonEdge edge;
  EXPECT_EQ(button->WaitEvent(0, edge), Wait::kError);
  EXPECT_EQ(button->errors(), 1);
  K().fail_event_reads = false;
  EXPECT_EQ(button->WaitEvent(0, edge), Wait::kEdge) << "the edge was still queued";
  EXPECT_EQ(edge, (ButtonEdge{true, 10 * kMs}));
}

TEST_F(GpioButtonTest, OpensTheChipByLabelAsTheTactorsDo) {
  ButtonConfig config = ToGround();
  config.chip = "pinctrl-bcm2711";
  auto button = OpenOrDie(config);
  ASSERT_NE(button, nullptr);
  EXPECT_EQ(button->chip_name(), "gpiochip0");
}

TEST_F(GpioButtonTest, ABurstOfEdgesIsOneReadHandedOutOneAtATime) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  for (int i = 0; i < 6; ++i) K().PullInput(0, kPin, i % 2, 100 * kMs + i * kMs);
  const std::vector<ButtonEdge> edges = Drain(*button);
  ASSERT_EQ(edges.size(), 6u);
  for (size_t i = 0; i < edges.size(); ++i) {
    EXPECT_EQ(edges[i].pressed, i % 2 == 0);
    EXPECT_EQ(edges[i].t_us, 100 * kMs + static_cast<int64_t>(i) * kMs);
  }
  EXPECT_EQ(K().event_reads, 1) << "one read() took the burst";
  EXPECT_EQ(K().PendingEvents(0), 0u);
}

TEST_F(GpioButtonTest, WaitingForAndReadingEdgesAllocatesNothing) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  ButtonEdge edge;
  (void)button->WaitEvent(0, edge);  // anything lazy happens before the guard
  for (int i = 0; i < 40; ++i) K().PullInput(0, kPin, i % 2, i * 30 * kMs);
  ButtonGestures gestures{ToGround()};
  int edges = 0, decided = 0;
  fs::testing::ArmHeapGuard();
  while (button->WaitEvent(0, edge) == Wait::kEdge) {
    ++edges;
    decided += gestures.Feed(edge).count;
  }
  decided += gestures.Poll(10'000 * kMs).count;
  const int64_t allocations = fs::testing::DisarmHeapGuard();
  EXPECT_EQ(edges, 40);
  EXPECT_GT(decided, 0);
  EXPECT_EQ(allocations, 0);
}

// Several edges within 5 ms on the press and on the release, as a cheap tactile switch gives:
// the driver hands out every one, the decoder makes one short press of them.
TEST_F(GpioButtonTest, ABouncyPressThroughTheKernelIsOneShortPress) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  const int64_t t0 = 2'000 * kMs;
  PinLow(t0);
  PinHigh(t0 + 1 * kMs);
  PinLow(t0 + 2 * kMs);
  PinHigh(t0 + 3'500);
  PinLow(t0 + 4'800);  // settled pressed
  const int64_t up = t0 + 120 * kMs;
  PinHigh(up);
  PinLow(up + 1 * kMs);
  PinHigh(up + 4 * kMs);  // settled released
  const std::vector<ButtonEdge> edges = Drain(*button);
  ASSERT_EQ(edges.size(), 8u) << "the fake, like a v1 kernel, debounces nothing";
  ButtonGestures gestures{ToGround()};
  std::vector<ButtonGesture> seen;
  for (const ButtonEdge& edge : edges) {
    for (const ButtonGesture& g : gestures.Feed(edge)) seen.push_back(g);
  }
  for (const ButtonGesture& g : gestures.Poll(up + 5'000 * kMs)) seen.push_back(g);
  EXPECT_EQ(seen, (std::vector<ButtonGesture>{{Gesture::kShort, up + 350 * kMs}}));
  EXPECT_EQ(gestures.bounces(), 6);
}

TEST_F(GpioButtonTest, AHeldPressThroughTheKernelIsALongPressAtLongMsWhileHeld) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  ButtonGestures gestures{ToGround()};
  PinLow(500 * kMs);
  ButtonEdge edge;
  ASSERT_EQ(button->WaitEvent(0, edge), Wait::kEdge);
  EXPECT_TRUE(gestures.Feed(edge).empty());
  EXPECT_EQ(gestures.NextDeadlineUs(), 1'200 * kMs);
  const ButtonGestures::Out out = gestures.Poll(gestures.NextDeadlineUs());
  ASSERT_EQ(out.count, 1);
  EXPECT_EQ(out.items[0], (ButtonGesture{Gesture::kLong, 1'200 * kMs}));
  EXPECT_EQ(Line(kPin).level, 0) << "still held";
}

TEST_F(GpioButtonTest, TheDestructorReleasesTheLine) {
  auto button = OpenOrDie(ToGround());
  ASSERT_NE(button, nullptr);
  button.reset();
  EXPECT_TRUE(K().requests[0].released);
  EXPECT_FALSE(Line(kPin).requested);
  auto again = OpenOrDie(ToGround());  // free for the next run
  EXPECT_NE(again, nullptr);
}

TEST_F(GpioButtonTest, AutoFindsThePiHeaderChipByItsLabel) {
  K().chips[0].label = "brcmvirt-gpio";
  K().chips.push_back({"pinctrl-rp1", std::vector<fake::Line>(54), false});
  ButtonConfig config = ToGround();
  config.chip = "auto";
  auto button = OpenOrDie(config);
  ASSERT_NE(button, nullptr);
  EXPECT_EQ(button->chip_name(), "gpiochip1");
  ASSERT_EQ(K().requests.size(), 1u);
  EXPECT_EQ(K().requests[0].chip, 1u);
}

// ---- errors: one line naming the thing, the key and the fix ----

TEST_F(GpioButtonTest, AMissingChipNamesItAndTheKey) {
  ButtonConfig config = ToGround();
  config.chip = "gpiochip7";
  const Status status = OpenError(config);
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_EQ(status.message(),
            "gpio chip 'gpiochip7' not found (check button.chip; `gpiodetect` lists the chips)");
}

TEST_F(GpioButtonTest, ABusyLineNamesTheLineAndItsHolder) {
  K().chips[0].lines[kPin].held_elsewhere = true;
  K().chips[0].lines[kPin].other_consumer = "gpio-keys";
  const Status status = OpenError(ToGround());
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  EXPECT_EQ(status.message(),
            "gpio line 26 (button) on gpiochip0 is busy: held by 'gpio-keys' (stop that program "
            "or pick another pin for button.line)");
}

TEST_F(GpioButtonTest, ALineTheKernelUsesWithoutAConsumerIsReportedAsMuxed) {
  K().chips[0].lines[kPin].held_elsewhere = true;
  const Status status = OpenError(ToGround());
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  EXPECT_NE(status.message().find("in use by the kernel, e.g. muxed to I2C, SPI or UART"),
            std::string::npos)
      << status.message();
}

TEST_F(GpioButtonTest, ALineTheTactorsHoldIsBusyNamingFingersight) {
  ButtonConfig config = ToGround();
  config.line = 17;
  K().chips[0].lines[17].held_elsewhere = true;
  K().chips[0].lines[17].other_consumer = "fingersight";
  const Status status = OpenError(config);
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  EXPECT_NE(status.message().find("gpio line 17 (button) on gpiochip0 is busy: held by "
                                  "'fingersight'"),
            std::string::npos)
      << status.message();
}

TEST_F(GpioButtonTest, AnOffsetBeyondTheChipNamesTheLineCount) {
  ButtonConfig config = ToGround();
  config.line = 58;
  const Status status = OpenError(config);
  EXPECT_EQ(status.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(status.message(),
            "gpio line 58 (button) on gpiochip0 is out of range: gpiochip0 has 58 lines, offsets "
            "0-57 (check button.line and button.chip)");
}

TEST_F(GpioButtonTest, PermissionDeniedNamesTheDeviceAndTheUdevRule) {
  K().chips[0].deny_open = true;
  const Status status = OpenError(ToGround());
  EXPECT_EQ(status.code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(status.message(),
            "cannot open /dev/gpiochip0: permission denied (add the user to group gpio and "
            "install board/rpi4/99-fingersight.rules)");
}

TEST_F(GpioButtonTest, NoLineAndABadConfigFailBeforeTheKernelIsAsked) {
  Status status = OpenError(ButtonConfig{});  // line = -1
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message().rfind("button.line = -1: no button to open", 0), 0u)
      << status.message();
  ButtonConfig config = ToGround();
  config.debounce_ms = 500;
  status = OpenError(config);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message().rfind("button.debounce_ms = 500", 0), 0u) << status.message();
  EXPECT_EQ(K().chip_opens, 0);
}

}  // namespace
}  // namespace fs::drivers
