// Pulse widths from an edge log: each pulse against the nearest nominal width, pre-empted
// pulses set apart.
#include "fs/firmware/pulse_stats.h"

#include <gtest/gtest.h>

#include <vector>

namespace fs::firmware {
namespace {

using drivers::Edge;

TEST(PulseStats, MeasuresEachPulseAgainstTheNearestNominalWidth) {
  const std::vector<Edge> edges = {
      {0, 1, true},         {91'000, 1, false},   // 91 ms guidance: 1 ms off
      {500'000, 2, true},   {589'500, 2, false},  // 89.5 ms: 0.5 ms off
      {1'000'000, 0, true}, {1'041'000, 0, false},  // a 41 ms alert: 1 ms off its 40 ms
      {1'500'000, 3, true}, {1'594'000, 3, false},  // 94 ms: 4 ms off
  };
  const double nominal[] = {90.0, 40.0};
  const PulseStats st = MeasurePulses(edges, nominal);
  EXPECT_EQ(st.pulses, 4);
  EXPECT_EQ(st.preempted, 0);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 4.0);
  EXPECT_DOUBLE_EQ(st.p99_abs_error_ms, 4.0);
  EXPECT_DOUBLE_EQ(st.p50_abs_error_ms, 1.0);
  EXPECT_DOUBLE_EQ(st.median_ms, 91.0);
}

TEST(PulseStats, APulseCutShortByTheNextCueIsPreemptedNotAnError) {
  const std::vector<Edge> edges = {
      {0, 1, true}, {30'000, 1, false}, {30'000, 2, true}, {120'000, 2, false}};
  const double nominal[] = {90.0};
  const PulseStats st = MeasurePulses(edges, nominal);
  EXPECT_EQ(st.pulses, 1);
  EXPECT_EQ(st.preempted, 1);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 0.0);
}

TEST(PulseStats, APulseTheEndOfTheRunTurnedOffIsSetApart) {
  const std::vector<Edge> edges = {
      {0, 1, true}, {90'000, 1, false}, {500'000, 2, true}, {530'000, 2, false}};
  const double nominal[] = {90.0};
  const PulseStats st = MeasurePulses(edges, nominal, /*stop_us=*/529'000);
  EXPECT_EQ(st.pulses, 1);
  EXPECT_EQ(st.cut_at_stop, 1);
  EXPECT_DOUBLE_EQ(st.max_abs_error_ms, 0.0);
}

TEST(PulseStats, AnOnWithoutItsOffIsNotAPulse) {
  const std::vector<Edge> edges = {{0, 1, true}, {5'000, 2, false}};
  const double nominal[] = {90.0};
  EXPECT_EQ(MeasurePulses(edges, nominal).pulses, 0);
}

}  // namespace
}  // namespace fs::firmware
