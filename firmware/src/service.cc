#include "fs/firmware/service.h"

#include <systemd/sd-daemon.h>

#include <string>

namespace fs::firmware {

ServiceObserver::ServiceObserver(std::FILE* log) : log_(log) {
  uint64_t usec = 0;
  // > 0 only when started by systemd with WatchdogSec= (WATCHDOG_USEC and WATCHDOG_PID set).
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_half_us_ = static_cast<int64_t>(usec / 2);
}

void ServiceObserver::Ready() {
  // Without NOTIFY_SOCKET (not under systemd) sd_notify does nothing and returns 0.
  sd_notify(0, "READY=1\nSTATUS=guiding");
}

void ServiceObserver::Alive(int64_t t_us) {
  if (watchdog_half_us_ == 0 || (last_pet_us_ >= 0 && t_us - last_pet_us_ < watchdog_half_us_)) {
    return;
  }
  last_pet_us_ = t_us;
  sd_notify(0, "WATCHDOG=1");
}

void ServiceObserver::Fault(std::string_view what) {
  ++faults_;
  const std::string line(what);
  if (log_ != nullptr) std::fprintf(log_, "fingersight: %s\n", line.c_str());
  sd_notifyf(0, "STATUS=fault: %s", line.c_str());
}

void ServiceObserver::Recovered(std::string_view what) {
  if (log_ != nullptr) {
    std::fprintf(log_, "fingersight: %.*s\n", static_cast<int>(what.size()), what.data());
  }
  sd_notify(0, "STATUS=guiding");
}

void ServiceObserver::StatePlayed(Cue state, int64_t t_us) {
  if (log_ != nullptr) {
    std::fprintf(log_, "fingersight: %.2f s: the wearer felt %s\n",
                 static_cast<double>(t_us) / 1e6, CueName(state));
  }
  if (state == Cue::kPaused) sd_notify(0, "STATUS=paused by the wearer");
  if (state == Cue::kResumed) sd_notify(0, "STATUS=guiding");
}

void ServiceObserver::Waiting(std::string_view why) {
  const std::string line(why);
  sd_notifyf(0, "READY=1\nSTATUS=waiting for the camera: %s", line.c_str());
}

void ServiceObserver::Stopping() { sd_notify(0, "STOPPING=1"); }

}  // namespace fs::firmware
