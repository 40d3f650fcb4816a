// The tactor thread: wakes at each scheduler deadline on CLOCK_MONOTONIC (absolute sleeps, so
// lateness does not accumulate) and applies the due edges. It also wakes every poll_us to pick
// up new cues from the loop's queue. Times given to the scheduler are relative to `origin_us`.
//
// It is also the ring's last line of defence, because it is the thread that owns the lines:
//   - Silence() (loop thread): every line off at the next wake-up, queued cues forgotten but
//     for state patterns (Scheduler::Silence); the loop calls it when the camera stalls or fails,
//     then queues "camera lost";
//   - a stop request (a signal handler's flag): every line off within one poll period, and it
//     stays off until the thread is stopped;
//   - the loop watchdog: when the loop's heartbeat is older than watchdog_us (the loop hung or
//     starved), every line off; cues resume when the heartbeat does;
//   - an output that refuses writes: the scheduler retries the all-off at every wake-up (each
//     poll_us), and the thread publishes output_ok() for the loop to report.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "fs/firmware/counters.h"
#include "fs/firmware/scheduler.h"

namespace fs::firmware {

struct TactorGuards {
  const std::atomic<bool>* stop_requested = nullptr;   // e.g. set by SIGTERM; may be null
  const std::atomic<int64_t>* heartbeat_us = nullptr;  // loop time of the last frame; may be null
  int64_t watchdog_us = 0;                             // 0: no watchdog
  // SCHED_FIFO priority for the thread (1..99; 0: the normal scheduler). Needs CAP_SYS_NICE or
  // an RLIMIT_RTPRIO at least this high (the unit sets LimitRTPRIO); without, the thread runs
  // at normal priority and realtime_priority() says 0.
  int rt_priority = 0;
};

struct TactorThreadCounters {
  uint64_t silenced = 0;        // Silence() requests served
  uint64_t watchdog_trips = 0;  // the heartbeat went stale
  uint64_t stop_requests = 0;   // 0 or 1: the stop flag was seen
};

inline constexpr std::array<CounterField<TactorThreadCounters>, 3> kTactorThreadCounterFields{{
    {"silenced", &TactorThreadCounters::silenced},
    {"watchdog_trips", &TactorThreadCounters::watchdog_trips},
    {"stop_requests", &TactorThreadCounters::stop_requests},
}};
static_assert(NamesEveryField(kTactorThreadCounterFields));

class TactorThread {
 public:
  TactorThread(Scheduler& scheduler, int64_t origin_us, int64_t poll_us = 1000,
               TactorGuards guards = {})
      : scheduler_(scheduler), origin_us_(origin_us), poll_us_(poll_us), guards_(guards) {}
  ~TactorThread() { Stop(); }
  TactorThread(const TactorThread&) = delete;
  TactorThread& operator=(const TactorThread&) = delete;

  void Start();
  // Joins the thread, then drives every line off. Safe to call twice.
  void Stop();
  // Any thread: every line off at the next wake-up (within poll_us), pending cues dropped but
  // for state patterns.
  void Silence() { silence_.store(true, std::memory_order_release); }

  // Any thread, while it runs: whether the output takes writes (false from a refused write
  // until an all-off goes through), and how many writes it has refused so far.
  bool output_ok() const { return output_ok_.load(std::memory_order_relaxed); }
  uint64_t write_failures() const { return write_failures_.load(std::memory_order_relaxed); }

  // Read after Stop() (the tactor thread writes them).
  const TactorThreadCounters& counters() const { return counters_; }
  // The SCHED_FIFO priority the thread got at Start() (0: normal scheduling).
  int realtime_priority() const { return realtime_priority_; }

 private:
  void Run();
  void Publish();
  Scheduler& scheduler_;
  const int64_t origin_us_;
  const int64_t poll_us_;
  const TactorGuards guards_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> silence_{false};
  std::atomic<bool> output_ok_{true};
  std::atomic<uint64_t> write_failures_{0};
  TactorThreadCounters counters_;
  int realtime_priority_ = 0;
  std::thread thread_;
};

}  // namespace fs::firmware
