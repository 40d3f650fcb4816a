// The exposure compensator: it measures the gain on the tool's pixels, not on the world's.
#include "fs/vision/exposure.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <vector>

#include "support/test_images.h"

namespace fs::vision {
namespace {

struct Rig {
  std::vector<std::byte> memory;
  Arena arena;
  MeanWindow window;
  ExposureCompensator exposure;
  std::vector<uint64_t> bits = std::vector<uint64_t>(10 * 480);
  BitImage stationary{bits.data(), 640, 480, 10};
  Rig()
      : memory(MeanWindow::BytesNeeded(640, 480, 10) + ExposureCompensator::BytesNeeded(640, 480)),
        arena(memory) {
    EXPECT_EQ(window.Init(640, 480, 10, arena), InitError::kNone);
    EXPECT_EQ(exposure.Init(640, 480, arena), InitError::kNone);
  }
};

// A checkerboard that jumps a square each frame (the world), with a grey tool patch that stays.
cv::Mat Frame(int f, double gain) {
  cv::Mat m(480, 640, CV_8U);
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) m.at<uint8_t>(y, x) = ((x + 37 * f) / 40 + y / 40) % 2 ? 200 : 60;
  }
  cv::rectangle(m, {400, 300}, {639, 479}, 140, cv::FILLED);
  cv::Mat out;
  m.convertTo(out, CV_8U, gain);
  return out;
}

TEST(ExposureCompensator, MeasuresTheGainOnTheToolAndDividesItOut) {
  Rig r;
  cv::Mat tool = cv::Mat::zeros(480, 640, CV_8U);
  cv::rectangle(tool, {410, 310}, {639, 479}, 1, cv::FILLED);
  const testing::OwnedBits mask = testing::Pack(tool);
  for (int f = 0; f < 10; ++f) {
    const cv::Mat frame = Frame(f, 1.0);
    const ImageView in = r.exposure.Apply(testing::View(frame), r.window, &mask.image);
    EXPECT_DOUBLE_EQ(r.exposure.gain(), 1.0) << f;  // a steady exposure is left alone
    EXPECT_EQ(in.data, frame.data);
    r.window.PushAndMask(in, 13, r.stationary);
  }
  const cv::Mat brighter = Frame(10, 1.2);
  const ImageView in = r.exposure.Apply(testing::View(brighter), r.window, &mask.image);
  EXPECT_NEAR(r.exposure.gain(), 1.2, 0.01);
  EXPECT_NE(in.data, brighter.data);
  EXPECT_NEAR(in.Row(400)[500], 140, 1);  // the tool's grey back where it was
  EXPECT_EQ(r.exposure.corrected(), 1);
  // Without a tool mask there is no estimate: the checkerboard alone would say 200 / 130.
  EXPECT_DOUBLE_EQ(
      (r.exposure.Apply(testing::View(brighter), r.window, nullptr), r.exposure.gain()), 1.0);
}

}  // namespace
}  // namespace fs::vision
