// The loop's fixed-storage timing histogram against sorting the same samples (the oracle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "fs/firmware/stats.h"

namespace fs::firmware {
namespace {

// The quantile as the histogram defines its rank: the ceil-free rank q * (n - 1) + 1, 1-based.
int64_t SortedQuantile(std::vector<int64_t> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
  return v[rank];
}

// 20 000 lognormal durations (~160 us median, a long tail) recorded into `h`; returned as well,
// for the sorted oracle.
template <class Rng>
std::vector<int64_t> RecordLognormal(Rng rng, LatencyHistogram& h) {
  std::lognormal_distribution<double> dist(12.0, 1.5);
  std::vector<int64_t> samples;
  for (int i = 0; i < 20'000; ++i) {
    const auto ns = static_cast<int64_t>(dist(rng));
    samples.push_back(ns);
    h.Record(ns);
  }
  return samples;
}

TEST(LatencyHistogram, EmptyReportsZero) {
  const LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.Quantile(0.5), 0);
  EXPECT_EQ(h.max(), 0);
}

TEST(LatencyHistogram, SmallDurationsAreExact) {
  LatencyHistogram h;
  for (int64_t ns : {5, 1, 63, 7, 7}) h.Record(ns);
  EXPECT_EQ(h.count(), 5u);
  EXPECT_EQ(h.Quantile(0.0), 1);
  EXPECT_EQ(h.Quantile(0.5), 7);
  EXPECT_EQ(h.Quantile(1.0), 63);
  EXPECT_EQ(h.max(), 63);
}

TEST(LatencyHistogram, QuantilesAreWithinOneSixtyFourthOfTheSortedSamples) {
  LatencyHistogram h;
  const std::vector<int64_t> samples = RecordLognormal(std::mt19937_64(7), h);
  for (double q : {0.0, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const int64_t want = SortedQuantile(samples, q);
    const int64_t got = h.Quantile(q);
    // The bucket's upper edge: never below the sample, at most 1/64 above it.
    EXPECT_GE(got, want) << "q " << q;
    EXPECT_LE(static_cast<double>(got), static_cast<double>(want) * (1.0 + 1.0 / 64) + 1)
        << "q " << q;
  }
  EXPECT_EQ(h.max(), *std::max_element(samples.begin(), samples.end()));
  EXPECT_EQ(h.Quantile(1.0), h.max());
}

// The figure a summary reports: the bucket's middle, so half a bucket off at most (1/128), not a
// whole one; and never outside the durations recorded.
TEST(LatencyHistogram, EstimatesAreWithinHalfABucketOfTheSortedSamples) {
  LatencyHistogram h;
  const std::vector<int64_t> samples = RecordLognormal(std::mt19937(11), h);
  for (double q : {0.0, 0.1, 0.5, 0.9, 0.99}) {
    const double want = static_cast<double>(SortedQuantile(samples, q));
    const double got = static_cast<double>(h.Estimate(q));
    EXPECT_LE(std::abs(got - want), want / 128 + 1) << "q " << q;
  }
  EXPECT_EQ(h.Estimate(0.0), *std::min_element(samples.begin(), samples.end()));
  EXPECT_EQ(h.Estimate(1.0), h.max());
}

TEST(LatencyHistogram, AnEstimateOfOneRepeatedDurationIsThatDuration) {
  // A 30 fps frame period, whose bucket's upper edge is 33.554431 ms.
  LatencyHistogram h;
  for (int i = 0; i < 100; ++i) h.Record(33'333'333);
  EXPECT_EQ(h.Quantile(0.5), 33'333'333);  // clamped to the max already
  EXPECT_EQ(h.Estimate(0.5), 33'333'333);
  h.Record(34'000'000);  // one late frame: the median's bucket edge is no longer the max
  EXPECT_EQ(h.Quantile(0.5), 33'554'431);
  EXPECT_NEAR(static_cast<double>(h.Estimate(0.5)), 33'333'333.0, 33'333'333.0 / 128);
}

TEST(LatencyHistogram, NegativeAndHugeDurationsStayInRange) {
  LatencyHistogram h;
  h.Record(-5);                // a clock that stepped back counts as 0
  h.Record(int64_t{1} << 50);  // beyond the last octave: the last bucket, max kept exactly
  EXPECT_EQ(h.count(), 2u);
  EXPECT_EQ(h.Quantile(0.0), 0);
  EXPECT_EQ(h.Quantile(1.0), int64_t{1} << 50);
}

TEST(LatencyHistogram, ResetForgetsEverything) {
  LatencyHistogram h;
  h.Record(1000);
  h.Reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.max(), 0);
  EXPECT_EQ(h.Quantile(0.5), 0);
}

}  // namespace
}  // namespace fs::firmware
