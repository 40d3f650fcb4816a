// The loop's observer on the board: tells systemd (Type=notify) when the ring is ready, pets the
// service watchdog from the loop, and prints each fault and recovery once, as one line.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string_view>

#include "fs/firmware/loop.h"

namespace fs::firmware {

class ServiceObserver final : public LoopObserver {
 public:
  // `log` gets one line per fault and per recovery (nullptr: silent).
  explicit ServiceObserver(std::FILE* log);

  void Ready() override;
  // WATCHDOG=1 at half the unit's WatchdogSec, so a hung loop gets the service restarted.
  void Alive(int64_t t_us) override;
  // The same pet without a frame: the watchdog guards the loop, not the camera.
  void Idle(int64_t t_us) override { Alive(t_us); }
  void Fault(std::string_view what) override;
  void Recovered(std::string_view what) override;
  // "fingersight: 1.23 s: the wearer felt camera_lost"; the status line follows the state.
  void StatePlayed(Cue state, int64_t t_us) override;
  // Before the loop: the camera is not there yet (RunRing keeps trying). READY=1 (the service
  // is up and doing its job: looking for the camera) and STATUS=waiting for the camera: WHY.
  void Waiting(std::string_view why);
  // STOPPING=1 before the loop winds down.
  void Stopping();

  uint64_t faults() const { return faults_; }

 private:
  std::FILE* log_;
  int64_t watchdog_half_us_ = 0;  // 0: systemd asked for no watchdog
  int64_t last_pet_us_ = -1;
  uint64_t faults_ = 0;
};

}  // namespace fs::firmware
