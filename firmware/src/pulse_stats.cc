#include "fs/firmware/pulse_stats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace fs::firmware {

double SampleQuantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1,
                    static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

PulseStats MeasurePulses(std::span<const drivers::Edge> edges, std::span<const PatternStart> starts,
                         int64_t stop_us) {
  constexpr int64_t kSlackUs = 34'000;  // a frame period: the tactor thread may wake late
  PulseStats st;
  std::vector<double> widths, errors;
  std::array<int64_t, kTactorCount> on_at{};
  std::array<int64_t, kTactorCount> asked_us{};  // -1: the pulse belongs to no logged pattern
  std::array<bool, kTactorCount> on{};
  size_t next_start = 0;
  const PatternStart* current = nullptr;
  for (size_t i = 0; i < edges.size(); ++i) {
    const drivers::Edge& e = edges[i];
    if (e.line >= kTactorCount) continue;
    if (e.on) {
      while (next_start < starts.size() && starts[next_start].t_us <= e.t_us) {
        current = &starts[next_start++];
      }
      on[e.line] = true;
      on_at[e.line] = e.t_us;
      const bool inside = current != nullptr && current->on_us > 0 &&
                          e.t_us <= current->t_us + current->duration_us + kSlackUs;
      asked_us[e.line] = inside ? static_cast<int64_t>(current->on_us) : int64_t{-1};
      continue;
    }
    if (!on[e.line]) continue;
    on[e.line] = false;
    // A pulse cut short by a new cue ends at the same instant the next one starts (the
    // scheduler's own steps always leave a gap): that is the pre-emption rule working, not
    // timing error, however close to the width asked for it was cut.
    if (i + 1 < edges.size() && edges[i + 1].on && edges[i + 1].t_us == e.t_us) {
      ++st.preempted;
      continue;
    }
    if (e.t_us >= stop_us) {
      ++st.cut_at_stop;
      continue;
    }
    if (asked_us[e.line] < 0) {
      ++st.unattributed;
      continue;
    }
    const double w = static_cast<double>(e.t_us - on_at[e.line]) / 1000.0;
    widths.push_back(w);
    errors.push_back(std::abs(w - static_cast<double>(asked_us[e.line]) / 1000.0));
  }
  st.pulses = static_cast<int>(widths.size());
  st.median_ms = SampleQuantile(widths, 0.5);
  st.p50_abs_error_ms = SampleQuantile(errors, 0.5);
  st.p99_abs_error_ms = SampleQuantile(errors, 0.99);
  st.max_abs_error_ms = errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end());
  return st;
}

}  // namespace fs::firmware
