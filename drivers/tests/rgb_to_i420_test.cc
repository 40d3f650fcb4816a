// The libcamera module's packed RGB to I420 conversion (drivers/src/rgb_to_i420.h), checked
// against OpenCV's cvtColor(COLOR_BGR2YUV_I420) on real photos: left01.jpg (a checkerboard on a
// desk, stored as greyscale: its chroma is flat) and fruits.jpg (colour, for the chroma), and on
// every 24-bit colour and on noise. Ours is 8-bit fixed point, OpenCV's 20-bit: luma is within 1
// level of OpenCV's (about 1 pixel in 15 is off by one). Chroma is the 2x2 mean, so it is checked
// against OpenCV's conversion of the photo averaged over each 2x2 block (OpenCV itself samples the
// block's top-left pixel), also within 1 level.
#include "rgb_to_i420.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "support/test_images.h"

namespace fs::drivers {
namespace {

constexpr const char* kPhotoDir = "/usr/share/doc/opencv-doc/examples/data/";
constexpr const char* kGreyPhoto = "left01.jpg";    // 640x480
constexpr const char* kColourPhoto = "fruits.jpg";  // 512x480
// 8-bit against 20-bit coefficients: levels either way, and the share of luma samples off by one
// (4.9 % on left01.jpg, 6.9 % on fruits.jpg, 6.75 % over all 2^24 colours when measured).
constexpr double kLevels = 1;
constexpr double kMaxShareOffByOne = 0.08;

struct Planes {
  cv::Mat y, u, v;  // CV_8U, w x h and w/2 x h/2
};

// OpenCV's packed I420 (h * 3 / 2 rows of w bytes, continuous) as three planes.
Planes Split(const cv::Mat& i420, int w, int h) {
  Planes p;
  p.y = cv::Mat(h, w, CV_8U, i420.data).clone();
  p.u = cv::Mat(h / 2, w / 2, CV_8U, i420.data + w * h).clone();
  p.v = cv::Mat(h / 2, w / 2, CV_8U, i420.data + w * h + w * h / 4).clone();
  return p;
}

// Ours, into planes with the given strides (filled with `fill` first, to see what is written).
Planes Ours(const cv::Mat& packed, RgbOrder order, int y_pad = 0, int chroma_pad = 0,
            uint8_t fill = 0) {
  const int w = packed.cols;
  const int h = packed.rows;
  cv::Mat y(h, w + y_pad, CV_8U, cv::Scalar(fill));
  cv::Mat u(h / 2, w / 2 + chroma_pad, CV_8U, cv::Scalar(fill));
  cv::Mat v(h / 2, w / 2 + chroma_pad, CV_8U, cv::Scalar(fill));
  RgbToI420(packed.data, static_cast<int>(packed.step[0]), w, h, order, y.data,
            static_cast<int>(y.step[0]), u.data, v.data, static_cast<int>(u.step[0]));
  Planes p;
  p.y = y(cv::Rect(0, 0, w, h)).clone();
  p.u = u(cv::Rect(0, 0, w / 2, h / 2)).clone();
  p.v = v(cv::Rect(0, 0, w / 2, h / 2)).clone();
  if (y_pad > 0) {
    EXPECT_EQ(cv::countNonZero(y(cv::Rect(w, 0, y_pad, h)) != fill), 0) << "wrote past the width";
  }
  if (chroma_pad > 0) {
    EXPECT_EQ(cv::countNonZero(u(cv::Rect(w / 2, 0, chroma_pad, h / 2)) != fill), 0);
    EXPECT_EQ(cv::countNonZero(v(cv::Rect(w / 2, 0, chroma_pad, h / 2)) != fill), 0);
  }
  return p;
}

double MaxDiff(const cv::Mat& a, const cv::Mat& b) {
  double max = 0;
  cv::minMaxLoc(cv::abs(cv::Mat_<int>(a) - cv::Mat_<int>(b)), nullptr, &max);
  return max;
}

double ShareDiffering(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a != b)) / static_cast<double>(a.total());
}

// OpenCV's I420 of `bgr` with every 2x2 block replaced by its mean: the chroma ours should give.
Planes OpenCvOfBlockMeans(const cv::Mat& bgr) {
  cv::Mat mean, blocks, i420;
  cv::resize(bgr, mean, {bgr.cols / 2, bgr.rows / 2}, 0, 0, cv::INTER_AREA);  // 2x2 means
  cv::resize(mean, blocks, bgr.size(), 0, 0, cv::INTER_NEAREST);
  cv::cvtColor(blocks, i420, cv::COLOR_BGR2YUV_I420);
  return Split(i420, bgr.cols, bgr.rows);
}

