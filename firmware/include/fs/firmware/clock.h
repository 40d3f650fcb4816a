// The real clock for the board and for `bench --realtime`: CLOCK_MONOTONIC, absolute sleeps.
// Fake and clip-time clocks are plain numbers handed to the scheduler; this is the only place
// that reads the time of day of the machine.
#pragma once

#include <cerrno>
#include <cstdint>
#include <ctime>

namespace fs::firmware {

inline int64_t MonotonicUs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000 + ts.tv_nsec / 1000;
}

// Sleeps until the absolute CLOCK_MONOTONIC time `t_us` (returns at once if it has passed).
inline void SleepUntilUs(int64_t t_us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_us / 1'000'000);
  ts.tv_nsec = static_cast<long>((t_us % 1'000'000) * 1000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace fs::firmware
