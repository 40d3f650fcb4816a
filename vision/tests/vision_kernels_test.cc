// Every vision kernel against OpenCV (or a plain per-pixel oracle where OpenCV has no twin),
// on random images and on real photos.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "fs/vision/components.h"
#include "fs/vision/edges.h"
#include "fs/vision/mean_window.h"
#include "fs/vision/morphology.h"
#include "support/test_images.h"

namespace fs::vision {
namespace {

using testing::LoadRealBgr;
using testing::LoadRealGray;
using testing::Pack;
using testing::RandomBinary;
using testing::RandomGray;
using testing::RealPhotoPaths;
using testing::Unpack;
using testing::View;

// Odd widths cross word boundaries in every way; 1-pixel images hit the borders from both sides.
const std::vector<cv::Size> kSizes = {{640, 480}, {97, 61}, {64, 64}, {65, 3},
                                      {1, 1},     {130, 1}, {1, 70},  {200, 150}};

struct Workspace {
  std::vector<std::byte> memory;
  Arena arena;
  explicit Workspace(size_t bytes) : memory(bytes), arena(memory) {}
};

// ---- mean window and stationary mask ----

TEST(MeanWindow, SumAndFramesMatchTheLastNFramesAfterWrapping) {
  cv::RNG rng(1);
  const cv::Size size(97, 61);
  const int n = 4;
  Workspace ws(MeanWindow::BytesNeeded(size.width, size.height, n));
  MeanWindow window;
  ASSERT_EQ(window.Init(size.width, size.height, n, ws.arena), InitError::kNone);
  std::vector<cv::Mat> frames;
  for (int f = 0; f < 11; ++f) {
    frames.push_back(RandomGray(rng, size));
    window.Push(View(frames.back()));
    cv::Mat expected = cv::Mat::zeros(size, CV_32S);
    const int first = std::max(0, f - n + 1);
    for (int g = first; g <= f; ++g) {
      cv::Mat as_int;
      frames[g].convertTo(as_int, CV_32S);
      expected += as_int;
    }
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        ASSERT_EQ(window.Sum(x, y), expected.at<int>(y, x))
            << "frame " << f << " at " << x << "," << y;
      }
    }
    EXPECT_EQ(window.count(), std::min(f + 1, n));
    for (int age = 0; age < window.count(); ++age) {  // the frames held, newest first
      const ImageView held = window.Frame(age);
      const cv::Mat as_mat(held.height, held.width, CV_8U, const_cast<uint8_t*>(held.data),
                           static_cast<size_t>(held.stride));
      ASSERT_EQ(cv::countNonZero(as_mat != frames[static_cast<size_t>(f - age)]), 0)
          << "frame " << f << " age " << age;
    }
  }
}

// OpenCV's version of steps 1-2: float mean of the window, absdiff, threshold.
cv::Mat OpenCvStationary(const std::vector<cv::Mat>& window, const cv::Mat& frame, int h) {
  cv::Mat sum = cv::Mat::zeros(frame.size(), CV_64F);
  for (const cv::Mat& f : window) cv::accumulate(f, sum);
  cv::Mat mean = sum / static_cast<double>(window.size());
  cv::Mat frame64;
  frame.convertTo(frame64, CV_64F);
  cv::Mat diff;
  cv::absdiff(frame64, mean, diff);
  cv::Mat mask = diff <= h;  // 0/255
  return mask / 255;
}

void ExpectMasksEqualOnSequence(const std::vector<cv::Mat>& frames, int n, int h, bool fused) {
  const cv::Size size = frames[0].size();
  Workspace ws(MeanWindow::BytesNeeded(size.width, size.height, n));
  MeanWindow window;
  ASSERT_EQ(window.Init(size.width, size.height, n, ws.arena), InitError::kNone);
  testing::OwnedBits bits(size.width, size.height);
  for (size_t f = 0; f < frames.size(); ++f) {
    if (fused) {
      window.PushAndMask(View(frames[f]), h, bits.image);
    } else {
      window.Push(View(frames[f]));
      window.Mask(View(frames[f]), h, bits.image);
    }
    const size_t first = f + 1 >= static_cast<size_t>(n) ? f + 1 - n : 0;
    std::vector<cv::Mat> in_window(frames.begin() + first, frames.begin() + f + 1);
    const cv::Mat expected = OpenCvStationary(in_window, frames[f], h);
    ASSERT_EQ(cv::countNonZero(Unpack(bits.image) != expected), 0)
        << "frame " << f << " size " << size << " n " << n << " h " << h;
  }
}