cv::Mat Photo(const char* name) {
  const cv::Mat bgr = testing::LoadRealBgr(std::string(kPhotoDir) + name);
  EXPECT_EQ(bgr.cols % 2, 0);
  EXPECT_EQ(bgr.rows % 2, 0);
  return bgr;
}

TEST(RgbToI420, LumaIsWithinOneLevelOfOpenCvsBgr2YuvI420OnRealPhotos) {
  for (const char* name : {kGreyPhoto, kColourPhoto}) {
    SCOPED_TRACE(name);
    const cv::Mat bgr = Photo(name);
    ASSERT_FALSE(bgr.empty());
    cv::Mat i420;
    cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
    const Planes want = Split(i420, bgr.cols, bgr.rows);
    const Planes got = Ours(bgr, RgbOrder::kBgr);
    EXPECT_LE(MaxDiff(got.y, want.y), kLevels);
    EXPECT_LE(ShareDiffering(got.y, want.y), kMaxShareOffByOne);
  }
}

TEST(RgbToI420, LumaIsWithinOneLevelOfOpenCvsForEvery24BitColour) {
  // 4096 x 4096 pixels, each a different colour: the whole domain of the 8-bit coefficients.
  constexpr int kSide = 4096;
  cv::Mat bgr(kSide, kSide, CV_8UC3);
  for (int i = 0; i < kSide * kSide; ++i) {
    bgr.data[3 * i] = static_cast<uint8_t>(i);
    bgr.data[3 * i + 1] = static_cast<uint8_t>(i >> 8);
    bgr.data[3 * i + 2] = static_cast<uint8_t>(i >> 16);
  }
  cv::Mat i420;
  cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
  const cv::Mat want(kSide, kSide, CV_8U, i420.data);
  cv::Mat y(kSide, kSide, CV_8U), u(kSide / 2, kSide / 2, CV_8U), v(kSide / 2, kSide / 2, CV_8U);
  RgbToI420(bgr.data, 3 * kSide, kSide, kSide, RgbOrder::kBgr, y.data, kSide, u.data, v.data,
            kSide / 2);
  EXPECT_LE(MaxDiff(y, want), kLevels);
  EXPECT_LE(ShareDiffering(y, want), kMaxShareOffByOne);
}

TEST(RgbToI420, ChromaIsOpenCvsOfThe2x2MeansOnRealPhotos) {
  for (const char* name : {kGreyPhoto, kColourPhoto}) {
    SCOPED_TRACE(name);
    const cv::Mat bgr = Photo(name);
    ASSERT_FALSE(bgr.empty());
    const Planes want = OpenCvOfBlockMeans(bgr);
    const Planes got = Ours(bgr, RgbOrder::kBgr);
    EXPECT_LE(MaxDiff(got.u, want.u), kLevels);
    EXPECT_LE(MaxDiff(got.v, want.v), kLevels);
  }
  // Not OpenCV's own chroma, which samples one pixel of four: on a colour photo the two differ.
  const cv::Mat bgr = Photo(kColourPhoto);
  ASSERT_FALSE(bgr.empty());
  cv::Mat i420;
  cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
  const Planes sampled = Split(i420, bgr.cols, bgr.rows);
  const Planes got = Ours(bgr, RgbOrder::kBgr);
  EXPECT_GT(MaxDiff(got.u, sampled.u) + MaxDiff(got.v, sampled.v), 2);
}

