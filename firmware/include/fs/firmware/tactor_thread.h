// The tactor thread: wakes at each scheduler deadline on CLOCK_MONOTONIC (absolute sleeps, so
// lateness does not accumulate) and applies the due edges. It also wakes every poll_us to pick
// up new cues from the loop's queue. Times given to the scheduler are relative to `origin_us`.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>

#include "fs/firmware/scheduler.h"

namespace fs::firmware {

class TactorThread {
 public:
  TactorThread(Scheduler& scheduler, int64_t origin_us, int64_t poll_us = 1000)
      : scheduler_(scheduler), origin_us_(origin_us), poll_us_(poll_us) {}
  ~TactorThread() { Stop(); }
  TactorThread(const TactorThread&) = delete;
  TactorThread& operator=(const TactorThread&) = delete;

  void Start();
  // Joins the thread, then drives every line off. Safe to call twice.
  void Stop();

 private:
  void Run();
  Scheduler& scheduler_;
  const int64_t origin_us_;
  const int64_t poll_us_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace fs::firmware
