// GpiodTactors through the real libgpiod library, 1.6 or 2.x (whichever this build has), tested at
// the kernel boundary: the fake GPIO character device of tests/support/fake_gpio_uapi.h speaks
// both halves of the uAPI and records every request and every value write and each change of a
// line's level, stamped with a fake clock; it can refuse an open (EACCES), a request (EBUSY, with
// the holder in the line info) and a write (EIO). The firmware's Scheduler drives it as the
// tactor thread does. heap_guard.cc interposes malloc as well, to show Set() never allocates.
//
// The same tests run on both backends and assert the same behaviour at the kernel. Where the two
// truly differ (v1 takes flags per request, so mixed polarities are two requests; v2 per line,
// so always one), kV2 says which this build has and the test asserts what that backend must do.
#include "fs/drivers/gpiod_tactors.h"

#include <gtest/gtest.h>
#include <linux/gpio.h>
#include <unistd.h>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "fs/base/ring.h"
#include "fs/base/status.h"
#include "fs/drivers/gpio_lines.h"
#include "fs/firmware/scheduler.h"
#include "support/fake_gpio_uapi.h"
#include "support/heap_guard.h"

#ifndef FS_GPIOD_V2
#error "drivers/CMakeLists.txt defines FS_GPIOD_V2 (0: libgpiod 1.x, 1: libgpiod 2.x)"
#endif

namespace fs::drivers {
namespace {

namespace fake = fs::testing::fake_gpio;
using Tactors = GpiodTactors;
using fake::K;
using fake::LevelChange;

constexpr int kUp = LineOf(Tactor::kUp), kRight = LineOf(Tactor::kRight),
              kDown = LineOf(Tactor::kDown), kLeft = LineOf(Tactor::kLeft);
constexpr unsigned kUpPin = 17, kRightPin = 27, kDownPin = 22, kLeftPin = 23;
constexpr uint32_t kPulseUs = 90'000;
constexpr uint32_t kGapUs = 50'000;
constexpr int64_t kMaxOnUs = 250'000;

// Which backend this build has, and what the kernel sees of it: the uAPI half, its request flags,
// and how many requests a board with mixed polarities takes (v1 flags are per request, v2 per
// line).
constexpr bool kV2 = FS_GPIOD_V2 != 0;
constexpr int kUapi = kV2 ? 2 : 1;
constexpr uint64_t kOutput = kV2 ? uint64_t{GPIO_V2_LINE_FLAG_OUTPUT} : GPIOHANDLE_REQUEST_OUTPUT;
constexpr uint64_t kActiveLow =
    kV2 ? uint64_t{GPIO_V2_LINE_FLAG_ACTIVE_LOW} : GPIOHANDLE_REQUEST_ACTIVE_LOW;
constexpr size_t kMixedRequests = kV2 ? 1 : 2;
constexpr uint64_t kAllFour = 0xF;  // a write's mask: every line of a four-line request

GpioLinesConfig ActiveHigh() {
  GpioLinesConfig config;
  config.chip = "gpiochip0";
  config.offsets = {kUpPin, kRightPin, kDownPin, kLeftPin};
  return config;
}

GpioLinesConfig DownActiveLow() {
  GpioLinesConfig config = ActiveHigh();
  config.active_low = {false, false, true, false};
  return config;
}

GpioLinesConfig AllActiveLow() {
  GpioLinesConfig config = ActiveHigh();
  config.active_low = {true, true, true, true};
  return config;
}

const fake::Line& Line(unsigned offset, unsigned chip = 0) { return K().chips[chip].lines[offset]; }
int Level(unsigned offset) { return Line(offset).level; }
std::vector<int> Levels() {
  return {Level(kUpPin), Level(kRightPin), Level(kDownPin), Level(kLeftPin)};
}

std::unique_ptr<Tactors> OpenOrDie(const GpioLinesConfig& config) {
  Result<std::unique_ptr<Tactors>> tactors = Tactors::Open(config);
  EXPECT_TRUE(tactors.ok()) << tactors.status().message();
  return tactors.ok() ? std::move(tactors.value()) : nullptr;
}

// The error Open gives (ok, and a failure, when it opened).
Status OpenError(const GpioLinesConfig& config) {
  Result<std::unique_ptr<Tactors>> tactors = Tactors::Open(config);
  EXPECT_FALSE(tactors.ok()) << "opened";
  return tactors.ok() ? Status::Ok() : tactors.status();
}

// What the tactor thread does: wake at every deadline up to `until`, on the fake clock the
// kernel stamps its level changes with.
void RunTo(firmware::Scheduler& scheduler, int64_t now, int64_t until) {
  for (int64_t t = now; t <= until;) {
    K().now_us = t;
    const int64_t next = scheduler.Advance(t, /*stamp_due_time=*/true);
    if (next == firmware::Scheduler::kIdle || next > until) break;
    t = next;
  }
  K().now_us = until;
  (void)scheduler.Advance(until, true);
}

class GpiodTactorsTest : public ::testing::Test {
 protected:
  void SetUp() override { K().Reset(); }
  void TearDown() override {
    // Every path out, including every error, closed what it opened.
    EXPECT_TRUE(K().files.empty()) << K().files.size() << " fake fds left open";
  }
};

TEST_F(GpiodTactorsTest, RequestsTheFourLinesAsOutputsInOneRequestStartingInactive) {
  auto tactors = OpenOrDie(ActiveHigh());
  ASSERT_NE(tactors, nullptr);
  ASSERT_EQ(K().requests.size(), 1u);
  const fake::Request& r = K().requests[0];
  EXPECT_EQ(r.uapi, kUapi);
  EXPECT_EQ(r.offsets, (std::vector<unsigned>{kUpPin, kRightPin, kDownPin, kLeftPin}));
  EXPECT_EQ(r.line_flags, std::vector<uint64_t>(4, kOutput));
  EXPECT_EQ(r.default_values, (std::vector<int>{0, 0, 0, 0}));
  EXPECT_EQ(r.consumer, "fingersight");
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 0, 0}));
  EXPECT_TRUE(K().writes.empty()) << "the request alone sets the initial level";
  EXPECT_EQ(tactors->chip_name(), "gpiochip0");
}

