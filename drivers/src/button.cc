// The button's config checks and its gesture decoder (button.h): no libgpiod here, so both
// libgpiod backends (gpiod_button.cc, gpiod_v2_button.cc) share it and it is tested alone.
#include "fs/drivers/button.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace fs::drivers {
namespace {

constexpr std::array<std::string_view, 4> kBiasNames = {"as-is", "pull-up", "pull-down",
                                                        "disabled"};
constexpr const char* kBiasChoices = "(use pull-up, pull-down, disabled or as-is)";

int64_t MsToUs(int ms) { return int64_t{std::max(ms, 0)} * 1000; }

}  // namespace

Status CheckButton(const ButtonConfig& config) {
  if (config.chip.empty()) {
    return Status::InvalidArgument(
        "button.chip is empty (name the chip the button is wired to, e.g. gpiochip0; "
        "`gpiodetect` lists the chips)");
  }
  if (config.line < -1) {
    return Status::InvalidArgument("button.line = " + std::to_string(config.line) +
                                   " is not a line (use the line offset, e.g. 26 for GPIO26, "
                                   "or -1 for no button)");
  }
  if (config.bias < ButtonConfig::kAsIs || config.bias > ButtonConfig::kDisabled) {
    return Status::InvalidArgument("button.bias = " + std::to_string(config.bias) +
                                   " is not a bias " + kBiasChoices);
  }
  if (config.debounce_ms < 0 || config.debounce_ms > kMaxButtonDebounceMs) {
    return Status::InvalidArgument(
        "button.debounce_ms = " + std::to_string(config.debounce_ms) + " is out of range (use 0-" +
        std::to_string(kMaxButtonDebounceMs) + "; 20 suits most switches)");
  }
  if (config.long_ms <= config.debounce_ms || config.long_ms > kMaxButtonLongMs) {
    return Status::InvalidArgument(
        "button.long_ms = " + std::to_string(config.long_ms) + " is out of range (use above " +
        "button.debounce_ms = " + std::to_string(config.debounce_ms) + " and at most " +
        std::to_string(kMaxButtonLongMs) + "; 700 is the default)");
  }
  if (config.double_ms != 0 &&
      (config.double_ms <= config.debounce_ms || config.double_ms > kMaxButtonDoubleMs)) {
    return Status::InvalidArgument(
        "button.double_ms = " + std::to_string(config.double_ms) +
        " is out of range (use 0 for no double press, or above button.debounce_ms = " +
        std::to_string(config.debounce_ms) + " and at most " + std::to_string(kMaxButtonDoubleMs) +
        "; 350 is the default)");
  }
  return {};
}

Result<ButtonConfig::Bias> ParseButtonBias(std::string_view name) {
  for (size_t i = 0; i < kBiasNames.size(); ++i) {
    if (name == kBiasNames[i]) return static_cast<ButtonConfig::Bias>(i);
  }
  return Status::InvalidArgument("button.bias = \"" + std::string(name) + "\" is not a bias " +
                                 kBiasChoices);
}

const char* ButtonBiasName(ButtonConfig::Bias bias) {
  if (bias < ButtonConfig::kAsIs || bias > ButtonConfig::kDisabled) return "?";
  return kBiasNames[static_cast<size_t>(bias)].data();  // literals: NUL-terminated
}

const char* GestureName(Gesture gesture) {
  switch (gesture) {
    case Gesture::kShort:
      return "short";
    case Gesture::kLong:
      return "long";
    case Gesture::kDouble:
      return "double";
  }
  return "?";
}

ButtonGestures::ButtonGestures(const ButtonConfig& config)
    : debounce_us_(MsToUs(config.debounce_ms)),
      long_us_(MsToUs(config.long_ms)),
      double_us_(MsToUs(config.double_ms)) {}

void ButtonGestures::Push(Out& out, Gesture kind, int64_t t_us) {
  // Never full: kMaxPerCall is more than one call can decide (button.h). Were it full, the
  // newest would be dropped rather than written past the array.
  if (out.count < kMaxPerCall) out.items[static_cast<size_t>(out.count++)] = {kind, t_us};
}

