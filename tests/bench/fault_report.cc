// The fault report: every fault of tests/support/fault_rig.h injected into the real loop at the
// camera's rate (30 fps by default), while a tactor line is on, several times each. Prints one
// Markdown table: how long until every line was off, how long until guidance came back, what the
// loop reported. Real clock, so the figures depend on the machine and its load; fs_fault_test
// checks the behaviour.
//
//   fs_fault_report [repeats=5] [fps=30]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fs/firmware/pulse_stats.h"
#include "support/fault_rig.h"

namespace {

using fs::testing::Fault;
using fs::testing::FaultResult;

double Ms(int64_t us) { return static_cast<double>(us) / 1000.0; }

std::string Range(std::vector<double> v) {
  if (v.empty()) return "-";
  std::sort(v.begin(), v.end());
  char text[64];
  std::snprintf(text, sizeof text, "%.1f / %.1f / %.1f", v.front(), v[v.size() / 2], v.back());
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const double fps = argc > 2 ? std::max(5.0, std::atof(argv[2])) : 30.0;
  std::printf("Faults injected into the loop at %.0f fps (frame period %.1f ms), %d runs each, "
              "while a line was on. Times in ms, min / median / max.\n\n",
              fps, 1000.0 / fps, repeats);
  std::printf("| fault | survived | line on at onset | onset to all off | fault end to all off "
              "| fault end to guidance | pulses in the fault, max width error | reported |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  int total = 0;
  int survived = 0;
  for (Fault fault : fs::testing::AllFaults()) {
    std::vector<double> to_off, end_to_off, back;
    int pulses_in_fault = 0;
    double max_error_ms = 0;
    int ok = 0;
    int line_on = 0;
    std::string reported;
    for (int i = 0; i < repeats; ++i) {
      const FaultResult r = fs::testing::RunFault(fault, {.fps = fps});
      ++total;
      // Survived: the run ended cleanly, never two lines at once, all off at the end, and
      // guidance came back after the fault.
      const bool good = r.status.ok() && r.max_lines_on <= 1 && r.lines_on_at_end == 0 &&
                        r.all_off_us >= 0 && r.first_on_after_us >= 0;
      ok += good;
      line_on += r.line_on_at_onset;
      if (r.all_off_us >= 0 && r.onset_us >= 0) to_off.push_back(Ms(r.all_off_us - r.onset_us));
      if (r.all_off_us >= 0 && r.fault_end_us >= 0) {
        end_to_off.push_back(Ms(std::max<int64_t>(0, r.all_off_us - r.fault_end_us)));
      }
      if (r.first_on_after_us >= 0 && r.fault_end_us >= 0) {
        back.push_back(Ms(r.first_on_after_us - r.fault_end_us));
      }
      if (reported.empty() && !r.faults.empty()) reported = r.faults[0];
      // Pulses that started and ended inside the fault (the storm's must keep their width).
      std::vector<fs::drivers::Edge> inside;
      for (const fs::drivers::Edge& e : r.edges) {
        if (r.onset_us >= 0 && e.t_us > r.onset_us && r.fault_end_us >= 0 && e.t_us < r.fault_end_us) {
          inside.push_back(e);
        }
      }
      const fs::firmware::PulseStats p = fs::firmware::MeasurePulses(inside, r.starts);
      pulses_in_fault += p.pulses;
      max_error_ms = std::max(max_error_ms, p.max_abs_error_ms);
    }
    survived += ok;
    char pulses[64] = "none";
    if (pulses_in_fault > 0) {
      std::snprintf(pulses, sizeof pulses, "%d, %.2f ms", pulses_in_fault, max_error_ms);
    }
    std::printf("| %s | %d/%d | %d/%d | %s | %s | %s | %s | %s |\n", fs::testing::FaultName(fault),
                ok, repeats, line_on, repeats, Range(to_off).c_str(), Range(end_to_off).c_str(),
                Range(back).c_str(), pulses, reported.empty() ? "(counted only)" : reported.c_str());
    std::fflush(stdout);
  }
  std::printf("\n%d faults injected, %d survived.\n", total, survived);
  return survived == total ? 0 : 1;
}