TEST_F(GpiodTactorsTest, ActiveLowLinesAreRequestedWithTheKernelFlagAndStartHigh) {
  auto tactors = OpenOrDie(AllActiveLow());
  ASSERT_EQ(K().requests.size(), 1u);
  EXPECT_EQ(K().requests[0].line_flags, std::vector<uint64_t>(4, kOutput | kActiveLow));
  EXPECT_EQ(K().requests[0].default_values, (std::vector<int>{0, 0, 0, 0}));  // logical: off
  EXPECT_EQ(Levels(), (std::vector<int>{1, 1, 1, 1}));                        // physical: high
  // The pin never went low on the way: the only change per line is to high.
  EXPECT_EQ(K().changes,
            (std::vector<LevelChange>{
                {0, kUpPin, 1}, {0, kRightPin, 1}, {0, kDownPin, 1}, {0, kLeftPin, 1}}));
}

TEST_F(GpiodTactorsTest, MixedPolaritiesAreOneRequestPerPolarityOnV1AndOneRequestOnV2) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_EQ(K().requests.size(), kMixedRequests);
  if (kV2) {
    // v2 flags are per line: all four in ring order, the active-low flag on down's line only.
    EXPECT_EQ(K().requests[0].offsets,
              (std::vector<unsigned>{kUpPin, kRightPin, kDownPin, kLeftPin}));
    EXPECT_EQ(K().requests[0].line_flags,
              (std::vector<uint64_t>{kOutput, kOutput, kOutput | kActiveLow, kOutput}));
    EXPECT_EQ(K().requests[0].default_values, (std::vector<int>{0, 0, 0, 0}));
  } else {
    // v1 flags are per request: one request per polarity.
    EXPECT_EQ(K().requests[0].offsets, (std::vector<unsigned>{kUpPin, kRightPin, kLeftPin}));
    EXPECT_EQ(K().requests[0].line_flags, std::vector<uint64_t>(3, kOutput));
    EXPECT_EQ(K().requests[0].default_values, (std::vector<int>{0, 0, 0}));
    EXPECT_EQ(K().requests[1].offsets, (std::vector<unsigned>{kDownPin}));
    EXPECT_EQ(K().requests[1].line_flags, std::vector<uint64_t>(1, kOutput | kActiveLow));
    EXPECT_EQ(K().requests[1].default_values, (std::vector<int>{0}));
  }
  for (const fake::Request& r : K().requests) EXPECT_EQ(r.consumer, "fingersight");
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  EXPECT_EQ(Line(kDownPin).consumer, "fingersight");
  EXPECT_TRUE(Line(kDownPin).output);
}

