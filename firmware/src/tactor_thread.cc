#include "fs/firmware/tactor_thread.h"

#include <algorithm>

#include "fs/firmware/clock.h"

namespace fs::firmware {

void TactorThread::Start() {
  stop_.store(false);
  thread_ = std::thread([this] { Run(); });
}

void TactorThread::Run() {
  while (!stop_.load(std::memory_order_acquire)) {
    const int64_t now = MonotonicUs() - origin_us_;
    const int64_t next = scheduler_.Advance(now, /*stamp_due_time=*/false);
    SleepUntilUs(origin_us_ + std::min(next, now + poll_us_));
  }
}

void TactorThread::Stop() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
    scheduler_.Stop(MonotonicUs() - origin_us_);
  }
}

}  // namespace fs::firmware