TEST(StationaryMask, MatchesOpenCvAbsdiffThresholdOnRandomFrames) {
  cv::RNG rng(2);
  for (const cv::Size& size : kSizes) {
    std::vector<cv::Mat> frames;
    cv::Mat base = RandomGray(rng, size);
    for (int f = 0; f < 13; ++f) {
      cv::Mat noise(size, CV_16S);
      rng.fill(noise, cv::RNG::NORMAL, 0, 12);
      cv::Mat frame;
      cv::add(base, noise, frame, cv::noArray(), CV_8U);
      frames.push_back(frame);
    }
    for (int h : {0, 1, 7, 13, 255}) {
      ExpectMasksEqualOnSequence(frames, 10, h, /*fused=*/true);
      ExpectMasksEqualOnSequence(frames, 3, h, /*fused=*/false);
    }
  }
}

TEST(StationaryMask, MatchesOpenCvOnRealPhotosPannedAcrossTheFrame) {
  for (const std::string& path : RealPhotoPaths()) {
    const cv::Mat photo = LoadRealGray(path);
    std::vector<cv::Mat> frames;
    for (int f = 0; f < 12; ++f) frames.push_back(photo(cv::Rect(6 * f, 3 * f, 560, 400)).clone());
    ExpectMasksEqualOnSequence(frames, 10, 13, /*fused=*/true);
  }
}

// PushAndMask has a vector path (NEON on aarch64) for whole 64-pixel runs and finishes odd widths
// with the plain rows; Push + Mask are the plain rows. Every n the window takes, frames of 0, 255
// and random bytes (sums up to n * 255, differences up to the 16-bit limit), thresholds from 0
// to 255: the two must agree bit for bit and in every sum, filling, full and wrapping.
TEST(StationaryMask, FusedEqualsSeparateCallsForEveryNAndOddWidths) {
  cv::RNG rng(5);
  for (const cv::Size size : {cv::Size(641, 3), cv::Size(127, 2), cv::Size(64, 1)}) {
    for (int n = 1; n <= MeanWindow::kMaxN; ++n) {
      Workspace fused_ws(MeanWindow::BytesNeeded(size.width, size.height, n));
      Workspace plain_ws(MeanWindow::BytesNeeded(size.width, size.height, n));
      MeanWindow fused;
      MeanWindow plain;
      ASSERT_EQ(fused.Init(size.width, size.height, n, fused_ws.arena), InitError::kNone);
      ASSERT_EQ(plain.Init(size.width, size.height, n, plain_ws.arena), InitError::kNone);
      testing::OwnedBits fused_bits(size.width, size.height);
      testing::OwnedBits plain_bits(size.width, size.height);
      const int h = std::array{0, 1, 2, 13, 255}[static_cast<size_t>(n % 5)];
      for (int f = 0; f < n + 3; ++f) {
        cv::Mat frame = RandomGray(rng, size);
        const int kind = f % 4;  // all dark, all bright, random, random with extremes
        if (kind == 0) frame.setTo(0);
        if (kind == 1) frame.setTo(255);
        if (kind == 3) frame.setTo(255, RandomBinary(rng, size, 0.5));
        fused.PushAndMask(View(frame), h, fused_bits.image);
        plain.Push(View(frame));
        plain.Mask(View(frame), h, plain_bits.image);
        ASSERT_EQ(fused_bits.words, plain_bits.words)
            << "frame " << f << " size " << size << " n " << n << " h " << h;
        for (int y = 0; y < size.height; ++y) {
          for (int x = 0; x < size.width; ++x) {
            ASSERT_EQ(fused.Sum(x, y), plain.Sum(x, y)) << x << "," << y << " n " << n;
          }
        }
      }
    }
  }
}