TEST(RgbToI420, ChromaIsWithinOneLevelOfOpenCvsOfThe2x2MeansOnNoise) {
  // Uncorrelated neighbours: where rounding the mean twice (down, then across) is worst.
  cv::Mat bgr(480, 640, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  const Planes want = OpenCvOfBlockMeans(bgr);
  const Planes got = Ours(bgr, RgbOrder::kBgr);
  EXPECT_LE(MaxDiff(got.u, want.u), kLevels);
  EXPECT_LE(MaxDiff(got.v, want.v), kLevels);
}

TEST(RgbToI420, RgbOrderGivesTheSamePlanesAsBgrOrder) {
  const cv::Mat bgr = Photo(kColourPhoto);
  ASSERT_FALSE(bgr.empty());
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  const Planes a = Ours(bgr, RgbOrder::kBgr);
  const Planes b = Ours(rgb, RgbOrder::kRgb);
  EXPECT_EQ(cv::countNonZero(a.y != b.y), 0);
  EXPECT_EQ(cv::countNonZero(a.u != b.u), 0);
  EXPECT_EQ(cv::countNonZero(a.v != b.v), 0);
}

TEST(RgbToI420, HonoursPaddedStridesAndWritesNothingPastTheWidth) {
  const cv::Mat photo = Photo(kColourPhoto);
  ASSERT_FALSE(photo.empty());
  for (const RgbOrder order : {RgbOrder::kBgr, RgbOrder::kRgb}) {
    SCOPED_TRACE(order == RgbOrder::kBgr ? "BGR" : "RGB");
    cv::Mat packed = photo;
    if (order == RgbOrder::kRgb) cv::cvtColor(photo, packed, cv::COLOR_BGR2RGB);
    // Source rows padded with noise beyond 3 * width, as a camera's stride may be: an odd
    // number of bytes, so no row after the first starts aligned.
    cv::Mat wide(packed.rows, packed.cols + 11, CV_8UC3);
    cv::randu(wide, 0, 256);
    packed.copyTo(wide(cv::Rect(0, 0, packed.cols, packed.rows)));
    const cv::Mat padded = wide(cv::Rect(0, 0, packed.cols, packed.rows));
    ASSERT_EQ(padded.step[0] % 2, 1u);
    const Planes plain = Ours(packed, order);
    const Planes strided = Ours(padded, order, 17, 9, 0xa5);
    EXPECT_EQ(cv::countNonZero(plain.y != strided.y), 0);
    EXPECT_EQ(cv::countNonZero(plain.u != strided.u), 0);
    EXPECT_EQ(cv::countNonZero(plain.v != strided.v), 0);
  }
}

TEST(RgbToI420, WidthsOffTheBlockGiveTheBytesOfTheWholeRow) {
  // The vectorised blocks and the pixels after the last whole block are the same arithmetic:
  // a narrower crop of the photo converts to the left part of the whole photo's planes.
  const cv::Mat bgr = Photo(kColourPhoto);
  ASSERT_FALSE(bgr.empty());
  const Planes whole = Ours(bgr, RgbOrder::kBgr);
  for (const int w : {2, 30, 34, 62, 510}) {
    SCOPED_TRACE(w);
    const Planes part = Ours(bgr(cv::Rect(0, 0, w, bgr.rows)), RgbOrder::kBgr, 5, 3, 0x5a);
    EXPECT_EQ(cv::countNonZero(part.y != whole.y(cv::Rect(0, 0, w, bgr.rows))), 0);
    EXPECT_EQ(cv::countNonZero(part.u != whole.u(cv::Rect(0, 0, w / 2, bgr.rows / 2))), 0);
    EXPECT_EQ(cv::countNonZero(part.v != whole.v(cv::Rect(0, 0, w / 2, bgr.rows / 2))), 0);
  }
}

TEST(RgbToI420, FlatColoursAreWithinOneLevelOfOpenCvAndStayInLimitedRange) {
  // vimc's and vivid's 75 % colour bars, and the extremes.
  const std::vector<cv::Vec3b> colours = {
      {191, 191, 191}, {0, 191, 191}, {191, 191, 0},   {0, 191, 0}, {191, 0, 191}, {0, 0, 191},
      {191, 0, 0},     {0, 0, 0},     {255, 255, 255}, {255, 0, 0}, {0, 255, 0},   {0, 0, 255}};
  for (const cv::Vec3b& c : colours) {
    const cv::Mat bgr(8, 16, CV_8UC3, cv::Scalar(c[0], c[1], c[2]));
    cv::Mat i420;
    cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
    const Planes want = Split(i420, bgr.cols, bgr.rows);
    const Planes got = Ours(bgr, RgbOrder::kBgr);
    SCOPED_TRACE(::testing::Message() << "BGR " << c);
    EXPECT_LE(MaxDiff(got.y, want.y), kLevels);
    EXPECT_LE(MaxDiff(got.u, want.u), kLevels);
    EXPECT_LE(MaxDiff(got.v, want.v), kLevels);
    if (c[0] == c[1] && c[1] == c[2]) {
      // Greys have no colour: U's and V's coefficients still sum to zero.
      EXPECT_EQ(cv::countNonZero(got.u != 128), 0);
      EXPECT_EQ(cv::countNonZero(got.v != 128), 0);
    }
    double lo = 0, hi = 0;
    cv::minMaxLoc(got.y, &lo, &hi);
    EXPECT_GE(lo, 16);
    EXPECT_LE(hi, 235);
    if (c == cv::Vec3b(0, 0, 0)) {
      EXPECT_EQ(hi, 16);
    }
    if (c == cv::Vec3b(255, 255, 255)) {
      EXPECT_EQ(lo, 235);
    }
    for (const cv::Mat* m : {&got.u, &got.v}) {
      cv::minMaxLoc(*m, &lo, &hi);
      EXPECT_GE(lo, 16);
      EXPECT_LE(hi, 240);
    }
  }
}

}  // namespace
}  // namespace fs::drivers