TEST_F(GpiodTactorsTest, ClockwiseCueDrivesEachLineOnThenOffInRingOrderAtTheKernel) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_NE(tactors, nullptr);
  K().changes.clear();  // the request's initial levels are the test above
  firmware::Scheduler scheduler(*tactors, kMaxOnUs);
  const firmware::Pattern cw = firmware::Pattern::Sequence(
      {kUp, kRight, kDown, kLeft}, kPulseUs, kGapUs, firmware::CuePriority::kCorrective, 0);
  ASSERT_TRUE(scheduler.Submit(cw, 1'000));
  RunTo(scheduler, 0, 1'000'000);

  // Down is active-low: on is the pin going low.
  EXPECT_EQ(K().changes, (std::vector<LevelChange>{{1'000, kUpPin, 1},
                                                   {91'000, kUpPin, 0},
                                                   {141'000, kRightPin, 1},
                                                   {231'000, kRightPin, 0},
                                                   {281'000, kDownPin, 0},
                                                   {371'000, kDownPin, 1},
                                                   {421'000, kLeftPin, 1},
                                                   {511'000, kLeftPin, 0}}));
  // One write per edge, each covering its whole request, logical values.
  ASSERT_EQ(K().writes.size(), 8u);
  if (kV2) {
    for (const fake::Write& w : K().writes) EXPECT_EQ(w.mask, kAllFour);
    EXPECT_EQ(K().writes[0].Values(), (std::vector<int>{1, 0, 0, 0}));  // ring order
    EXPECT_EQ(K().writes[4].request, 0u);
    EXPECT_EQ(K().writes[4].Values(), (std::vector<int>{0, 0, 1, 0}));  // down on, pin low
    EXPECT_EQ(K().writes[6].Values(), (std::vector<int>{0, 0, 0, 1}));
  } else {
    EXPECT_EQ(K().writes[0].Values(), (std::vector<int>{1, 0, 0}));  // up, right, left
    EXPECT_EQ(K().writes[4].request, 1u);
    EXPECT_EQ(K().writes[4].Values(), (std::vector<int>{1}));  // down on, pin low
    EXPECT_EQ(K().writes[6].Values(), (std::vector<int>{0, 0, 1}));
  }
  EXPECT_EQ(scheduler.counters().write_failures, 0u);
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
}

TEST_F(GpiodTactorsTest, SetRewritesTheOtherLinesOfItsRequestWithTheirCurrentValues) {
  // A v1 write sets every line of the request; writing one line alone would force the rest low.
  auto tactors = OpenOrDie(ActiveHigh());
  ASSERT_TRUE(tactors->Set(kRight, true, 0));
  ASSERT_TRUE(tactors->Set(kLeft, true, 0));
  EXPECT_EQ(K().writes.back().Values(), (std::vector<int>{0, 1, 0, 1}));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 1, 0, 1}));
  ASSERT_TRUE(tactors->Set(kRight, false, 0));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 0, 1}));
}

TEST_F(GpiodTactorsTest, NeverTwoLinesActiveAtOnceAtTheKernelUnderPreemptingCues) {
  auto tactors = OpenOrDie(DownActiveLow());
  firmware::Scheduler scheduler(*tactors, kMaxOnUs);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> line(0, 3), priority(0, 2), gap_us(0, 200'000);
  int64_t t = 0;
  for (int i = 0; i < 300; ++i) {
    const auto p = static_cast<firmware::CuePriority>(priority(rng));
    const firmware::Pattern pattern =
        p == firmware::CuePriority::kGuidance
            ? firmware::Pattern::Sequence({line(rng)}, kPulseUs, kGapUs, p, 1)
            : firmware::Pattern::Sequence({line(rng), line(rng), line(rng)}, kPulseUs, kGapUs, p,
                                          2);
    const int64_t start = t + gap_us(rng);
    RunTo(scheduler, t, start);
    ASSERT_TRUE(scheduler.Submit(pattern, start));
    t = start;
  }
  RunTo(scheduler, t, t + 2'000'000);
  EXPECT_GT(K().changes.size(), 300u);
  EXPECT_EQ(K().max_active, 1) << "two motors were on at once";
  EXPECT_EQ(K().ActiveLines(), 0);
}

TEST_F(GpiodTactorsTest, AllOffLeavesEveryLineInactiveAndIsSafeToCallTwice) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_TRUE(tactors->Set(kDown, true, 0));
  ASSERT_EQ(Level(kDownPin), 0);
  EXPECT_TRUE(tactors->AllOff(0));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  EXPECT_TRUE(tactors->AllOff(0));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  EXPECT_EQ(K().writes.size(), 1u + 2u * kMixedRequests);  // Set, then every request twice
  EXPECT_EQ(K().ActiveLines(), 0);
}

TEST_F(GpiodTactorsTest, DestructorTurnsEveryLineOffThenReleasesTheLinesAndClosesTheChip) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_TRUE(tactors->Set(kUp, true, 0));
  ASSERT_EQ(Level(kUpPin), 1);
  tactors.reset();
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));  // off, and the kernel keeps it so
  for (const fake::Request& r : K().requests) EXPECT_TRUE(r.released);
  for (unsigned pin : {kUpPin, kRightPin, kDownPin, kLeftPin}) {
    EXPECT_FALSE(Line(pin).requested) << "GPIO" << pin;
  }
  EXPECT_TRUE(K().files.empty());
}

TEST_F(GpiodTactorsTest, SafeOffFromAFreshProcessDrivesEveryLineInactiveAndReleasesThem) {
  // What a kill -9 leaves: the lines free again, but up (active-high) and down (active-low)
  // still driven on.
  K().chips[0].lines[kUpPin].output = true;
  K().chips[0].lines[kUpPin].level = 1;
  K().chips[0].lines[kDownPin].output = true;
  K().chips[0].lines[kDownPin].level = 0;
  const Status status = Tactors::SafeOff(DownActiveLow());
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  ASSERT_EQ(K().requests.size(), kMixedRequests);
  for (const fake::Request& r : K().requests) {
    EXPECT_EQ(r.consumer, "fingersight");
    EXPECT_TRUE(r.released);
    EXPECT_EQ(r.default_values, std::vector<int>(r.offsets.size(), 0));
  }
  // The requests themselves switched the motors off: up fell, down rose, nothing else moved.
  EXPECT_EQ(K().changes, (std::vector<LevelChange>{{0, kUpPin, 0}, {0, kDownPin, 1}}));
  for (unsigned pin : {kUpPin, kRightPin, kDownPin, kLeftPin}) {
    EXPECT_FALSE(Line(pin).requested) << "GPIO" << pin;
  }
}

TEST_F(GpiodTactorsTest, SafeOffReportsABusyLineLikeOpen) {
  K().chips[0].lines[kLeftPin].held_elsewhere = true;
  K().chips[0].lines[kLeftPin].other_consumer = "fingersight";
  const Status status = Tactors::SafeOff(ActiveHigh());
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
}

TEST_F(GpiodTactorsTest, SetReturnsFalseWhenTheKernelWriteFails) {
  auto tactors = OpenOrDie(ActiveHigh());
  K().fail_writes = true;
  EXPECT_FALSE(tactors->Set(kUp, true, 0));
  EXPECT_EQ(K().write_attempts, 1);
  EXPECT_EQ(Level(kUpPin), 0);
  EXPECT_FALSE(tactors->Set(7, true, 0)) << "no such line";
  EXPECT_EQ(K().write_attempts, 1);
}

TEST_F(GpiodTactorsTest, AFailedOnIsNotReplayedByTheNextWriteToTheSameRequest) {
  auto tactors = OpenOrDie(ActiveHigh());
  K().fail_writes = true;
  ASSERT_FALSE(tactors->Set(kUp, true, 0));
  K().fail_writes = false;
  ASSERT_TRUE(tactors->Set(kRight, true, 0));
  EXPECT_EQ(K().writes.back().Values(), (std::vector<int>{0, 1, 0, 0}));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 1, 0, 0}));
}

