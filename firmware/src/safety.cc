#include "fs/firmware/safety.h"

#include <csignal>
#include <cstdlib>
#include <exception>

namespace fs::firmware {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};
std::atomic<drivers::TactorOutput*> g_armed{nullptr};

void OnStopSignal(int sig) {
  g_stop_signal.store(sig, std::memory_order_relaxed);
  g_stop.store(true, std::memory_order_relaxed);
}

void EmergencyOff() {
  // exchange: a second fault inside AllOff must not recurse into it.
  if (drivers::TactorOutput* out = g_armed.exchange(nullptr)) out->AllOff(0);
}

void OnFatalSignal(int sig) {
  EmergencyOff();
  std::signal(sig, SIG_DFL);  // die the way we would have, with the core dump
  std::raise(sig);
}

}  // namespace

std::atomic<bool>& InstallStopSignals() {
  static const bool installed = [] {
    struct sigaction stop {};
    stop.sa_handler = OnStopSignal;
    sigemptyset(&stop.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &stop, nullptr);
    struct sigaction fatal {};
    fatal.sa_handler = OnFatalSignal;
    sigemptyset(&fatal.sa_mask);
    fatal.sa_flags = SA_RESETHAND;
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) sigaction(sig, &fatal, nullptr);
    std::set_terminate([] {
      EmergencyOff();
      std::abort();
    });
    return true;
  }();
  (void)installed;
  return g_stop;
}

int StopSignal() { return g_stop_signal.load(std::memory_order_relaxed); }

void ArmEmergencyOff(drivers::TactorOutput* output) { g_armed.store(output); }

}  // namespace fs::firmware
