// Fixed-storage timing statistics for the hot path: recording is a few integer operations and
// never allocates, however many frames are recorded.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>

namespace fs::firmware {

// Log-linear histogram of durations in nanoseconds: 64 sub-buckets per power of two, so any
// percentile is exact to within 1/64 (1.6 %) from 64 ns to 2^46 ns (70 s). Longer durations share
// the last bucket, whose quantile is the largest duration recorded (never an underestimate).
class LatencyHistogram {
 public:
  void Record(int64_t ns) {
    if (ns < 0) ns = 0;
    ++counts_[Bucket(static_cast<uint64_t>(ns))];
    if (total_ == 0 || ns < min_) min_ = ns;
    ++total_;
    if (ns > max_) max_ = ns;
  }

  uint64_t count() const { return total_; }
  int64_t max() const { return max_; }

  // The q-quantile (0..1) in ns: the upper edge of the bucket that holds it; 0 when empty.
  int64_t Quantile(double q) const {
    if (total_ == 0) return 0;
    const uint64_t rank = static_cast<uint64_t>(q * static_cast<double>(total_ - 1)) + 1;
    uint64_t seen = 0;
    for (size_t b = 0; b < counts_.size(); ++b) {
      seen += counts_[b];
      if (seen >= rank) {
        if (b == counts_.size() - 1) return max_;  // the overflow bucket has no upper edge
        const int64_t upper = UpperEdge(b);
        return upper < max_ ? upper : max_;
      }
    }
    return max_;
  }

  // The q-quantile as a figure to report: the middle of the bucket that holds it (off by at most
  // half a bucket, 1/128 of the value, where Quantile() is off by up to a whole one), kept within
  // the smallest and largest durations recorded; 0 when empty.
  int64_t Estimate(double q) const {
    if (total_ == 0) return 0;
    const size_t b = Bucket(static_cast<uint64_t>(Quantile(q)));
    const int64_t lower = b == 0 ? 0 : UpperEdge(b - 1) + 1;
    return std::clamp(lower + (UpperEdge(b) - lower) / 2, min_, max_);
  }

  void Reset() {
    counts_.fill(0);
    total_ = 0;
    min_ = 0;
    max_ = 0;
  }

 private:
  static constexpr int kSubBits = 6;
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kOctaves = 41;

  static size_t Bucket(uint64_t v) {
    if (v < kSub) return static_cast<size_t>(v);
    const int octave = std::bit_width(v) - kSubBits;  // >= 1
    if (octave >= kOctaves) return kSub * kOctaves - 1;
    const uint64_t sub = (v >> (octave - 1)) - kSub;  // 0..kSub-1
    return static_cast<size_t>(octave * kSub + static_cast<int>(sub));
  }
  static int64_t UpperEdge(size_t bucket) {
    const int octave = static_cast<int>(bucket) / kSub;
    const int sub = static_cast<int>(bucket) % kSub;
    if (octave == 0) return sub;
    return ((int64_t{kSub} + sub + 1) << (octave - 1)) - 1;
  }

  std::array<uint64_t, kSub * kOctaves> counts_{};
  uint64_t total_ = 0;
  int64_t min_ = 0;
  int64_t max_ = 0;
};

}  // namespace fs::firmware
