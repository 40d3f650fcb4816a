// ButtonGestures (button.h) on a fake clock: edges with the times the kernel would stamp them,
// Poll at chosen times, and the gestures with the times they were decided. And CheckButton /
// ParseButtonBias, the config checks the `[button]` keys go through. No hardware, no
// interposing: this binary also runs under the sanitizers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/button.h"

namespace fs::drivers {

// For gtest's messages (found by ADL, so outside the anonymous namespace).
void PrintTo(const ButtonGesture& g, std::ostream* os) {
  *os << "{" << GestureName(g.kind) << " at " << g.t_us << "us}";
}

namespace {

constexpr int64_t kMs = 1000;  // us
constexpr int64_t kLongUs = 700 * kMs;
constexpr int64_t kDoubleUs = 350 * kMs;

std::vector<ButtonGesture> All(const ButtonGestures::Out& out) { return {out.begin(), out.end()}; }

// Feeds and polls a decoder and keeps every gesture it decided, in order.
class Decoder {
 public:
  explicit Decoder(ButtonConfig config = {}) : gestures_(config) {}
  Decoder& Press(int64_t t_us) { return Edge(true, t_us); }
  Decoder& Release(int64_t t_us) { return Edge(false, t_us); }
  Decoder& Edge(bool pressed, int64_t t_us) {
    Keep(gestures_.Feed({pressed, t_us}));
    return *this;
  }
  Decoder& Poll(int64_t now_us) {
    Keep(gestures_.Poll(now_us));
    return *this;
  }
  const std::vector<ButtonGesture>& seen() const { return seen_; }
  ButtonGestures& decoder() { return gestures_; }

 private:
  void Keep(const ButtonGestures::Out& out) {
    for (const ButtonGesture& g : out) seen_.push_back(g);
  }
  ButtonGestures gestures_;
  std::vector<ButtonGesture> seen_;
};

using G = std::vector<ButtonGesture>;
constexpr Gesture kShort = Gesture::kShort, kLong = Gesture::kLong, kDouble = Gesture::kDouble;

TEST(ButtonGestures, AShortPressIsReportedWhenTheDoubleWindowAfterItsReleaseCloses) {
  Decoder d;
  d.Press(1'000 * kMs).Release(1'100 * kMs).Poll(1'100 * kMs + kDoubleUs - 1);
  EXPECT_TRUE(d.seen().empty()) << "a second press could still make it a double";
  d.Poll(1'100 * kMs + kDoubleUs);
  EXPECT_EQ(d.seen(), (G{{kShort, 1'100 * kMs + kDoubleUs}}));
  d.Poll(10'000 * kMs);
  EXPECT_EQ(d.seen().size(), 1u);
}

TEST(ButtonGestures, ALongPressIsReportedAtLongMsWhileStillHeldAndItsReleaseGivesNothing) {
  Decoder d;
  d.Press(0).Poll(kLongUs - 1);
  EXPECT_TRUE(d.seen().empty());
  d.Poll(kLongUs);
  EXPECT_EQ(d.seen(), (G{{kLong, kLongUs}}));
  EXPECT_TRUE(d.decoder().pressed()) << "reported while the wearer still holds it";
  d.Release(3'000 * kMs).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kLong, kLongUs}}));
}

TEST(ButtonGestures, AReleaseAtExactlyLongMsIsALongPress) {
  Decoder d;
  d.Press(0).Release(kLongUs).Poll(10'000 * kMs);  // no Poll at long_ms: the release decides it
  EXPECT_EQ(d.seen(), (G{{kLong, kLongUs}}));
}

TEST(ButtonGestures, AReleaseJustBeforeLongMsIsAShortPress) {
  Decoder d;
  d.Press(0).Release(kLongUs - 1).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, kLongUs - 1 + kDoubleUs}}));
}

TEST(ButtonGestures, TwoShortPressesWithinDoubleMsAreADoublePressReportedAtTheSecondRelease) {
  Decoder d;
  d.Press(0).Release(100 * kMs).Poll(300 * kMs).Press(400 * kMs).Release(500 * kMs);
  EXPECT_EQ(d.seen(), (G{{kDouble, 500 * kMs}}));
  d.Poll(10'000 * kMs);
  EXPECT_EQ(d.seen().size(), 1u) << "the double press is one gesture, not a double and a short";
}

TEST(ButtonGestures, ASecondPressAtExactlyDoubleMsAfterTheReleaseStartsANewGesture) {
  Decoder d;
  d.Press(0).Release(100 * kMs).Press(100 * kMs + kDoubleUs).Release(600 * kMs);
  d.Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 100 * kMs + kDoubleUs}, {kShort, 600 * kMs + kDoubleUs}}));
}

TEST(ButtonGestures, ASecondPressHeldToLongMsIsTheFirstShortThenALongBothAtLongMs) {
  Decoder d;
  d.Press(0).Release(100 * kMs).Press(300 * kMs).Poll(300 * kMs + kLongUs);
  EXPECT_EQ(d.seen(), (G{{kShort, 300 * kMs + kLongUs}, {kLong, 300 * kMs + kLongUs}}));
  d.Release(2'000 * kMs).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen().size(), 2u);
}

TEST(ButtonGestures, ThreeQuickPressesAreADoubleThenAShort) {
  Decoder d;
  d.Press(0).Release(80 * kMs).Press(200 * kMs).Release(280 * kMs);
  d.Press(400 * kMs).Release(480 * kMs).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kDouble, 280 * kMs}, {kShort, 480 * kMs + kDoubleUs}}));
}

TEST(ButtonGestures, BounceWithinDebounceMsOfAnAcceptedEdgeIsIgnoredAndCounted) {
  Decoder d;
  // A press that chatters for 4 ms, a release that chatters for 3 ms: each a burst of edges
  // ending where it began.
  d.Press(0).Release(1 * kMs).Press(2 * kMs).Release(3 * kMs).Press(4 * kMs);
  d.Release(150 * kMs).Press(151 * kMs).Release(153 * kMs).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 150 * kMs + kDoubleUs}}));
  EXPECT_EQ(d.decoder().bounces(), 6);
}

