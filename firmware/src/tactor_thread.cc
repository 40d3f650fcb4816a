#include "fs/firmware/tactor_thread.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>

#include "fs/firmware/clock.h"

namespace fs::firmware {

void TactorThread::Start() {
  stop_.store(false);
  thread_ = std::thread([this] { Run(); });
  realtime_priority_ = 0;
  if (guards_.rt_priority > 0) {
    // Pulse edges are due to the millisecond; under load a normal thread waits for a time slice.
    sched_param param{};
    param.sched_priority = guards_.rt_priority;
    if (pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &param) == 0) {
      realtime_priority_ = guards_.rt_priority;
    }
  }
}

void TactorThread::Run() {
  bool stop_seen = false;
  bool watchdog_tripped = false;
  while (!stop_.load(std::memory_order_acquire)) {
    const int64_t now = MonotonicUs() - origin_us_;
    if (silence_.exchange(false, std::memory_order_acq_rel)) {
      scheduler_.Silence(now);
      ++counters_.silenced;
    }
    if (!stop_seen && guards_.stop_requested != nullptr &&
        guards_.stop_requested->load(std::memory_order_relaxed)) {
      scheduler_.Stop(now);
      stop_seen = true;
      ++counters_.stop_requests;
    }
    if (guards_.heartbeat_us != nullptr && guards_.watchdog_us > 0) {
      const bool stale =
          now - guards_.heartbeat_us->load(std::memory_order_relaxed) > guards_.watchdog_us;
      if (stale && !watchdog_tripped) {
        scheduler_.Stop(now);
        ++counters_.watchdog_trips;
      }
      watchdog_tripped = stale;
    }
    // After a stop request or while the loop is stale, cues are not played (the queue is
    // drained so it cannot fill up).
    if (stop_seen || watchdog_tripped) {
      if (scheduler_.active() || scheduler_.line_on() >= 0 || !scheduler_.output_ok()) {
        scheduler_.Stop(now);
      }
      scheduler_.DiscardQueued();
      Publish();
      SleepUntilUs(origin_us_ + now + poll_us_);
      continue;
    }
    const int64_t next = scheduler_.Advance(now, /*stamp_due_time=*/false);
    Publish();
    SleepUntilUs(origin_us_ + std::min(next, now + poll_us_));
  }
}

void TactorThread::Publish() {
  output_ok_.store(scheduler_.output_ok(), std::memory_order_relaxed);
  write_failures_.store(scheduler_.counters().write_failures, std::memory_order_relaxed);
}

void TactorThread::Stop() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
    scheduler_.Stop(MonotonicUs() - origin_us_);
    // An output that refuses the all-off gets a few more tries before the caller moves on (the
    // service's ExecStopPost safe-off is the next line of defence).
    for (int i = 0; i < 20 && !scheduler_.output_ok(); ++i) {
      SleepUntilUs(MonotonicUs() + 1000);
      scheduler_.Stop(MonotonicUs() - origin_us_);
    }
    Publish();
  }
}

}  // namespace fs::firmware
