// Learning the target's colour from a point: on a real photo with drawn fruit, the learnt range
// takes the fruit it was shown and leaves a red thing of another shade; the refusals.
#include "fs/vision/colour_learn.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <vector>

#include "support/test_images.h"

namespace fs::vision {
namespace {

using testing::LoadRealBgr;
using testing::RealPhotoPaths;

// A shaded disc: darker towards the lower right, as a lit fruit is.
void DrawFruit(cv::Mat& img, cv::Point centre, int radius, cv::Scalar bgr) {
  for (int r = radius; r > 0; --r) {
    const double shade = 0.6 + 0.4 * r / radius;
    const cv::Point c = centre + cv::Point((radius - r) / 3, (radius - r) / 3);
    cv::circle(img, c, r, bgr * shade, cv::FILLED);
  }
}

// Share of the disc's chroma samples (2x2 blocks) inside the learnt range.
double ShareInside(const testing::I420Frame& f, const LearntColour& c, cv::Point centre,
                   int radius) {
  int in = 0, all = 0;
  const YuvView& v = f.view;
  for (int j = 0; j < v.ChromaHeight(); ++j) {
    for (int i = 0; i < v.ChromaWidth(); ++i) {
      const int x = 2 * i, y = 2 * j;
      if ((x - centre.x) * (x - centre.x) + (y - centre.y) * (y - centre.y) > radius * radius)
        continue;
      ++all;
      const uint8_t yy = v.y.Row(y)[x], u = v.u[j * v.chroma_stride + i],
                    w = v.v[j * v.chroma_stride + i];
      in += yy >= c.y_min && yy <= c.y_max && u >= c.u_min && u <= c.u_max && w >= c.v_min &&
            w <= c.v_max;
    }
  }
  return all == 0 ? 0 : static_cast<double>(in) / all;
}

struct Learner {
  std::vector<std::byte> scratch = std::vector<std::byte>(ColourLearnBytesNeeded(640, 480));
  LearntColour Learn(const testing::I420Frame& f, Point at, ColourLearnParams p = {}) {
    return LearnColour(f.view, at, p, scratch);
  }
};

const cv::Scalar kDarkCherry(30, 20, 90);  // dark red: fails the default v_min of 165
const cv::Scalar kTomato(40, 70, 230);     // a brighter, more orange red

TEST(ColourLearn, TheLearntRangeTakesTheFruitShownAndLeavesARedThingOfAnotherShade) {
  cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
  DrawFruit(img, {200, 240}, 28, kDarkCherry);
  DrawFruit(img, {470, 250}, 32, kTomato);
  const testing::I420Frame f = testing::ToI420(img);
  Learner l;
  const LearntColour c = l.Learn(f, {200, 240});
  ASSERT_TRUE(c.ok()) << Describe(c.error);
  EXPECT_GT(ShareInside(f, c, {200, 240}, 24), 0.95);
  EXPECT_LT(ShareInside(f, c, {470, 250}, 28), 0.05);
  EXPECT_NEAR(c.area, 3.14159 * 28 * 28, 0.25 * 3.14159 * 28 * 28);
  // Shown the tomato instead, the range is the tomato's.
  const LearntColour t = l.Learn(f, {470, 250});
  ASSERT_TRUE(t.ok());
  EXPECT_GT(ShareInside(f, t, {470, 250}, 28), 0.95);
  EXPECT_LT(ShareInside(f, t, {200, 240}, 24), 0.05);
  // The default broad red takes the tomato and not the dark cherry: the case calibration is for.
  const TargetParams broad;
  LearntColour as_default;
  as_default.y_min = broad.y_min, as_default.y_max = broad.y_max;
  as_default.u_min = broad.u_min, as_default.u_max = broad.u_max;
  as_default.v_min = broad.v_min, as_default.v_max = broad.v_max;
  EXPECT_LT(ShareInside(f, as_default, {200, 240}, 24), 0.2);
  EXPECT_GT(ShareInside(f, as_default, {470, 250}, 28), 0.9);
  // ApplyTo sets the six bounds and nothing else.
  TargetParams p;
  p.min_area = 77;
  c.ApplyTo(p);
  EXPECT_EQ(p.v_min, c.v_min);
  EXPECT_EQ(p.u_max, c.u_max);
  EXPECT_EQ(p.min_area, 77);
}

TEST(ColourLearn, AGreyPointATinySpeckAndAColourThatRunsIntoTheTableAreRefused) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::circle(img, {100, 100}, 3, kTomato, cv::FILLED);              // a speck
  cv::rectangle(img, {300, 200}, {639, 479}, kTomato, cv::FILLED);  // a red tablecloth
  const testing::I420Frame f = testing::ToI420(img);
  Learner l;
  EXPECT_EQ(l.Learn(f, {50, 400}).error, ColourLearnError::kGrey);
  EXPECT_EQ(l.Learn(f, {100, 100}).error, ColourLearnError::kTooSmall);
  EXPECT_EQ(l.Learn(f, {400, 300}).error, ColourLearnError::kTooBig);
  EXPECT_EQ(l.Learn(f, {640, 10}).error, ColourLearnError::kOutside);
  EXPECT_EQ(l.Learn(f, {-1, 10}).error, ColourLearnError::kOutside);
  std::vector<std::byte> small(100);
  EXPECT_EQ(LearnColour(f.view, {400, 300}, {}, small).error, ColourLearnError::kScratch);
}

// Only what is joined to the point is learnt: the same colour elsewhere is reported, not taken
// into the region, so the person fitting the ring sees the range would catch it.
TEST(ColourLearn, TheSameColourElsewhereIsCountedNotLearnt) {
  cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
  DrawFruit(img, {200, 240}, 28, kDarkCherry);
  cv::circle(img, {500, 120}, 20, kDarkCherry, cv::FILLED);
  const testing::I420Frame f = testing::ToI420(img);
  Learner l;
  const LearntColour c = l.Learn(f, {200, 240});
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c.area, 3.14159 * 28 * 28, 0.25 * 3.14159 * 28 * 28);
  EXPECT_GT(c.elsewhere, 0.8 * 3.14159 * 20 * 20);
}

}  // namespace
}  // namespace fs::vision