TEST_F(GpiodTactorsTest, SchedulerRetriesTheAllOffAfterAFailedKernelWriteUntilItGoesThrough) {
  auto tactors = OpenOrDie(DownActiveLow());
  firmware::Scheduler scheduler(*tactors, kMaxOnUs);
  ASSERT_TRUE(scheduler.Submit(
      firmware::Pattern::Sequence({kRight}, kPulseUs, kGapUs, firmware::CuePriority::kGuidance, 1),
      0));
  K().fail_writes = true;
  (void)scheduler.Advance(0, true);
  const int requests = static_cast<int>(kMixedRequests);
  EXPECT_EQ(K().write_attempts, 1 + requests);  // the edge, then AllOff tried every request
  EXPECT_EQ(scheduler.counters().write_failures, 2u);
  EXPECT_EQ(scheduler.counters().output_faults, 1u);
  EXPECT_FALSE(scheduler.output_ok());
  K().fail_writes = false;
  (void)scheduler.Advance(1'000, true);  // the next wake tries again, and the kernel takes it
  EXPECT_EQ(K().write_attempts, 1 + requests + requests);
  EXPECT_TRUE(scheduler.output_ok());
  EXPECT_EQ(K().ActiveLines(), 0);
}

TEST_F(GpiodTactorsTest, AllOffTriesEveryRequestEvenWhenAWriteFails) {
  auto tactors = OpenOrDie(DownActiveLow());
  K().fail_writes = true;
  EXPECT_FALSE(tactors->AllOff(0)) << "a failed write must be reported, so the caller retries";
  EXPECT_EQ(K().write_attempts, static_cast<int>(kMixedRequests));
  K().fail_writes = false;  // the destructor's AllOff then succeeds
}

TEST_F(GpiodTactorsTest, SetAndAllOffAllocateNothing) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_TRUE(tactors->Set(kUp, true, 0));  // warm up
  fs::testing::ArmHeapGuard();
  bool ok = true;
  for (int i = 0; i < 1000; ++i) {
    ok = tactors->Set(i % kTactorCount, true, i) && ok;
    ok = tactors->Set(i % kTactorCount, false, i) && ok;
  }
  tactors->AllOff(0);
  const int64_t allocations = fs::testing::DisarmHeapGuard();
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(K().writes.size(), 1u + 2000u + kMixedRequests);
}