TEST(StationaryMask, MatchesOpenCvAtOddWidthsAndTheSmallestAndLargestN) {
  cv::RNG rng(6);
  for (const cv::Size size : {cv::Size(641, 3), cv::Size(703, 2)}) {
    std::vector<cv::Mat> frames;
    for (int f = 0; f < 131; ++f) {
      cv::Mat frame = RandomGray(rng, size);
      if (f % 7 == 0) frame.setTo(255);
      frames.push_back(frame);
    }
    for (int n : {1, 2, MeanWindow::kMaxN - 1, MeanWindow::kMaxN}) {
      for (int h : {0, 13, 255}) ExpectMasksEqualOnSequence(frames, n, h, /*fused=*/true);
    }
  }
}

TEST(BlockMotion, CountsTilesWithMoreThanHalfTheirPixelsMoving) {
  cv::RNG rng(3);
  for (const cv::Size& size : kSizes) {
    for (int block : {40, 7}) {
      const cv::Mat stationary = RandomBinary(rng, size, 0.5);
      const testing::OwnedBits bits = Pack(stationary);
      int expected = 0;
      for (int y0 = 0; y0 < size.height; y0 += block) {
        for (int x0 = 0; x0 < size.width; x0 += block) {
          const cv::Rect tile =
              cv::Rect(x0, y0, block, block) & cv::Rect(0, 0, size.width, size.height);
          const int moving = tile.area() - cv::countNonZero(stationary(tile));
          if (2 * moving > tile.area()) ++expected;
        }
      }
      EXPECT_EQ(CountMovingBlocks(bits.image, block), expected) << size << " block " << block;
    }
  }
  EXPECT_EQ(BlockCount(640, 480, 40), 16 * 12);
}

// ---- morphology ----

cv::Mat Square(int k) { return cv::getStructuringElement(cv::MORPH_RECT, {k, k}); }

void ExpectMorphologyMatchesOpenCv(const cv::Mat& binary, int k) {
  const cv::Size size = binary.size();
  Workspace ws(Morphology::BytesNeeded(size.width, size.height));
  Morphology morph;
  ASSERT_EQ(morph.Init(size.width, size.height, ws.arena), InitError::kNone);
  const testing::OwnedBits in = Pack(binary);
  testing::OwnedBits out(size.width, size.height);
  cv::Mat expected;

  morph.Erode(in.image, out.image, k);
  cv::erode(binary, expected, Square(k));
  ASSERT_EQ(cv::countNonZero(Unpack(out.image) != expected), 0) << "erode k " << k << " " << size;

  morph.Dilate(in.image, out.image, k);
  cv::dilate(binary, expected, Square(k));
  ASSERT_EQ(cv::countNonZero(Unpack(out.image) != expected), 0) << "dilate k " << k << " " << size;

  morph.Open(in.image, out.image, k);
  cv::morphologyEx(binary, expected, cv::MORPH_OPEN, Square(k));
  ASSERT_EQ(cv::countNonZero(Unpack(out.image) != expected), 0) << "open k " << k << " " << size;
}

TEST(Morphology, ErodeDilateOpenMatchOpenCvOnRandomMasksForEveryK) {
  cv::RNG rng(4);
  for (const cv::Size& size : kSizes) {
    for (int k : {1, 3, 11, 17, 23, 31, 63}) {
      ExpectMorphologyMatchesOpenCv(RandomBinary(rng, size, 0.3), k);
      ExpectMorphologyMatchesOpenCv(RandomBinary(rng, size, 0.9), k);
    }
  }
}

