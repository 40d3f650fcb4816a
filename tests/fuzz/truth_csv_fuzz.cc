// libFuzzer target: a ground-truth CSV (the clip generator's format) through ReadTruthText, the
// reader ReadTruth uses after opening the file, then the comparisons --truth runs on its rows.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "fs/bench/truth.h"

namespace {

// Records that exercise every branch of the comparisons: tips seen, held and absent, targets
// found and not, every motion verdict.
std::vector<fs::firmware::FrameRecord> Records(size_t count) {
  using fs::firmware::Motion;
  constexpr Motion kMotions[] = {Motion::kNone,     Motion::kMiss,      Motion::kBump,
                                 Motion::kRollLeft, Motion::kRollRight, Motion::kUnsure};
  std::vector<fs::firmware::FrameRecord> records(count);
  for (size_t i = 0; i < count; ++i) {
    fs::firmware::FrameRecord& r = records[i];
    r.frame = static_cast<int32_t>(i);
    r.tool = static_cast<fs::vision::ToolState>(i % 3);
    r.tip = {static_cast<int>(i % 640), static_cast<int>(i % 480)};
    r.target = i % 2 == 0;
    r.target_x = static_cast<float>(i % 640);
    r.target_y = static_cast<float>(i % 480);
    r.motion = kMotions[i % 5];
  }
  return records;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<fs::bench::TruthRow> rows;
  if (!fs::bench::ReadTruthText(text, "fuzz.csv", rows).ok()) return 0;
  // The reader takes finite numbers only: whatever it returns is safe to compare with.
  for (const fs::bench::TruthRow& r : rows) {
    if (!std::isfinite(r.tip_x) || !std::isfinite(r.tip_y) || !std::isfinite(r.target_x) ||
        !std::isfinite(r.target_y) || !std::isfinite(r.target_area) ||
        !std::isfinite(r.motion_px)) {
      std::abort();
    }
  }
  const fs::bench::TruthComparison c =
      fs::bench::CompareWithTruth(Records(rows.size()), rows, /*warmup=*/1);
  if (c.err_px.size() != rows.size() || c.tip.detected > c.tip.frames ||
      c.motion.correct > c.motion.events) {
    std::abort();
  }
  return 0;
}