// Opens `config` with tactors.chip = `chip` and expects it to land on gpiochip1, in one request.
std::unique_ptr<Tactors> OpenOnChip1(GpioLinesConfig config, const char* chip) {
  K().requests.clear();
  config.chip = chip;
  auto tactors = OpenOrDie(config);
  if (tactors == nullptr) return nullptr;
  EXPECT_EQ(tactors->chip_name(), "gpiochip1");
  EXPECT_EQ(K().requests.size(), 1u);
  if (!K().requests.empty()) {
    EXPECT_EQ(K().requests[0].chip, 1u);
  }
  return tactors;
}

TEST_F(GpiodTactorsTest, OpensTheChipByNamePathLabelOrNumber) {
  K().chips.push_back({"raspberrypi-exp-gpio", std::vector<fake::Line>(8), false});
  GpioLinesConfig config = ActiveHigh();
  config.offsets = {0, 1, 2, 3};
  for (const char* chip : {"gpiochip1", "/dev/gpiochip1", "raspberrypi-exp-gpio", "1"}) {
    SCOPED_TRACE(chip);
    auto tactors = OpenOnChip1(config, chip);
    ASSERT_NE(tactors, nullptr);
    ASSERT_TRUE(tactors->Set(kDown, true, 0));
    EXPECT_EQ(Line(2, 1).level, 1);
  }
  config = ActiveHigh();
  config.chip = "pinctrl-bcm2711";
  auto by_label = OpenOrDie(config);
  ASSERT_NE(by_label, nullptr);
  EXPECT_EQ(by_label->chip_name(), "gpiochip0");
}

