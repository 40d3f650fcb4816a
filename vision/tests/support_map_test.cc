// The long-term support map: what the opened mask covered on most recent moving frames stays;
// what passed through for a few frames is cleared.
#include "fs/vision/support_map.h"

#include <gtest/gtest.h>

#include <vector>

namespace fs::vision {
namespace {

constexpr int kW = 128;
constexpr int kH = 64;

struct Mask {
  std::vector<uint64_t> words = std::vector<uint64_t>(BitImage::WordsPerRow(kW) * kH, 0);
  BitImage image{words.data(), kW, kH, BitImage::WordsPerRow(kW)};
  void Fill(int x0, int y0, int x1, int y1) {  // [x0, x1) x [y0, y1)
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) image.Row(y)[x >> 6] |= uint64_t{1} << (x & 63);
    }
  }
  int Count() const {
    int n = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) n += image.Get(x, y);
    }
    return n;
  }
};

struct Map {
  std::vector<std::byte> memory = std::vector<std::byte>(SupportMap::BytesNeeded(kW, kH));
  SupportMap map;
  Map() {
    Arena arena(memory);
    EXPECT_EQ(map.Init(kW, kH, arena), InitError::kNone);
  }
};

Mask Tool() {  // a tool along the bottom right: always covered
  Mask m;
  m.Fill(80, 40, 128, 64);
  return m;
}

TEST(SupportMap, KeepsWhatIsCoveredOnEveryFrameAndClearsWhatPassedForAFew) {
  Map s;
  for (int i = 0; i < 200; ++i) {
    Mask m = Tool();
    if (i >= 190) m.Fill(0, 0, 64, 32);  // a plain region stationary for the last ten frames
    s.map.Update(m.image);
  }
  Mask probe = Tool();
  probe.Fill(0, 0, 64, 32);
  s.map.Apply(probe.image);
  EXPECT_EQ(probe.Count(), 48 * 24) << "only the tool's pixels are left";
  EXPECT_GE(s.map.SupportAt(100, 50), SupportMap::kSupported);
  EXPECT_LT(s.map.SupportAt(10, 10), SupportMap::kSupported);
}

TEST(SupportMap, ACellNeedsMoreThanAFewPixels) {
  Map s;
  for (int i = 0; i < 100; ++i) {
    Mask m;
    m.Fill(0, 0, 2, 2);  // 4 px of cell (0, 0): a speck, not a part
    m.Fill(16, 0, 19, 8);  // a 3 px wide tine through cell (2, 0): 24 px
    s.map.Update(m.image);
  }
  EXPECT_LT(s.map.SupportAt(0, 0), SupportMap::kSupported);
  EXPECT_GE(s.map.SupportAt(16, 0), SupportMap::kSupported);
}

TEST(SupportMap, ForgetsACellTheToolLeft) {
  Map s;
  for (int i = 0; i < 100; ++i) s.map.Update(Tool().image);
  Mask empty;
  for (int i = 0; i < 2 * SupportMap::kTauFrames; ++i) s.map.Update(empty.image);
  EXPECT_LT(s.map.SupportAt(100, 50), SupportMap::kSupported);
}

TEST(SupportMap, ResetForgetsEverything) {
  Map s;
  for (int i = 0; i < 10; ++i) s.map.Update(Tool().image);
  s.map.Reset();
  EXPECT_EQ(s.map.frames(), 0);
  EXPECT_EQ(s.map.SupportAt(100, 50), 0);
}

}  // namespace
}  // namespace fs::vision