TEST(Morphology, OrOpen3OfAndIsTheOpenedAndOfThePlanesOredIn) {
  cv::RNG rng(14);
  for (const cv::Size& size : kSizes) {
    for (int count : {1, 2, 4, 5, 8}) {
      Workspace ws(Morphology::BytesNeeded(size.width, size.height));
      Morphology morph;
      ASSERT_EQ(morph.Init(size.width, size.height, ws.arena), InitError::kNone);
      std::vector<testing::OwnedBits> planes;
      planes.reserve(static_cast<size_t>(count));  // their images point into their words
      std::vector<const uint64_t*> words;
      cv::Mat all = cv::Mat::ones(size, CV_8U);
      for (int i = 0; i < count; ++i) {
        const cv::Mat plane = RandomBinary(rng, size, 0.93);
        all &= plane;
        planes.push_back(Pack(plane));
      }
      for (const testing::OwnedBits& p : planes) words.push_back(p.image.words);
      const cv::Mat before = RandomBinary(rng, size, 0.1);
      testing::OwnedBits out = Pack(before);
      morph.OrOpen3OfAnd(words.data(), count, out.image);
      cv::Mat opened;
      cv::morphologyEx(all, opened, cv::MORPH_OPEN, Square(3));
      const cv::Mat expected = before | opened;
      ASSERT_EQ(cv::countNonZero(Unpack(out.image) != expected), 0) << size << " count " << count;
    }
  }
}

TEST(Morphology, OpenMatchesOpenCvOnThresholdedRealPhotos) {
  for (const std::string& path : RealPhotoPaths()) {
    const cv::Mat gray = LoadRealGray(path);
    cv::Mat binary = gray > 128;
    binary /= 255;
    for (int k : {3, 11, 17, 23}) ExpectMorphologyMatchesOpenCv(binary, k);
  }
}

TEST(Morphology, AllOnesSurvivesErosionBecauseTheBorderDoesNotConstrain) {
  const cv::Mat ones = cv::Mat::ones(48, 100, CV_8U);
  ExpectMorphologyMatchesOpenCv(ones, 23);
  Workspace ws(Morphology::BytesNeeded(100, 48));
  Morphology morph;
  ASSERT_EQ(morph.Init(100, 48, ws.arena), InitError::kNone);
  const testing::OwnedBits in = Pack(ones);
  testing::OwnedBits out(100, 48);
  morph.Erode(in.image, out.image, 23);
  EXPECT_EQ(cv::countNonZero(Unpack(out.image)), 100 * 48);
}

// ---- components and tip ----

struct OpenCvLargest {
  int area = 0;
  cv::Rect box;
  cv::Mat pixels;  // 0/1 mask of the component
};

// cv::connectedComponentsWithStats, largest area; ties go to the component whose first pixel
// comes first in raster order (documented rule of Components).
OpenCvLargest LargestWithOpenCv(const cv::Mat& binary) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  std::vector<int> first(count, -1);
  for (int i = 0; i < labels.rows * labels.cols; ++i) {
    const int l = labels.at<int>(i / labels.cols, i % labels.cols);
    if (first[l] < 0) first[l] = i;
  }
  int best = -1;
  for (int l = 1; l < count; ++l) {
    const int area = stats.at<int>(l, cv::CC_STAT_AREA);
    if (best < 0 || area > stats.at<int>(best, cv::CC_STAT_AREA) ||
        (area == stats.at<int>(best, cv::CC_STAT_AREA) && first[l] < first[best])) {
      best = l;
    }
  }
  OpenCvLargest out;
  if (best < 0) return out;
  out.area = stats.at<int>(best, cv::CC_STAT_AREA);
  out.box = {stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
             stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT)};
  out.pixels = labels == best;
  out.pixels /= 255;
  return out;
}

// Brute force over the component's pixels in raster order, first maximum wins.
Point FarthestByBruteForce(const cv::Mat& pixels, Hand hand) {
  const int cx = hand == Hand::kRight ? pixels.cols - 1 : 0;
  const int cy = pixels.rows - 1;
  Point best;
  int64_t best_d = -1;
  for (int y = 0; y < pixels.rows; ++y) {
    for (int x = 0; x < pixels.cols; ++x) {
      if (!pixels.at<uint8_t>(y, x)) continue;
      const int64_t d = int64_t{x - cx} * (x - cx) + int64_t{y - cy} * (y - cy);
      if (d > best_d) {
        best_d = d;
        best = {x, y};
      }
    }
  }
  return best;
}