TEST_F(GpiodTactorsTest, OpensAChipThroughAUdevSymlinkByPathOrName) {
  K().chips.push_back({"raspberrypi-exp-gpio", std::vector<fake::Line>(8), false});
  K().links["/dev/fingersight-gpio"] = "/dev/gpiochip1";
  GpioLinesConfig config = ActiveHigh();
  config.offsets = {0, 1, 2, 3};
  for (const char* chip : {"/dev/fingersight-gpio", "fingersight-gpio"}) {
    SCOPED_TRACE(chip);
    EXPECT_NE(OpenOnChip1(config, chip), nullptr);
  }
}

// A Pi 5 on a kernel before 6.6.45: the RP1's header chip is gpiochip4, after the SoC's own.
void AddPi5Chips() {
  K().chips.clear();
  for (const char* label : {"gpio-brcmstb@107d508500", "gpio-brcmstb@107d508520",
                            "gpio-brcmstb@107d517c00", "gpio-brcmstb@107d517c20"}) {
    K().chips.push_back({label, std::vector<fake::Line>(32), false});
  }
  K().chips.push_back({"pinctrl-rp1", std::vector<fake::Line>(54), false});
}

GpioLinesConfig Auto() {
  GpioLinesConfig config = ActiveHigh();
  config.chip = std::string(kAutoChip);
  return config;
}

TEST_F(GpiodTactorsTest, AutoFindsThePi5HeaderChipByItsLabel) {
  AddPi5Chips();
  auto tactors = OpenOrDie(Auto());
  ASSERT_NE(tactors, nullptr);
  EXPECT_EQ(tactors->chip_name(), "gpiochip4");
  ASSERT_EQ(K().requests.size(), 1u);
  EXPECT_EQ(K().requests[0].chip, 4u);
  ASSERT_TRUE(tactors->Set(kUp, true, 0));
  EXPECT_EQ(Line(kUpPin, 4).level, 1);
  EXPECT_EQ(K().files.size(), 2u) << "only the chip and its request stay open";
}

TEST_F(GpiodTactorsTest, AutoFindsThePi4AndZero2WHeaderChipsBehindOtherChips) {
  for (const char* label : {"pinctrl-bcm2711", "pinctrl-bcm2835"}) {
    SCOPED_TRACE(label);
    K().Reset();
    K().chips[0].label = "raspberrypi-exp-gpio";  // the Pi 4's firmware expander, 8 lines
    K().chips[0].lines.resize(8);
    K().chips.push_back({label, std::vector<fake::Line>(54), false});
    auto tactors = OpenOrDie(Auto());
    ASSERT_NE(tactors, nullptr);
    EXPECT_EQ(tactors->chip_name(), "gpiochip1");
  }
}

TEST_F(GpiodTactorsTest, AutoWithoutAPiHeaderChipNamesTheLabelsLookedForAndTheFix) {
  const std::string expected =
      "tactors.chip = \"auto\": no Raspberry Pi header chip found (looked for the labels "
      "pinctrl-bcm2711, pinctrl-rp1, pinctrl-bcm2835; run `gpiodetect` and set tactors.chip to "
      "the chip the tactors are wired to)";
  K().chips[0].label = "gpio-mockup-A";
  Status status = OpenError(Auto());
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_EQ(status.message(), expected);
  EXPECT_EQ(status.message(), NoPiHeaderChip().message());
  K().chips.clear();  // no gpio chip at all
  status = OpenError(Auto());
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_EQ(status.message(), expected);
}