int64_t ButtonGestures::NextDeadlineUs() const {
  int64_t deadline = kNoDeadline;
  if (accepted_any_ && raw_pressed_ != pressed_) deadline = accepted_us_ + debounce_us_;
  if (state_ == State::kFirstDown || state_ == State::kSecondDown) {
    deadline = std::min(deadline, down_us_ + long_us_);
  } else if (state_ == State::kWaitSecond) {
    deadline = std::min(deadline, up_us_ + double_us_);
  }
  return deadline;
}

// Decides, in time order, what falls due up to t_us. A gesture deadline at t_us is due (a
// release at exactly press + long_ms is long); the end of a debounce window at exactly an edge's
// time is not, because that edge itself says where the line is. On a tie the gesture goes
// first, for the same reason.
void ButtonGestures::Advance(int64_t t_us, bool before_edge, Out& out) {
  for (;;) {
    const int64_t settle =
        accepted_any_ && raw_pressed_ != pressed_ ? accepted_us_ + debounce_us_ : kNoDeadline;
    int64_t timer = kNoDeadline;
    if (state_ == State::kFirstDown || state_ == State::kSecondDown) {
      timer = down_us_ + long_us_;
    } else if (state_ == State::kWaitSecond) {
      timer = up_us_ + double_us_;
    }
    const bool settle_due = settle != kNoDeadline && (before_edge ? settle < t_us : settle <= t_us);
    const bool timer_due = timer != kNoDeadline && timer <= t_us;
    if (!settle_due && !timer_due) return;
    if (timer_due && (!settle_due || timer <= settle)) {
      switch (state_) {
        case State::kFirstDown:
          Push(out, Gesture::kLong, timer);
          state_ = State::kLongHeld;
          break;
        case State::kSecondDown:  // the first press was short; the second is held: both count
          Push(out, Gesture::kShort, timer);
          Push(out, Gesture::kLong, timer);
          state_ = State::kLongHeld;
          break;
        case State::kWaitSecond:
          Push(out, Gesture::kShort, timer);
          state_ = State::kIdle;
          break;
        case State::kIdle:
        case State::kLongHeld:
          return;  // no timer in these states
      }
    } else {
      Accept(raw_pressed_, settle, out);  // the line rested on the other side of the window
    }
  }
}

void ButtonGestures::Accept(bool pressed, int64_t t_us, Out& out) {
  pressed_ = pressed;
  accepted_us_ = t_us;
  accepted_any_ = true;
  if (pressed) {
    if (state_ == State::kIdle) {
      state_ = State::kFirstDown;
      down_us_ = t_us;
    } else if (state_ == State::kWaitSecond) {  // within double_ms: Advance closed it otherwise
      state_ = State::kSecondDown;
      down_us_ = t_us;
    }
    return;
  }
  switch (state_) {
    case State::kFirstDown:
      if (double_us_ == 0) {
        Push(out, Gesture::kShort, t_us);
        state_ = State::kIdle;
      } else {
        state_ = State::kWaitSecond;
        up_us_ = t_us;
      }
      break;
    case State::kSecondDown:
      Push(out, Gesture::kDouble, t_us);
      state_ = State::kIdle;
      break;
    case State::kLongHeld:  // answered at long_ms already
    case State::kIdle:
    case State::kWaitSecond:
      state_ = State::kIdle;
      break;
  }
}

ButtonGestures::Out ButtonGestures::Feed(const ButtonEdge& edge) {
  Out out;
  if (edge.t_us < last_edge_us_) {  // out of order: the kernel's timestamps never go back
    ++bounces_;
    return out;
  }
  last_edge_us_ = edge.t_us;
  Advance(edge.t_us, /*before_edge=*/true, out);
  raw_pressed_ = edge.pressed;
  if (accepted_any_ && edge.t_us - accepted_us_ < debounce_us_) {
    ++bounces_;
    return out;
  }
  if (edge.pressed == pressed_) {
    // No change: the release of a press held since before we started, or an edge the kernel's
    // FIFO lost. It is still the pin moving, so bounce follows it: it opens a window.
    accepted_us_ = edge.t_us;
    accepted_any_ = true;
    return out;
  }
  Accept(edge.pressed, edge.t_us, out);
  return out;
}

ButtonGestures::Out ButtonGestures::Poll(int64_t now_us) {
  Out out;
  Advance(now_us, /*before_edge=*/false, out);
  return out;
}

}  // namespace fs::drivers