void ExpectComponentsMatchOpenCv(const cv::Mat& binary) {
  const cv::Size size = binary.size();
  Workspace ws(Components::BytesNeeded(size.width, size.height));
  Components cc;
  ASSERT_EQ(cc.Init(size.width, size.height, ws.arena), InitError::kNone);
  const testing::OwnedBits bits = Pack(binary);
  const Blob blob = cc.Largest(bits.image);
  const OpenCvLargest expected = LargestWithOpenCv(binary);
  ASSERT_EQ(blob.area, expected.area) << size;
  if (expected.area == 0) {
    EXPECT_EQ(cc.FarthestFromCorner(blob, Hand::kRight), Point{});
    return;
  }
  EXPECT_EQ(blob.box,
            (Box{expected.box.x, expected.box.y, expected.box.width, expected.box.height}));
  cv::Mat rendered(size, CV_8U);
  cc.Render(blob, {rendered.data, size.width, size.height, static_cast<int>(rendered.step[0])});
  EXPECT_EQ(cv::countNonZero(rendered != expected.pixels), 0) << size;
  for (Hand hand : {Hand::kRight, Hand::kLeft}) {
    EXPECT_EQ(cc.FarthestFromCorner(blob, hand), FarthestByBruteForce(expected.pixels, hand));
  }
}

TEST(Components, LargestBlobMatchesOpenCvOnRandomMasks) {
  cv::RNG rng(5);
  for (const cv::Size& size : kSizes) {
    for (double density : {0.0, 0.05, 0.5, 0.95}) {
      ExpectComponentsMatchOpenCv(RandomBinary(rng, size, density));
    }
  }
}

TEST(Components, LargestBlobMatchesOpenCvOnThresholdedRealPhotos) {
  for (const std::string& path : RealPhotoPaths()) {
    const cv::Mat gray = LoadRealGray(path, {640, 480});
    for (int level : {60, 128, 200}) {
      cv::Mat binary = gray > level;
      ExpectComponentsMatchOpenCv(binary / 255);
    }
  }
}

TEST(Components, DiagonalNeighboursJoinButGapsDoNot) {
  cv::Mat m = cv::Mat::zeros(5, 130, CV_8U);
  m.at<uint8_t>(0, 63) = 1;  // diagonal across a word boundary
  m.at<uint8_t>(1, 64) = 1;
  m.at<uint8_t>(3, 10) = 1;  // two pixels apart: separate
  m.at<uint8_t>(3, 12) = 1;
  Workspace ws(Components::BytesNeeded(130, 5));
  Components cc;
  ASSERT_EQ(cc.Init(130, 5, ws.arena), InitError::kNone);
  const testing::OwnedBits bits = Pack(m);
  const Blob blob = cc.Largest(bits.image);
  EXPECT_EQ(blob.area, 2);
  EXPECT_EQ(blob.box, (Box{63, 0, 2, 2}));
  EXPECT_EQ(cc.component_count(), 3);
}

TEST(Components, TheAnchoredBlobIsTheOneAtTheHandsCornerNotTheLargest) {
  cv::Mat m = cv::Mat::zeros(240, 320, CV_8U);
  cv::rectangle(m, {0, 0}, {200, 60}, 1, cv::FILLED);    // a plain patch of desk, larger
  cv::line(m, {319, 239}, {200, 130}, 1, 12);            // the tool, from the right corner
  cv::rectangle(m, {0, 200}, {60, 239}, 1, cv::FILLED);  // bottom-left: the other hand's side
  Workspace ws(Components::BytesNeeded(320, 240));
  Components cc;
  ASSERT_EQ(cc.Init(320, 240, ws.arena), InitError::kNone);
  const testing::OwnedBits bits = Pack(m);
  const Blob largest = cc.Largest(bits.image);
  EXPECT_EQ(largest.box.y, 0);
  const Blob right = cc.LargestAnchored(Hand::kRight);
  EXPECT_GT(right.box.x, 150);
  EXPECT_EQ(right.box.y + right.box.height, 240);
  const Blob left = cc.LargestAnchored(Hand::kLeft);
  EXPECT_EQ(left.box, (Box{0, 200, 61, 40}));
}

