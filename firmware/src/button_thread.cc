#include "fs/firmware/button_thread.h"

#include <algorithm>

#include "fs/firmware/clock.h"

namespace fs::firmware {

Command CommandFor(drivers::Gesture gesture) {
  switch (gesture) {
    case drivers::Gesture::kShort:
      return Command::kPauseToggle;
    case drivers::Gesture::kLong:
      return Command::kModeToggle;
    case drivers::Gesture::kDouble:
      return Command::kRepeat;
  }
  return Command::kRepeat;
}

Result<std::unique_ptr<ButtonThread>> ButtonThread::Open(const drivers::ButtonConfig& config,
                                                         CommandSink& sink) {
  FS_TRY_ASSIGN(std::unique_ptr<drivers::GpioButton> button, drivers::GpioButton::Open(config));
  return std::unique_ptr<ButtonThread>(new ButtonThread(std::move(button), config, sink));
}

void ButtonThread::Start() {
  stop_.store(false);
  thread_ = std::thread([this] { Run(); });
}

void ButtonThread::Stop() {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  thread_.join();
  counters_.bounces = static_cast<uint64_t>(gestures_.bounces());
  counters_.errors = static_cast<uint64_t>(button_->errors());
}

void ButtonThread::Post(const drivers::ButtonGestures::Out& decided) {
  for (const drivers::ButtonGesture& g : decided) {
    ++counters_.gestures;
    if (!sink_.Post(CommandFor(g.kind))) ++counters_.refused;
  }
}

void ButtonThread::Run() {
  constexpr int64_t kWakeUs = 100'000;  // to see Stop()
  while (!stop_.load(std::memory_order_acquire)) {
    const int64_t now = MonotonicUs();
    const int64_t deadline = std::min(gestures_.NextDeadlineUs(), now + kWakeUs);
    const int timeout_ms = static_cast<int>(std::max<int64_t>(0, (deadline - now + 999) / 1000));
    drivers::ButtonEdge edge;
    drivers::GpioButton::Wait w = button_->WaitEvent(timeout_ms, edge);
    // Every queued edge before the deadlines are decided: a release read after a Poll past
    // long_ms would come too late to undo the long press (button.h).
    while (w == drivers::GpioButton::Wait::kEdge) {
      ++counters_.edges;
      Post(gestures_.Feed(edge));
      w = button_->WaitEvent(0, edge);
    }
    if (w == drivers::GpioButton::Wait::kError) {
      // The line is likely gone (chip unbound): do not spin on it.
      SleepUntilUs(MonotonicUs() + kWakeUs);
    }
    Post(gestures_.Poll(MonotonicUs()));
  }
}

}  // namespace fs::firmware
