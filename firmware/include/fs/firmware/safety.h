// Safe off on every exit path (design §5). The normal paths are plain C++: the tactor thread drives
// every line off when it stops, and the GPIO backend does again when it is destroyed. This file
// covers the others:
//   - SIGINT / SIGTERM / SIGHUP set the stop flag; the tactor thread sees it within 1 ms and
//     turns every line off at once, then the loop winds down and the run's files are written;
//   - a crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, std::terminate) drives the armed output
//     off, best effort, then dies as it would have;
//   - kill -9 cannot be caught: systemd's ExecStopPost runs `fingersight safe-off`.
#pragma once

#include <atomic>

#include "fs/drivers/tactors.h"

namespace fs::firmware {

// The process-wide stop flag the signal handlers set. Installs the handlers on first call.
std::atomic<bool>& InstallStopSignals();

// The signal that set the stop flag (0: none yet).
int StopSignal();

// Arms (or with nullptr disarms) the output the crash handlers turn off. The output must outlive
// the arming; disarm before destroying it.
void ArmEmergencyOff(drivers::TactorOutput* output);

// RAII arming for one scope.
class EmergencyOffScope {
 public:
  explicit EmergencyOffScope(drivers::TactorOutput& output) { ArmEmergencyOff(&output); }
  ~EmergencyOffScope() { ArmEmergencyOff(nullptr); }
  EmergencyOffScope(const EmergencyOffScope&) = delete;
  EmergencyOffScope& operator=(const EmergencyOffScope&) = delete;
};

}  // namespace fs::firmware
