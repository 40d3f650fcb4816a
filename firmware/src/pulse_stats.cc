#include "fs/firmware/pulse_stats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "fs/firmware/policy.h"

namespace fs::firmware {

std::array<double, 3> NominalPulseWidthsMs(const Config& config) {
  const StateParams state =
      Resolved(config.state, config.guidance.pulse_ms, config.tactors.max_on_ms);
  return {static_cast<double>(config.guidance.pulse_ms), kAlertPulseUs / 1000.0,
          static_cast<double>(state.pulse_ms)};
}

double SampleQuantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1,
                    static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

PulseStats MeasurePulses(std::span<const drivers::Edge> edges, std::span<const double> nominal_ms,
                         int64_t stop_us) {
  PulseStats st;
  std::vector<double> widths, errors;
  std::array<int64_t, kTactorCount> on_at{};
  std::array<bool, kTactorCount> on{};
  for (size_t i = 0; i < edges.size(); ++i) {
    const drivers::Edge& e = edges[i];
    if (e.line >= kTactorCount) continue;
    if (e.on) {
      on[e.line] = true;
      on_at[e.line] = e.t_us;
      continue;
    }
    if (!on[e.line]) continue;
    on[e.line] = false;
    // A pulse cut short by a new cue ends at the same instant the next one starts (the
    // scheduler's own steps always leave a gap): that is the pre-emption rule working, not
    // timing error, however close to the nominal width it was cut.
    if (i + 1 < edges.size() && edges[i + 1].on && edges[i + 1].t_us == e.t_us) {
      ++st.preempted;
      continue;
    }
    if (e.t_us >= stop_us) {
      ++st.cut_at_stop;
      continue;
    }
    const double w = static_cast<double>(e.t_us - on_at[e.line]) / 1000.0;
    double err = 1e9;
    for (double n : nominal_ms) err = std::min(err, std::abs(w - n));
    widths.push_back(w);
    errors.push_back(err);
  }
  st.pulses = static_cast<int>(widths.size());
  st.median_ms = SampleQuantile(widths, 0.5);
  st.p50_abs_error_ms = SampleQuantile(errors, 0.5);
  st.p99_abs_error_ms = SampleQuantile(errors, 0.99);
  st.max_abs_error_ms = errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end());
  return st;
}

}  // namespace fs::firmware
