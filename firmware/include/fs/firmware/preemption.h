// Whether the kernel lets the tactor thread in on time. The thread runs at SCHED_FIFO
// (tactors.rt_priority) and sleeps to each pulse's edge; a kernel that preempts its own threads
// only where they yield (voluntary preemption) makes it wait behind one that is busy on its CPU.
// On the emulated board (Debian 13's arm64 kernel, built with voluntary preemption, as Debian
// 12's is) vimc's kernel thread, debayering a frame, held 90 ms pulses on for 454-480 ms while
// it shared the tactor thread's CPU; 90 ms while they were apart. No user-space guard (the
// 250 ms cap, the watchdog) can act while the thread cannot run, so the run warns the deployer
// at start-up.
#pragma once

#include <string>
#include <string_view>

namespace fs::firmware {

// The one-line warning for a kernel whose preemption may hold pulses on, or "" when it preempts
// fully. `uname_version` is uname(2)'s version field (`uname -v`: "#1 SMP PREEMPT_DYNAMIC
// Debian ..."), `cmdline` the kernel command line (/proc/cmdline):
//   - PREEMPT_RT, or PREEMPT without _DYNAMIC: full preemption, "";
//   - PREEMPT_DYNAMIC: full only with preempt=full on the command line (the mode such a kernel
//     boots in without it is its build's choice, readable only through debugfs, so not here);
//   - neither: built without preemption.
std::string PreemptionWarning(std::string_view uname_version, std::string_view cmdline);

// PreemptionWarning() for the running kernel ("" if uname or /proc/cmdline cannot be read: no
// guess).
std::string RunningKernelPreemptionWarning();

}  // namespace fs::firmware