TEST_F(GpiodTactorsTest, AutoNamesAChipItMayNotOpenRatherThanSayNotFound) {
  AddPi5Chips();
  K().chips[4].deny_open = true;
  const Status status = OpenError(Auto());
  EXPECT_EQ(status.code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(status.message(),
            "cannot open /dev/gpiochip4: permission denied (add the user to group gpio and install "
            "board/rpi4/99-fingersight.rules)");
}

TEST(GpioLines, PiHeaderChipLabelsAreThePi4Pi5AndZero2W) {
  EXPECT_TRUE(IsPiHeaderChipLabel("pinctrl-bcm2711"));
  EXPECT_TRUE(IsPiHeaderChipLabel("pinctrl-rp1"));
  EXPECT_TRUE(IsPiHeaderChipLabel("pinctrl-bcm2835"));
  EXPECT_FALSE(IsPiHeaderChipLabel("raspberrypi-exp-gpio"));
  EXPECT_FALSE(IsPiHeaderChipLabel("pinctrl-bcm"));
  EXPECT_TRUE(CheckGpioLines(Auto()).ok());
}

TEST_F(GpiodTactorsTest, V2EveryWriteIsOneIoctlThatSetsAllFourLinesFromTheValuesKept) {
  if (!kV2) GTEST_SKIP() << "libgpiod 2.x only (this build has 1.x)";
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_TRUE(tactors->Set(kDown, true, 0));
  ASSERT_TRUE(tactors->Set(kLeft, true, 0));
  ASSERT_TRUE(tactors->Set(kDown, false, 0));
  ASSERT_EQ(K().writes.size(), 3u);
  EXPECT_EQ(K().write_attempts, 3);
  for (const fake::Write& w : K().writes) {
    EXPECT_EQ(w.request, 0u);
    EXPECT_EQ(w.mask, kAllFour);
  }
  EXPECT_EQ(K().writes[1].Values(), (std::vector<int>{0, 0, 1, 1}));
  EXPECT_EQ(K().writes[2].Values(), (std::vector<int>{0, 0, 0, 1}));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 1}));  // down off is high
  EXPECT_EQ(K().requests[0].reconfigurations, 0) << "values go out as values, not as config";
}

TEST_F(GpiodTactorsTest, SetReachesItsLinesPinWhateverTheOrderOfTheOffsets) {
  // Offsets that do not rise in ring order: Set(line) must still reach that line's pin.
  GpioLinesConfig config = AllActiveLow();
  config.offsets = {27, 4, 17, 5};
  auto tactors = OpenOrDie(config);
  ASSERT_NE(tactors, nullptr);
  EXPECT_EQ(K().requests[0].offsets, (std::vector<unsigned>{27, 4, 17, 5}));
  ASSERT_TRUE(tactors->Set(kRight, true, 0));
  EXPECT_EQ(Level(4), 0);  // active-low: on is low
  EXPECT_EQ(Level(27), 1);
  EXPECT_EQ(Level(17), 1);
  EXPECT_EQ(Level(5), 1);
}

TEST_F(GpiodTactorsTest, ChipNotFoundNamesTheChipAndGpiodetect) {
  GpioLinesConfig config = ActiveHigh();
  config.chip = "gpiochip9";
  EXPECT_EQ(OpenError(config).code(), StatusCode::kNotFound);
  config.chip = "no-such-label";
  EXPECT_EQ(OpenError(config).code(), StatusCode::kNotFound);
}

TEST_F(GpiodTactorsTest, PermissionDeniedNamesTheDeviceAndTheUdevRule) {
  K().chips[0].deny_open = true;
  const std::string expected =
      "cannot open /dev/gpiochip0: permission denied (add the user to group gpio and install "
      "board/rpi4/99-fingersight.rules)";
  GpioLinesConfig config = ActiveHigh();
  for (const char* chip : {"gpiochip0", "/dev/gpiochip0", "0", "pinctrl-bcm2711"}) {
    SCOPED_TRACE(chip);
    config.chip = chip;
    const Status status = OpenError(config);
    EXPECT_EQ(status.code(), StatusCode::kPermissionDenied);
    // The chip errors' one check of the text: it names the device and the fix.
    EXPECT_EQ(status.message(), expected);
  }
}