TEST(ButtonGestures, AnEdgeAtExactlyDebounceMsAfterTheAcceptedOneCounts) {
  Decoder d;
  d.Press(0).Release(20 * kMs).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 20 * kMs + kDoubleUs}}));
  EXPECT_EQ(d.decoder().bounces(), 0);
}

TEST(ButtonGestures, ALineThatRestsOnTheOtherSideOfABurstIsTakenAtTheEndOfTheWindow) {
  // Press, then an edge within the window that is the last: the pin is up again. The decoder
  // follows the pin at press + debounce_ms rather than waiting for a press that never ends.
  Decoder d;
  d.Press(0).Release(5 * kMs).Poll(19 * kMs);
  EXPECT_TRUE(d.decoder().pressed());
  d.Poll(20 * kMs);
  EXPECT_FALSE(d.decoder().pressed());
  d.Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 20 * kMs + kDoubleUs}})) << "never a long press";
}

TEST(ButtonGestures, ABounceThatEndsWhereItBeganBeforeTheWindowClosesChangesNothing) {
  Decoder d;
  d.Press(0).Release(5 * kMs).Press(20 * kMs).Poll(20 * kMs).Poll(kLongUs);
  EXPECT_EQ(d.seen(), (G{{kLong, kLongUs}})) << "the press held on through the glitch";
}

