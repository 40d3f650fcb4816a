// The button thread through the real libgpiod and the fake GPIO kernel
// (tests/support/fake_gpio_uapi.h): presses on the pin become the loop's commands. The edges are
// queued before the thread starts, stamped in the past of CLOCK_MONOTONIC, so every gesture is
// due at once and the fake (not thread-safe) is only ever touched by one thread at a time.
#include "fs/firmware/button_thread.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "fs/firmware/clock.h"
#include "support/fake_gpio_uapi.h"

namespace fs::firmware {
namespace {

namespace fake = fs::testing::fake_gpio;
using fake::K;

constexpr unsigned kPin = 26;
constexpr int64_t kMs = 1000;

class RecordingSink final : public CommandSink {
 public:
  bool Post(Command c) override {
    if (count.load() >= static_cast<int>(commands.size())) return false;  // a full queue
    commands[static_cast<size_t>(count.load())] = c;
    count.fetch_add(1, std::memory_order_release);
    return true;
  }
  std::array<Command, 8> commands{};
  std::atomic<int> count{0};
};

drivers::ButtonConfig Button() {
  drivers::ButtonConfig config;
  config.chip = "gpiochip0";
  config.line = kPin;
  return config;  // pull-up, active low, debounce 20 ms, long 700 ms, double 350 ms
}

TEST(ButtonThread, ShortLongAndDoublePressesBecomePauseModeAndRepeat) {
  K().Reset();
  RecordingSink sink;
  Result<std::unique_ptr<ButtonThread>> opened = ButtonThread::Open(Button(), sink);
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  std::unique_ptr<ButtonThread> button = std::move(opened.value());
  const int64_t t0 = MonotonicUs() - 10'000 * kMs;
  const auto press = [&](int64_t from_ms, int64_t to_ms) {
    K().PullInput(0, kPin, 0, t0 + from_ms * kMs);  // to GND: pressed
    K().PullInput(0, kPin, 1, t0 + to_ms * kMs);
  };
  press(0, 120);                    // short
  press(2'000, 3'000);              // long (decided at 2.7 s, while held)
  press(5'000, 5'100);              // double: a second press 150 ms after the first release
  press(5'250, 5'330);
  K().PullInput(0, kPin, 0, t0 + 7'000 * kMs);  // bounce: 3 ms on, then the press itself
  K().PullInput(0, kPin, 1, t0 + 7'003 * kMs);
  K().PullInput(0, kPin, 0, t0 + 7'006 * kMs);
  K().PullInput(0, kPin, 1, t0 + 7'100 * kMs);  // one short press
  button->Start();
  const int64_t give_up = MonotonicUs() + 5'000 * kMs;
  while (sink.count.load(std::memory_order_acquire) < 4 && MonotonicUs() < give_up) {
    SleepUntilUs(MonotonicUs() + 5 * kMs);
  }
  button->Stop();
  ASSERT_EQ(sink.count.load(), 4);
  EXPECT_EQ(sink.commands[0], Command::kPauseToggle);
  EXPECT_EQ(sink.commands[1], Command::kModeToggle);
  EXPECT_EQ(sink.commands[2], Command::kRepeat);
  EXPECT_EQ(sink.commands[3], Command::kPauseToggle);
  const ButtonCounters& c = button->counters();
  EXPECT_EQ(c.edges, 12u);
  EXPECT_EQ(c.gestures, 4u);
  EXPECT_GE(c.bounces, 1u);
  EXPECT_EQ(c.refused, 0u);
  EXPECT_EQ(c.errors, 0u);
}

TEST(ButtonThread, GesturesMapToTheBenchsWords) {
  for (drivers::Gesture g :
       {drivers::Gesture::kShort, drivers::Gesture::kLong, drivers::Gesture::kDouble}) {
    EXPECT_EQ(CommandForPress(drivers::GestureName(g)), CommandFor(g)) << drivers::GestureName(g);
  }
}

TEST(ButtonThread, ABusyLineIsAnErrorThatNamesTheKey) {
  K().Reset();
  K().chips[0].lines[kPin].held_elsewhere = true;
  K().chips[0].lines[kPin].other_consumer = "someone";
  RecordingSink sink;
  Result<std::unique_ptr<ButtonThread>> opened = ButtonThread::Open(Button(), sink);
  ASSERT_FALSE(opened.ok());
  EXPECT_NE(opened.status().message().find("button"), std::string::npos)
      << opened.status().message();
}

}  // namespace
}  // namespace fs::firmware