TEST_F(GpiodTactorsTest, ABusyLineNamesTheLineAndItsHolder) {
  K().chips[0].lines[kUpPin].held_elsewhere = true;
  K().chips[0].lines[kUpPin].other_consumer = "pigpiod";
  const Status status = OpenError(ActiveHigh());
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  // The line errors' one check of the text: it names the line, its holder and the fix.
  EXPECT_EQ(status.message(),
            "gpio line 17 (up) on gpiochip0 is busy: held by 'pigpiod' (stop that program or "
            "pick another pin)");
  EXPECT_TRUE(K().requests.empty());
}

TEST_F(GpiodTactorsTest, ALineTheKernelUsesWithoutAConsumerIsReportedAsMuxed) {
  K().chips[0].lines[kDownPin].held_elsewhere = true;
  const Status status = OpenError(DownActiveLow());
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  EXPECT_EQ(status.message(),
            "gpio line 22 (down) on gpiochip0 is busy: in use by the kernel, e.g. muxed to I2C, "
            "SPI or UART (disable that function or pick another pin)");
  if (kV2) {
    EXPECT_TRUE(K().requests.empty()) << "the one request for all four was refused";
  } else {
    // The active-high request had succeeded; it was released and its lines left off.
    ASSERT_EQ(K().requests.size(), 1u);
    EXPECT_TRUE(K().requests[0].released);
  }
  EXPECT_EQ(Level(kUpPin), 0);
}

TEST_F(GpiodTactorsTest, AnOffsetBeyondTheChipNamesTheLineAndTheChipsLineCount) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kLeft] = 58;
  EXPECT_EQ(OpenError(config).code(), StatusCode::kOutOfRange);
}

TEST_F(GpiodTactorsTest, ANodeThatIsNotAGpioChipIsReportedAsSuch) {
  // libgpiod 2 asks the real sysfs which subsystem the real /dev/null is in.
  if (kV2 && access("/sys/dev/char", F_OK) != 0) {
    GTEST_SKIP() << "libgpiod 2 checks a node in /sys/dev/char, and there is no sysfs here (mount "
                    "one: mount -t sysfs sysfs /sys)";
  }
  GpioLinesConfig config = ActiveHigh();
  config.chip = "/dev/null";  // a real character device, but no /sys/bus/gpio entry
  EXPECT_EQ(OpenError(config).code(), StatusCode::kUnimplemented);
}

TEST_F(GpiodTactorsTest, DuplicateOffsetsFailBeforeTheKernelIsAsked) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kDown] = kUpPin;
  EXPECT_EQ(OpenError(config).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(K().chip_opens, 0);
}

TEST(GpioLines, DuplicateOffsetsNameBothTactors) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kLeft] = kRightPin;
  const Status status = CheckGpioLines(config);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  // The config errors' one check of the text: it names the key, both tactors and the fix.
  EXPECT_EQ(status.message(),
            "tactors.pins: offset 27 is used for both right and left (each tactor needs its own "
            "line)");
}

TEST(GpioLines, NegativeOffsetNamesTheTactor) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kRight] = -1;
  EXPECT_EQ(CheckGpioLines(config).code(), StatusCode::kInvalidArgument);
}

TEST(GpioLines, EmptyChipIsAConfigError) {
  GpioLinesConfig config = ActiveHigh();
  config.chip.clear();
  EXPECT_EQ(CheckGpioLines(config).code(), StatusCode::kInvalidArgument);
}

TEST(GpioLines, DistinctNonNegativeOffsetsAreFine) {
  EXPECT_TRUE(CheckGpioLines(ActiveHigh()).ok());
  EXPECT_TRUE(CheckGpioLines(DownActiveLow()).ok());
}

}  // namespace
}  // namespace fs::drivers