TEST(ButtonGestures, AReleaseOfAPressHeldSinceBeforeTheStartIsNoGesture) {
  Decoder d;
  d.Release(50 * kMs).Press(51 * kMs).Release(52 * kMs).Poll(10'000 * kMs);  // and its bounce
  EXPECT_TRUE(d.seen().empty());
  d.Press(1'000 * kMs).Release(1'100 * kMs).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 1'100 * kMs + kDoubleUs}}));
}

TEST(ButtonGestures, DeadlinesThatPassedBeforeAnEdgeAreDecidedAtTheirOwnTimesFirst) {
  Decoder d;
  d.Press(0).Release(100 * kMs).Press(5'000 * kMs);  // nobody polled in between
  EXPECT_EQ(d.seen(), (G{{kShort, 100 * kMs + kDoubleUs}}));
  d.Poll(60'000 * kMs);  // a poll long after the deadline still reports the deadline's time
  EXPECT_EQ(d.seen(), (G{{kShort, 100 * kMs + kDoubleUs}, {kLong, 5'000 * kMs + kLongUs}}));
}

TEST(ButtonGestures, NextDeadlineSaysWhenToPollNext) {
  ButtonGestures g{ButtonConfig{}};
  EXPECT_EQ(g.NextDeadlineUs(), ButtonGestures::kNoDeadline);
  EXPECT_TRUE(g.Feed({true, 1'000 * kMs}).empty());
  EXPECT_EQ(g.NextDeadlineUs(), 1'000 * kMs + kLongUs);
  EXPECT_TRUE(g.Feed({false, 1'005 * kMs}).empty());  // bounce: the window ends first
  EXPECT_EQ(g.NextDeadlineUs(), 1'020 * kMs);
  EXPECT_TRUE(g.Poll(1'020 * kMs).empty());  // up, waiting for a second press
  EXPECT_EQ(g.NextDeadlineUs(), 1'020 * kMs + kDoubleUs);
  EXPECT_EQ(All(g.Poll(g.NextDeadlineUs())), (G{{kShort, 1'020 * kMs + kDoubleUs}}));
  EXPECT_EQ(g.NextDeadlineUs(), ButtonGestures::kNoDeadline);
}

TEST(ButtonGestures, DoubleMsZeroReportsAShortPressAtItsRelease) {
  ButtonConfig config;
  config.double_ms = 0;
  Decoder d(config);
  d.Press(0).Release(100 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 100 * kMs}}));
  d.Press(200 * kMs).Release(300 * kMs).Poll(10'000 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 100 * kMs}, {kShort, 300 * kMs}}));
}

TEST(ButtonGestures, TheTimingsComeFromTheConfig) {
  ButtonConfig config;
  config.debounce_ms = 5;
  config.long_ms = 1'000;
  config.double_ms = 200;
  Decoder d(config);
  d.Press(0).Release(6 * kMs).Poll(205 * kMs);  // 6 ms is past a 5 ms debounce
  EXPECT_TRUE(d.seen().empty());
  d.Poll(206 * kMs);
  EXPECT_EQ(d.seen(), (G{{kShort, 206 * kMs}}));
  d.Press(1'000 * kMs).Poll(1'999 * kMs);
  EXPECT_EQ(d.seen().size(), 1u);
  d.Poll(2'000 * kMs);
  EXPECT_EQ(d.seen().back(), (ButtonGesture{kLong, 2'000 * kMs}));
}

TEST(ButtonGestures, AnEdgeOlderThanTheLastIsIgnored) {
  Decoder d;
  d.Press(1'000 * kMs).Release(900 * kMs).Poll(1'000 * kMs + kLongUs);
  EXPECT_EQ(d.seen(), (G{{kLong, 1'000 * kMs + kLongUs}}));
  EXPECT_EQ(d.decoder().bounces(), 1);
}

// Random chatter and presses, polled at random: no call comes near the out-queue's capacity, the
// gestures come in time order, and the decoder ends in step with the pin.
TEST(ButtonGestures, RandomEdgesAndPollsNeverFillTheOutQueueAndKeepTimeOrder) {
  std::mt19937 rng(1234);
  ButtonGestures g{ButtonConfig{}};
  int64_t t = 0, last = 0;
  bool pin = false;
  int most = 0, total = 0;
  for (int i = 0; i < 200'000; ++i) {
    t += std::uniform_int_distribution<int64_t>(0, 900 * kMs)(rng) >> (rng() % 8);
    ButtonGestures::Out out;
    if (rng() % 3 == 0) {
      out = g.Poll(t);
    } else {
      pin = !pin;
      out = g.Feed({pin, t});
    }
    most = std::max(most, out.count);
    total += out.count;
    for (const ButtonGesture& gesture : out) {
      ASSERT_GE(gesture.t_us, last);
      ASSERT_LE(gesture.t_us, t);
      last = gesture.t_us;
    }
  }
  (void)g.Poll(t + 10'000 * kMs);
  EXPECT_EQ(g.pressed(), pin);
  EXPECT_LT(most, ButtonGestures::kMaxPerCall);
  EXPECT_GT(total, 1000) << "the random presses made gestures";
}

// ---- the config checks ----

std::string CheckMessage(const ButtonConfig& config) {
  const Status status = CheckButton(config);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.message();
  return status.message();
}

TEST(CheckButton, TheDefaultsAndNoButtonAreValid) {
  EXPECT_TRUE(CheckButton(ButtonConfig{}).ok());
  ButtonConfig config;
  config.line = 26;
  config.chip = "auto";
  EXPECT_TRUE(CheckButton(config).ok());
}

TEST(CheckButton, EachBadValueNamesItsKeyAndTheFixOnOneLine) {
  const auto with = [](auto change) {
    ButtonConfig config;
    config.line = 26;
    change(config);
    return CheckMessage(config);
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with([](ButtonConfig& c) { c.chip = ""; }), "button.chip is empty"},
      {with([](ButtonConfig& c) { c.line = -2; }), "button.line = -2 is not a line"},
      {with([](ButtonConfig& c) { c.bias = static_cast<ButtonConfig::Bias>(9); }),
       "button.bias = 9 is not a bias (use pull-up, pull-down, disabled or as-is)"},
      {with([](ButtonConfig& c) { c.debounce_ms = -1; }), "button.debounce_ms = -1"},
      {with([](ButtonConfig& c) { c.debounce_ms = 101; }), "button.debounce_ms = 101"},
      {with([](ButtonConfig& c) { c.long_ms = 20; }), "button.long_ms = 20"},
      {with([](ButtonConfig& c) { c.long_ms = 10'001; }), "button.long_ms = 10001"},
      {with([](ButtonConfig& c) { c.double_ms = 20; }), "button.double_ms = 20"},
      {with([](ButtonConfig& c) { c.double_ms = -5; }), "button.double_ms = -5"},
  };
  for (const auto& [message, start] : cases) {
    EXPECT_EQ(message.rfind(start, 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find('('), std::string::npos) << "says the fix: " << message;
  }
}

TEST(CheckButton, BiasNamesRoundTripAndAnUnknownOneNamesTheKeyAndTheChoices) {
  for (auto bias : {ButtonConfig::kAsIs, ButtonConfig::kPullUp, ButtonConfig::kPullDown,
                    ButtonConfig::kDisabled}) {
    const Result<ButtonConfig::Bias> parsed = ParseButtonBias(ButtonBiasName(bias));
    ASSERT_TRUE(parsed.ok()) << ButtonBiasName(bias);
    EXPECT_EQ(parsed.value(), bias);
  }
  EXPECT_STREQ(ButtonBiasName(ButtonConfig::kPullUp), "pull-up");
  const Result<ButtonConfig::Bias> bad = ParseButtonBias("pullup");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(),
            "button.bias = \"pullup\" is not a bias (use pull-up, pull-down, disabled or as-is)");
}

}  // namespace
}  // namespace fs::drivers
