// Pulse widths from an edge log: each pulse against the width its own pattern asked for (the
// scheduler's start log), pre-empted pulses and the end of the run set apart.
#include "fs/firmware/pulse_stats.h"

#include <gtest/gtest.h>

#include <vector>

#include "fs/firmware/policy.h"

namespace fs::firmware {
namespace {

using drivers::Edge;

// A pattern started at t asking `on_ms` per lit step, `length_ms` in all.
PatternStart Started(int64_t t_us, Cue cue, int on_ms, int length_ms) {
  return {t_us, static_cast<uint8_t>(cue), static_cast<uint32_t>(on_ms) * 1000,
          static_cast<uint32_t>(length_ms) * 1000};
}

TEST(PulseStats, MeasuresEachPulseAgainstTheWidthItsPatternAskedFor) {
  const std::vector<Edge> edges = {
      {0, 1, true},         {91'000, 1, false},     // 91 ms guidance: 1 ms off
      {500'000, 2, true},   {589'500, 2, false},    // 89.5 ms: 0.5 ms off
      {1'000'000, 0, true}, {1'041'000, 0, false},  // a 41 ms alert step: 1 ms off its 40 ms
      {1'500'000, 3, true}, {1'594'000, 3, false},  // 94 ms: 4 ms off
  };
  const std::vector<PatternStart> starts = {
      Started(0, Cue::kRight, 90, 90), Started(500'000, Cue::kDown, 90, 90),
      Started(1'000'000, Cue::kOutOfView, 40, 280), Started(1'500'000, Cue::kLeft, 90, 90)};
  const PulseStats st = MeasurePulses(edges, starts);
  EXPECT_EQ(st.pulses, 4);
  EXPECT_EQ(st.preempted, 0);
  EXPECT_EQ(st.unattributed, 0);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 4.0);
  EXPECT_DOUBLE_EQ(st.p99_abs_error_ms, 4.0);
  EXPECT_DOUBLE_EQ(st.p50_abs_error_ms, 1.0);
  EXPECT_DOUBLE_EQ(st.median_ms, 91.0);
}

// The width nearest among the ring's widths would call a guidance pulse cut to 40 ms a perfect
// alert; against what its own pattern asked, it is 50 ms off.
TEST(PulseStats, AGuidancePulseCutTo40MsIs50MsOffNotAPerfectAlert) {
  const std::vector<Edge> edges = {{0, 1, true}, {40'000, 1, false}};
  const std::vector<PatternStart> starts = {Started(0, Cue::kRight, 90, 90)};
  const PulseStats st = MeasurePulses(edges, starts);
  EXPECT_EQ(st.pulses, 1);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 50.0);
}

TEST(PulseStats, APulseOutsideEveryLoggedPatternIsSetApart) {
  // The start log was full: the last pattern it holds ended long before this pulse.
  const std::vector<Edge> edges = {
      {0, 1, true}, {90'000, 1, false}, {5'000'000, 2, true}, {5'090'000, 2, false}};
  const std::vector<PatternStart> starts = {Started(0, Cue::kRight, 90, 90)};
  const PulseStats st = MeasurePulses(edges, starts);
  EXPECT_EQ(st.pulses, 1);
  EXPECT_EQ(st.unattributed, 1);
  EXPECT_EQ(MeasurePulses(edges, {}).unattributed, 2);
}

TEST(PulseStats, APulseCutShortByTheNextCueIsPreemptedNotAnError) {
  const std::vector<Edge> edges = {
      {0, 1, true}, {30'000, 1, false}, {30'000, 2, true}, {120'000, 2, false}};
  const std::vector<PatternStart> starts = {Started(0, Cue::kRight, 90, 90),
                                            Started(30'000, Cue::kDown, 90, 90)};
  const PulseStats st = MeasurePulses(edges, starts);
  EXPECT_EQ(st.pulses, 1);
  EXPECT_EQ(st.preempted, 1);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 0.0);
}

TEST(PulseStats, APulseTheEndOfTheRunTurnedOffIsSetApart) {
  const std::vector<Edge> edges = {
      {0, 1, true}, {90'000, 1, false}, {500'000, 2, true}, {530'000, 2, false}};
  const std::vector<PatternStart> starts = {Started(0, Cue::kRight, 90, 90),
                                            Started(500'000, Cue::kDown, 90, 90)};
  const PulseStats st = MeasurePulses(edges, starts, /*stop_us=*/529'000);
  EXPECT_EQ(st.pulses, 1);
  EXPECT_EQ(st.cut_at_stop, 1);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 0.0);
}

TEST(PulseStats, AnOnWithoutItsOffIsNotAPulse) {
  const std::vector<Edge> edges = {{0, 1, true}, {5'000, 2, false}};
  const std::vector<PatternStart> starts = {Started(0, Cue::kRight, 90, 90)};
  EXPECT_EQ(MeasurePulses(edges, starts).pulses, 0);
}

}  // namespace
}  // namespace fs::firmware