TEST(Components, TheTipJoinsABowlAheadAcrossACutNeckButNotASpeckToTheSide) {
  cv::Mat m = cv::Mat::zeros(240, 320, CV_8U);
  cv::line(m, {319, 239}, {240, 160}, 1, 14);    // handle, up to where the neck was cut
  cv::circle(m, {215, 135}, 12, 1, cv::FILLED);  // the bowl, ~15 px beyond, in line
  cv::circle(m, {200, 200}, 8, 1, cv::FILLED);   // a speck to the side, as close
  Workspace ws(Components::BytesNeeded(320, 240));
  Components cc;
  ASSERT_EQ(cc.Init(320, 240, ws.arena), InitError::kNone);
  const testing::OwnedBits bits = Pack(m);
  (void)cc.Largest(bits.image);
  const Blob tool = cc.LargestAnchored(Hand::kRight);
  const Point cut = cc.FarthestFromCorner(tool, Hand::kRight);
  const Point joined = cc.FarthestAcrossGaps(tool, Hand::kRight, 24, 50);
  EXPECT_LT(std::hypot(joined.x - 206.5, joined.y - 126.5), 4.0)
      << joined.x << "," << joined.y;  // the bowl's far edge, along the tool
  EXPECT_GT(std::hypot(cut.x - joined.x, cut.y - joined.y), 20.0);
  EXPECT_EQ(cc.FarthestAcrossGaps(tool, Hand::kRight, 0, 50), cut);
}

TEST(Components, FromTheBottomCentreTheTipIsTheHighestPixelNotABottomCorner) {
  // A gripper as wide as the view with a fork standing up from its middle: measured from the
  // bottom centre, the gripper's bottom corners are farther than the fork's end.
  cv::Mat m = cv::Mat::zeros(240, 320, CV_8U);
  cv::rectangle(m, {10, 200}, {309, 239}, 1, cv::FILLED);   // the gripper
  cv::rectangle(m, {170, 120}, {176, 199}, 1, cv::FILLED);  // the fork, up from x 170..176
  Workspace ws(Components::BytesNeeded(320, 240));
  Components cc;
  ASSERT_EQ(cc.Init(320, 240, ws.arena), InitError::kNone);
  const testing::OwnedBits bits = Pack(m);
  const Blob tool = cc.Largest(bits.image);
  const ToolOrigin bottom(Hand::kRight, Entry::kBottom);
  // The top row of the fork, its pixel nearest the centre column (159.5).
  EXPECT_EQ(cc.FarthestFromCorner(tool, bottom), (Point{170, 120}));
  EXPECT_EQ(cc.FarthestAcrossGaps(tool, bottom, 24, 50), (Point{170, 120}));
}

