#include "fs/firmware/preemption.h"

#include <sys/utsname.h>

#include <fstream>

namespace fs::firmware {
namespace {

// Whether `text`, split at spaces, has the word `word` (or, with prefix, a word starting so).
bool HasWord(std::string_view text, std::string_view word, bool prefix = false) {
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find_first_of(" \t\n", start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view token = text.substr(start, end - start);
    if (prefix ? token.starts_with(word) : token == word) return true;
    start = end + 1;
  }
  return false;
}

constexpr std::string_view kWhy =
    ": a busy kernel thread can then hold a 90 ms pulse on for hundreds of ms (up to 480 ms "
    "measured on the emulated board)";

}  // namespace

std::string PreemptionWarning(std::string_view uname_version, std::string_view cmdline) {
  if (HasWord(uname_version, "PREEMPT_RT") || HasWord(uname_version, "PREEMPT")) return "";
  if (HasWord(uname_version, "PREEMPT_DYNAMIC")) {
    if (HasWord(cmdline, "preempt=full")) return "";
    const std::string asked = HasWord(cmdline, "preempt=", true)
                                  ? "its command line asks for another preempt= than full"
                                  : "its command line has no preempt=full";
    return "the kernel preempts its own threads only where they yield (PREEMPT_DYNAMIC, and " +
           asked + ")" + std::string(kWhy) +
           "; add preempt=full to the kernel command line (/boot/firmware/cmdline.txt on "
           "Raspberry Pi OS) and reboot";
  }
  return "the kernel was built without preemption (no PREEMPT in `uname -v`)" + std::string(kWhy) +
         "; use a kernel built with CONFIG_PREEMPT (`uname -v` says PREEMPT), or with "
         "PREEMPT_DYNAMIC and booted with preempt=full";
}

std::string RunningKernelPreemptionWarning() {
  utsname names{};
  if (uname(&names) != 0) return "";
  std::ifstream file("/proc/cmdline");
  if (!file) return "";
  std::string cmdline;  // one line
  std::getline(file, cmdline);
  return PreemptionWarning(names.version, cmdline);
}

}  // namespace fs::firmware
