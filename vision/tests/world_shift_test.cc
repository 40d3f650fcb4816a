// The world's shift near a point, on real photos moved by known amounts, against OpenCV's phase
// correlation; and what it must refuse to answer (plain or repeating world, a shift too large).
#include "fs/vision/world_shift.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "support/test_images.h"

namespace fs::vision {
namespace {

using fs::testing::LoadRealGray;
using fs::testing::RealPhotoPaths;
using fs::testing::View;

// `src` moved by (dx, dy) with bilinear interpolation: what was at q is at q + (dx, dy).
cv::Mat Moved(const cv::Mat& src, double dx, double dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(src, out, m, src.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

constexpr Point kCentre{320, 240};

TEST(WorldShift, FindsAKnownShiftOfARealPhotoAsWellAsOpenCvsPhaseCorrelation) {
  const std::vector<std::string> photos = RealPhotoPaths();
  ASSERT_FALSE(photos.empty());
  const double shifts[][2] = {{0, 0},     {3.25, -1.5},  {-7.5, 4.75}, {11, 0.5},
                              {-0.4, 17}, {18.3, -17.6}, {-14.2, -9.8}};
  int compared = 0;
  double ours = 0, theirs = 0;  // summed errors (px)
  for (size_t p = 0; p < photos.size() && p < 4; ++p) {
    const cv::Mat then = LoadRealGray(photos[p], {640, 480});
    for (const auto& s : shifts) {
      const cv::Mat now = Moved(then, s[0], s[1]);
      const WorldShift w = MeasureWorldShift(View(then), View(now), nullptr, kCentre, 20, {});
      ASSERT_TRUE(w.known) << photos[p] << " shift " << s[0] << "," << s[1];
      EXPECT_NEAR(w.dx, s[0], 0.35) << photos[p];
      EXPECT_NEAR(w.dy, s[1], 0.35) << photos[p];
      // The same square through OpenCV (Hanning-windowed phase correlation).
      const cv::Rect box(kCentre.x - 64, kCentre.y - 64, 128, 128);
      cv::Mat a, b, window;
      then(box).convertTo(a, CV_64F);
      now(box).convertTo(b, CV_64F);
      cv::createHanningWindow(window, a.size(), CV_64F);
      const cv::Point2d ref = cv::phaseCorrelate(a, b, window);
      ours += std::hypot(w.dx - s[0], w.dy - s[1]);
      theirs += std::hypot(ref.x - s[0], ref.y - s[1]);
      ++compared;
    }
  }
  ASSERT_GT(compared, 0);
  // Differentially: on average at least as close to the truth as OpenCV's answer.
  EXPECT_LE(ours / compared, theirs / compared) << "OpenCV " << theirs / compared;
}

TEST(WorldShift, ATargetMovingItsOwnWayAtTheCentreIsLeftOut) {
  const std::vector<std::string> photos = RealPhotoPaths();
  // A faint real world, and a ball with a bold checked skin covering 40 % of the square: it
  // rolls 9 px right while the world moves (6, -4). Counted, the ball would win the match.
  cv::Mat world;
  LoadRealGray(photos.front(), {640, 480}).convertTo(world, CV_8U, 0.4, 70);
  cv::Mat skin(480, 640, CV_8U);
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) skin.at<uint8_t>(y, x) = (x / 7 + y / 5) % 2 ? 250 : 10;
  }
  const auto with_ball = [&](const cv::Mat& under, int dx, int dy) {
    cv::Mat out = under.clone();
    cv::Mat disc = cv::Mat::zeros(under.size(), CV_8U);
    cv::circle(disc, {kCentre.x + dx, kCentre.y + dy}, 46, 1, cv::FILLED);
    Moved(skin, dx, dy).copyTo(out, disc);
    return out;
  };
  const cv::Mat then = with_ball(world, 0, 0);
  const cv::Mat now = with_ball(Moved(world, 6, -4), 9, 2);
  const WorldShift w = MeasureWorldShift(View(then), View(now), nullptr, kCentre, 56, {});
  ASSERT_TRUE(w.known);
  EXPECT_NEAR(w.dx, 6, 0.5);
  EXPECT_NEAR(w.dy, -4, 0.5);
}

TEST(WorldShift, PixelsTheSkipMaskMarksDoNotVote) {
  const cv::Mat world = LoadRealGray(RealPhotoPaths().back(), {640, 480});
  cv::Mat then = world.clone();
  cv::Mat now = Moved(world, -8, 5);
  // A textured tool over most of the square that rides with the camera: it stays put.
  const cv::Rect tool(kCentre.x - 64, kCentre.y - 10, 128, 74);
  cv::Mat stripes(tool.size(), CV_8U);
  for (int y = 0; y < stripes.rows; ++y) {
    for (int x = 0; x < stripes.cols; ++x)
      stripes.at<uint8_t>(y, x) = ((x / 5 + y / 7) % 2) * 150 + 50;
  }
  stripes.copyTo(then(tool));
  stripes.copyTo(now(tool));
  cv::Mat marked = cv::Mat::zeros(480, 640, CV_8U);
  marked(tool).setTo(1);
  const fs::testing::OwnedBits skip = fs::testing::Pack(marked);
  const WorldShift w = MeasureWorldShift(View(then), View(now), &skip.image, kCentre, 0, {});
  ASSERT_TRUE(w.known);
  EXPECT_NEAR(w.dx, -8, 0.5);
  EXPECT_NEAR(w.dy, 5, 0.5);
}

TEST(WorldShift, PlainWorldIsUnknownNotStill) {
  cv::Mat plain(480, 640, CV_8U, cv::Scalar(180));
  cv::RNG rng(7);
  cv::Mat noise(plain.size(), CV_8U);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 4);  // sensor noise on a white plate
  plain += noise;
  const cv::Mat now = Moved(plain, 5, 5);
  const WorldShift w = MeasureWorldShift(View(plain), View(now), nullptr, kCentre, 20, {});
  EXPECT_FALSE(w.known);
}

TEST(WorldShift, AWorldThatRepeatsIsUnknown) {
  // Slats 8 px apart, each row its own shade: moved (2, 3), the slats match as well at (-6, 3),
  // (10, 3) and (-22, 3), and only the rows say which way is down.
  cv::RNG rng(11);
  cv::Mat slats(480, 640, CV_8U);
  for (int y = 0; y < 480; ++y) {
    const int shade = rng.uniform(0, 50);
    for (int x = 0; x < 640; ++x) {
      slats.at<uint8_t>(y, x) = static_cast<uint8_t>(x % 8 < 4 ? 60 + shade : 200 - shade);
    }
  }
  const cv::Mat now = Moved(slats, 2, 3);
  const WorldShift w = MeasureWorldShift(View(slats), View(now), nullptr, kCentre, 20, {});
  EXPECT_FALSE(w.known) << w.dx << "," << w.dy;
}

TEST(WorldShift, AFewTexturedPixelsAreNotEnough) {
  cv::Mat plate(480, 640, CV_8U, cv::Scalar(200));
  cv::circle(plate, {kCentre.x + 40, kCentre.y - 30}, 3, 60, cv::FILLED);  // one crumb
  const cv::Mat now = Moved(plate, 4, 3);
  const WorldShift w = MeasureWorldShift(View(plate), View(now), nullptr, kCentre, 20, {});
  EXPECT_FALSE(w.known) << w.samples << " samples";
}

TEST(WorldShift, AShiftBeyondTheSearchIsUnknownNotShortened) {
  const cv::Mat then = LoadRealGray(RealPhotoPaths().front(), {640, 480});
  const cv::Mat now = Moved(then, 21.5, -3);  // just past the 20 px searched
  WorldShiftParams params;
  params.max_px = 20;
  const WorldShift w = MeasureWorldShift(View(then), View(now), nullptr, kCentre, 20, params);
  EXPECT_FALSE(w.known) << w.dx << "," << w.dy;
}

}  // namespace
}  // namespace fs::vision