TEST(Components, NearTheTipItCountsOnlyTheRunEndsOfTheJoinedComponents) {
  // Two bars: the tool's end (on an edge of the luma) and, to the side, a plain patch.
  cv::Mat m = cv::Mat::zeros(120, 160, CV_8U);
  cv::rectangle(m, {80, 40}, {89, 119}, 1, cv::FILLED);
  cv::rectangle(m, {100, 40}, {110, 60}, 1, cv::FILLED);
  cv::Mat luma(120, 160, CV_8U, cv::Scalar(40));
  luma(cv::Rect(80, 0, 10, 120)).setTo(200);  // the tool's outline is an edge, the patch's not
  Workspace ws(Components::BytesNeeded(160, 120));
  Components cc;
  ASSERT_EQ(cc.Init(160, 120, ws.arena), InitError::kNone);
  const testing::OwnedBits bits = Pack(m);
  (void)cc.Largest(bits.image);
  const Blob tool = cc.LargestAnchored(Hand::kRight);
  Components::Joined joined;
  const Point tip = cc.FarthestAcrossGaps(tool, Hand::kRight, 0, 50, &joined);
  ASSERT_EQ(joined.count, 1);
  const Components::EdgeSupport near = cc.EdgeSupportNear(joined, tip, 8, View(luma), 12);
  EXPECT_GT(near.ends, 0);
  EXPECT_EQ(near.on_edge, near.ends);
  // The same place with the luma flat: nothing on an edge, unless an outline plane marks it.
  const cv::Mat flat(120, 160, CV_8U, cv::Scalar(40));
  EXPECT_EQ(cc.EdgeSupportNear(joined, tip, 8, View(flat), 12).on_edge, 0);
  const testing::OwnedBits outline = Pack(m);
  EXPECT_EQ(cc.EdgeSupportNear(joined, tip, 8, View(flat), 12, &outline.image).on_edge, near.ends);
}

// ---- edges ----

// The per-pixel definition: a step of at least `step` to the right or below.
cv::Mat EdgeOracle(const cv::Mat& g, int step) {
  cv::Mat right = cv::Mat::zeros(g.size(), CV_8U);
  cv::Mat below = cv::Mat::zeros(g.size(), CV_8U);
  if (g.cols > 1) {
    cv::absdiff(g.colRange(1, g.cols), g.colRange(0, g.cols - 1), right.colRange(0, g.cols - 1));
  }
  if (g.rows > 1) {
    cv::absdiff(g.rowRange(1, g.rows), g.rowRange(0, g.rows - 1), below.rowRange(0, g.rows - 1));
  }
  cv::Mat edge = cv::max(right, below) >= step;
  return edge / 255;
}

TEST(EdgeMask, MatchesTheOpenCvAbsdiffOracleOnRandomImagesAndRealPhotos) {
  cv::RNG rng(7);
  std::vector<cv::Mat> images;
  for (const cv::Size& size : kSizes) images.push_back(RandomGray(rng, size));
  for (const std::string& path : RealPhotoPaths()) images.push_back(LoadRealGray(path));
  for (const cv::Mat& g : images) {
    for (int step : {1, 12, 40, 255}) {
      std::vector<uint8_t> row(g.cols);
      testing::OwnedBits out(g.cols, g.rows);
      EdgeMask(View(g), step, out.image, row);
      ASSERT_EQ(cv::countNonZero(Unpack(out.image) != EdgeOracle(g, step)), 0)
          << g.cols << "x" << g.rows << " step " << step;
    }
  }
}

TEST(EdgeMask, EdgeNearIsTheMaskDilatedOnRealPhotos) {
  // The tracker asks single pixels (the tip's outline) instead of making whole masks: each
  // pixel's answer is the mask's bit dilated by a (2 slack + 1) square, borders included.
  cv::RNG rng(8);
  std::vector<cv::Mat> images{RandomGray(rng, {61, 37})};
  for (const std::string& path : RealPhotoPaths()) images.push_back(LoadRealGray(path));
  for (const cv::Mat& g : images) {
    const cv::Mat mask = EdgeOracle(g, 12);
    for (int slack : {0, 1, 2}) {
      cv::Mat dilated;
      cv::dilate(mask, dilated, cv::Mat::ones(2 * slack + 1, 2 * slack + 1, CV_8U), {-1, -1}, 1,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
      int differ = 0;
      for (int y = 0; y < g.rows; ++y) {
        for (int x = 0; x < g.cols; ++x) {
          differ += EdgeNear(View(g), x, y, 12, slack) != (dilated.at<uint8_t>(y, x) != 0);
          if (slack == 0) differ += EdgeAt(View(g), x, y, 12) != (mask.at<uint8_t>(y, x) != 0);
        }
      }
      EXPECT_EQ(differ, 0) << g.cols << "x" << g.rows << " slack " << slack;
    }
  }
}

}  // namespace
}  // namespace fs::vision
