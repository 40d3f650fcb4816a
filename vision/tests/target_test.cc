// The colour target: the paper's centroid against OpenCV, and the choice among red things.
#include "fs/vision/target.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "support/opencv_reference.h"
#include "support/test_images.h"

namespace fs::vision {
namespace {

using testing::LoadRealBgr;
using testing::RealPhotoPaths;

struct Workspace {
  std::vector<std::byte> memory;
  Arena arena;
  explicit Workspace(size_t bytes) : memory(bytes), arena(memory) {}
};

TargetParams Paper() {
  TargetParams p;
  p.dominance = 0;
  return p;
}

const cv::Scalar kRed(40, 40, 200);

// A finder over one real photo, fed frames with red discs drawn on it.
struct Finder {
  explicit Finder(const TargetParams& params = {}) : ws(TargetFinder::BytesNeeded(640, 480)) {
    EXPECT_EQ(finder.Init(640, 480, params, ws.arena), InitError::kNone);
  }
  TargetEstimate See(const std::vector<std::pair<cv::Point, int>>& discs,
                     const BitImage* held = nullptr) {
    cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
    for (const auto& [centre, radius] : discs) cv::circle(img, centre, radius, kRed, cv::FILLED);
    frame = testing::ToI420(img);
    return finder.Process(frame.view, held);
  }
  Workspace ws;
  TargetFinder finder;
  testing::I420Frame frame;
};

// The paper's rule (dominance 0): the centroid of every pixel of the colour.
TEST(TargetFinder, ThePapersMomentsMatchOpenCvOnTheThresholdedChroma) {
  cv::RNG rng(6);
  std::vector<cv::Mat> images;
  for (const std::string& path : RealPhotoPaths()) images.push_back(LoadRealBgr(path, {640, 480}));
  for (int i = 0; i < 3; ++i) {
    cv::Mat noise(480, 640, CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    images.push_back(noise);
  }
  for (cv::Mat& img : images) {
    // A red disc and a skin-coloured disc: the first must count, the second must not.
    cv::circle(img, {rng.uniform(60, 580), rng.uniform(60, 420)}, 40, {40, 40, 200}, cv::FILLED);
    cv::circle(img, {rng.uniform(60, 580), rng.uniform(60, 420)}, 40, {140, 170, 220}, cv::FILLED);
    const testing::I420Frame frame = testing::ToI420(img);
    const TargetParams params = Paper();
    Workspace ws(TargetFinder::BytesNeeded(640, 480));
    TargetFinder finder;
    ASSERT_EQ(finder.Init(640, 480, params, ws.arena), InitError::kNone);
    const TargetEstimate t = finder.Process(frame.view);

    // OpenCV: chroma-grid YUV image (luma subsampled at even pixels), inRange, moments.
    cv::Mat y_sub(240, 320, CV_8U);
    for (int j = 0; j < 240; ++j) {
      for (int i = 0; i < 320; ++i) y_sub.at<uint8_t>(j, i) = frame.view.y.Row(2 * j)[2 * i];
    }
    const cv::Mat u(240, 320, CV_8U, const_cast<uint8_t*>(frame.view.u));
    const cv::Mat v(240, 320, CV_8U, const_cast<uint8_t*>(frame.view.v));
    cv::Mat yuv, pass;
    cv::merge(std::vector<cv::Mat>{y_sub, u, v}, yuv);
    cv::inRange(yuv, cv::Scalar(params.y_min, params.u_min, params.v_min),
                cv::Scalar(params.y_max, params.u_max, params.v_max), pass);
    const cv::Moments m = cv::moments(pass, /*binaryImage=*/true);
    ASSERT_EQ(t.moments.m00, static_cast<int64_t>(m.m00));
    EXPECT_EQ(t.moments.m10, static_cast<int64_t>(m.m10));
    EXPECT_EQ(t.moments.m01, static_cast<int64_t>(m.m01));
    EXPECT_EQ(cv::countNonZero(cv::Mat(240, 320, CV_8U, const_cast<uint8_t*>(finder.mask().data)) !=
                               pass / 255),
              0);
    ASSERT_TRUE(t.found);
    EXPECT_NEAR(t.x, 2 * m.m10 / m.m00 + 0.5, 1e-9);
    EXPECT_NEAR(t.y, 2 * m.m01 / m.m00 + 0.5, 1e-9);
    // The benchmark's lean OpenCV reference (per-plane inRange, reduce) finds the same.
    const testing::OpenCvTarget lean = testing::OpenCvTargetCentroid(
        frame.yuv, cv::Scalar(params.y_min, params.u_min, params.v_min),
        cv::Scalar(params.y_max, params.u_max, params.v_max));
    EXPECT_EQ(lean.area, m.m00);
    EXPECT_NEAR(lean.cx, m.m10 / m.m00, 1e-9);
    EXPECT_NEAR(lean.cy, m.m01 / m.m00, 1e-9);
  }
}

TEST(TargetFinder, FindsTheRedDiscCentreAndIgnoresSkin) {
  cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
  cv::circle(img, {420, 150}, 30, {40, 40, 200}, cv::FILLED);
  cv::circle(img, {150, 350}, 50, {140, 170, 220}, cv::FILLED);
  const testing::I420Frame frame = testing::ToI420(img);
  Workspace ws(TargetFinder::BytesNeeded(640, 480));
  TargetFinder finder;
  ASSERT_EQ(finder.Init(640, 480, TargetParams{}, ws.arena), InitError::kNone);
  const TargetEstimate t = finder.Process(frame.view);
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(t.x, 420, 1.5);
  EXPECT_NEAR(t.y, 150, 1.5);
  EXPECT_NEAR(t.area, M_PI * 30 * 30, 0.1 * M_PI * 30 * 30);
}

TEST(TargetFinder, ThePapersQuadrantSumsMatchABruteForceSplitOfTheMask) {
  cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
  cv::circle(img, {300, 200}, 50, {40, 40, 200}, cv::FILLED);
  const testing::I420Frame frame = testing::ToI420(img);
  Workspace ws(TargetFinder::BytesNeeded(640, 480));
  TargetFinder finder;
  ASSERT_EQ(finder.Init(640, 480, Paper(), ws.arena), InitError::kNone);
  (void)finder.Process(frame.view);
  for (Point tip : {Point{300, 200}, Point{0, 0}, Point{639, 479}, Point{281, 233}}) {
    QuadrantSums expected;
    const ImageView mask = finder.mask();
    for (int j = 0; j < mask.height; ++j) {
      for (int i = 0; i < mask.width; ++i) {
        if (!mask.Row(j)[i]) continue;
        const bool right = 2 * i >= tip.x;  // block starts at or right of the tip
        const bool below = 2 * j >= tip.y;
        (below ? (right ? expected.q4 : expected.q3) : (right ? expected.q1 : expected.q2)) += 1;
      }
    }
    const QuadrantSums q = finder.Quadrants(tip);
    EXPECT_EQ(q.q1, expected.q1);
    EXPECT_EQ(q.q2, expected.q2);
    EXPECT_EQ(q.q3, expected.q3);
    EXPECT_EQ(q.q4, expected.q4);
  }
}

// The chosen target's moments are those of its connected component, as OpenCV labels it.
TEST(TargetFinder, TheTargetsMomentsAreItsComponentsAsOpenCvLabelsIt) {
  Finder f;
  const TargetEstimate t = f.See({{{420, 150}, 40}, {{150, 350}, 12}});
  ASSERT_TRUE(t.found);
  const cv::Mat mask(240, 320, CV_8U, const_cast<uint8_t*>(f.finder.mask().data));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
  int largest = 1;
  for (int i = 2; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = i;
  }
  const cv::Moments m = cv::moments(labels == largest, /*binaryImage=*/true);
  EXPECT_EQ(t.moments.m00, static_cast<int64_t>(m.m00));
  EXPECT_EQ(t.moments.m10, static_cast<int64_t>(m.m10));
  EXPECT_EQ(t.moments.m01, static_cast<int64_t>(m.m01));
  EXPECT_NEAR(t.x, 420, 1.5);
  EXPECT_NEAR(t.y, 150, 1.5);
  EXPECT_EQ(t.groups, 2);
}

TEST(TargetFinder, TwoRedThingsOfASizeAreAmbiguousAndGiveNoTarget) {
  Finder f;
  const TargetEstimate t = f.See({{{420, 150}, 30}, {{150, 350}, 26}});
  EXPECT_FALSE(t.found);
  EXPECT_TRUE(t.ambiguous);
  EXPECT_EQ(t.groups, 2);
  // The paper's rule takes their joint centroid, between the two, on neither.
  Finder paper(Paper());
  const TargetEstimate p = paper.See({{{420, 150}, 30}, {{150, 350}, 26}});
  ASSERT_TRUE(p.found);
  EXPECT_GT(std::hypot(p.x - 420, p.y - 150), 100);
  EXPECT_GT(std::hypot(p.x - 150, p.y - 350), 100);
}

TEST(TargetFinder, AFollowedTargetKeepsItsPlaceWhenASmallerRedThingComesIntoView) {
  Finder f;
  ASSERT_TRUE(f.See({{{300, 200}, 25}}).found);
  // The world moved 30 px; a speck of red under an eighth of the target's size entered 280 px
  // away.
  const TargetEstimate t = f.See({{{330, 210}, 25}, {{600, 420}, 8}});
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(t.x, 330, 1.5);
  EXPECT_NEAR(t.y, 210, 1.5);
  // A cherry a third of its size is as likely what the wearer wants: no target.
  const TargetEstimate cherry = f.See({{{335, 212}, 25}, {{600, 420}, 15}});
  EXPECT_FALSE(cherry.found);
  EXPECT_TRUE(cherry.ambiguous);
}

// A red thing as big as the followed target, or bigger, could be what the wearer wants: the ring
// says nothing while both are in view, keeps following its own, and speaks of it again once the
// other has gone (it does not acquire afresh, which could take a fleck).
TEST(TargetFinder, ABiggerRedThingBesideTheFollowedTargetSilencesItWithoutLosingIt) {
  Finder f;
  ASSERT_TRUE(f.See({{{300, 200}, 25}}).found);
  for (int i = 0; i <= TargetParams::kTrackFrames + 5; ++i) {  // longer than the track memory
    const TargetEstimate both = f.See({{{330 + i, 210}, 25}, {{600, 420}, 45}});
    ASSERT_FALSE(both.found) << i;
    EXPECT_TRUE(both.ambiguous);
    EXPECT_EQ(both.groups, 2);
  }
  // The napkin has gone; a speck of red stays: the target is spoken of again.
  const TargetEstimate alone = f.See({{{352, 212}, 25}, {{600, 420}, 8}});
  ASSERT_TRUE(alone.found);
  EXPECT_NEAR(alone.x, 352, 1.5);
  // Half covered by the tool, it keeps the size it had: red of its full size beside it still
  // silences it; a speck under an eighth of the full size does not, though it is more than an
  // eighth of what is left in view.
  const TargetEstimate covered = f.See({{{352, 212}, 17}, {{600, 420}, 20}});
  EXPECT_FALSE(covered.found);
  const TargetEstimate small_other = f.See({{{352, 212}, 17}, {{600, 420}, 8}});
  EXPECT_TRUE(small_other.found);
  // It was not forgotten while silenced: where following is laxer than acquiring (2x against
  // 3x), a lid 2.2 times smaller lets the followed target through, and not a fresh one.
  TargetParams lax;
  lax.dominance = 3;
  lax.follow_dominance = 2;
  Finder h(lax);
  ASSERT_TRUE(h.See({{{300, 200}, 25}}).found);
  for (int i = 0; i <= TargetParams::kTrackFrames + 5; ++i) {
    ASSERT_FALSE(h.See({{{330 + i, 210}, 25}, {{600, 420}, 45}}).found) << i;
  }
  const TargetEstimate lid = h.See({{{352, 212}, 25}, {{600, 420}, 17}});
  ASSERT_TRUE(lid.found);
  EXPECT_NEAR(lid.x, 352, 1.5);
  Finder fresh(lax);
  EXPECT_FALSE(fresh.See({{{352, 212}, 25}, {{600, 420}, 17}}).found);
  // follow_dominance = 0: the followed target is kept whatever comes into view.
  TargetParams keep;
  keep.follow_dominance = 0;
  Finder g(keep);
  ASSERT_TRUE(g.See({{{300, 200}, 25}}).found);
  const TargetEstimate kept = g.See({{{330, 210}, 25}, {{600, 420}, 45}});
  ASSERT_TRUE(kept.found);
  EXPECT_NEAR(kept.x, 330, 1.5);
  // Unseen for longer than kTrackFrames, it is forgotten: seen afresh beside the napkin, neither
  // is the target.
  for (int i = 0; i <= TargetParams::kTrackFrames; ++i) (void)g.See({});
  const TargetEstimate later = g.See({{{330, 210}, 25}, {{600, 420}, 45}});
  EXPECT_FALSE(later.found);
  EXPECT_TRUE(later.ambiguous);
}

// A napkin is no target, but it may hide one (a strawberry on it is one red piece), so a
// strawberry beside it is not acquired; one followed before the napkin came into view is still
// followed.
TEST(TargetFinder, ARedRegionBiggerThanABiteIsNoTargetButMayHideOne) {
  const auto frame_with = [](bool napkin, bool strawberry) {
    cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
    if (napkin) cv::rectangle(img, {60, 60}, {220, 220}, kRed, cv::FILLED);  // 160 x 160 px
    if (strawberry) cv::circle(img, {450, 300}, 20, kRed, cv::FILLED);
    return testing::ToI420(img);
  };
  Finder f;
  f.frame = frame_with(true, true);
  const TargetEstimate t = f.finder.Process(f.frame.view);
  EXPECT_FALSE(t.found);
  EXPECT_TRUE(t.ambiguous);
  EXPECT_EQ(t.too_big, 1);
  EXPECT_NEAR(t.too_big_area, 161 * 161, 2 * 2 * 161);  // a 2 px row or column either way
  // The napkin alone is no target either.
  f.frame = frame_with(true, false);
  EXPECT_FALSE(f.finder.Process(f.frame.view).found);
  // The strawberry first, then the napkin: still followed.
  Finder g;
  g.frame = frame_with(false, true);
  ASSERT_TRUE(g.finder.Process(g.frame.view).found);
  g.frame = frame_with(true, true);
  const TargetEstimate followed = g.finder.Process(g.frame.view);
  ASSERT_TRUE(followed.found);
  EXPECT_NEAR(followed.x, 450, 1.5);
  EXPECT_NEAR(followed.y, 300, 1.5);
  // With big_competes off, the napkin is ignored from the start (the rule before stop 32).
  TargetParams off;
  off.big_competes = false;
  Finder h(off);
  h.frame = frame_with(true, true);
  EXPECT_TRUE(h.finder.Process(h.frame.view).found);
}

// Red in a photograph is ragged: letters, a stripe, the rim of a lid. A food target is a blob.
// A ragged region is never the target, but it is still red the target must dominate.
// A red speck in a photograph (a few hundred pixels) is not taken for a new target; a target
// followed while it shrinks (moving away, covered by the tool) stays followed down to min_area.
TEST(TargetFinder, ASmallRedThingIsFollowedButNeverAcquired) {
  const TargetParams defaults;
  ASSERT_EQ(defaults.acquire_area, 400);
  Finder f;
  // radius 10: about 314 px; radius 16: about 800 px.
  EXPECT_FALSE(f.See({{{300, 200}, 10}}).found);
  ASSERT_TRUE(f.See({{{300, 200}, 16}}).found);
  const TargetEstimate shrunk = f.See({{{302, 200}, 10}});
  ASSERT_TRUE(shrunk.found);
  EXPECT_NEAR(shrunk.x, 302, 1.5);
  // acquire_area 0: the old rule, any group of min_area.
  TargetParams any;
  any.acquire_area = 0;
  Finder g(any);
  EXPECT_TRUE(g.See({{{300, 200}, 10}}).found);
}

// A big red region (a photograph's, a napkin under max_area) is not taken as a new target: on
// clipgen's photo tuning clips most wrong cues came from one (34 of 727 cues wrong, 15 of 690
// with the rule). A target acquired smaller
// and growing as the hand comes near stays followed up to max_area; a big region beside a
// small red thing makes that thing no target either (it must dominate the big one).
TEST(TargetFinder, ABigRedRegionIsFollowedButNeverAcquired) {
  const TargetParams defaults;
  ASSERT_EQ(defaults.acquire_max_area, 6000);
  ASSERT_EQ(defaults.max_area, 12000);
  // radius 50: about 7850 px; 30: about 2830 px; 58: about 10 600 px.
  Finder f;
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(f.See({{{300, 220}, 50}}).found);
  EXPECT_FALSE(f.See({{{300, 220}, 50}, {{100, 100}, 16}}).found);
  ASSERT_TRUE(f.See({{{300, 220}, 30}}).found);
  for (int r = 34; r <= 58; r += 4) {
    const TargetEstimate grown = f.See({{{300, 220}, r}});
    ASSERT_TRUE(grown.found) << "radius " << r;
    EXPECT_NEAR(grown.x, 300, 1.5);
  }
  // acquire_max_area 0: the old rule, any group up to max_area.
  TargetParams any;
  any.acquire_max_area = 0;
  Finder g(any);
  EXPECT_TRUE(g.See({{{300, 220}, 50}}).found);
}

// Red at the frame's edge is only partly in view: on scenegen's contact tuning clips (seeds
// 31-50) it was a napkin or a dish beside the plate more often than the food, and 18 of the 23
// wrong cues came from it (5 of 92 with the rule). It is acquired once clear of the edge, and a
// followed target may leave through the edge.
TEST(TargetFinder, RedAtTheFramesEdgeIsFollowedOutButNotAcquiredUntilClear) {
  const TargetParams defaults;
  ASSERT_EQ(defaults.acquire_margin_px, 8);
  Finder f;
  // A disc of radius 20 cut by the left edge, then by the bottom edge: no target.
  for (int x = 0; x <= 24; x += 6) {
    const TargetEstimate t = f.See({{{x, 240}, 20}});
    EXPECT_FALSE(t.found) << "x " << x;
    EXPECT_EQ(t.at_edge, 1) << "x " << x;
  }
  EXPECT_FALSE(f.See({{{320, 470}, 20}}).found);
  // Clear of the edge (its box 9 px in): acquired; then followed out until a sliver is left.
  ASSERT_TRUE(f.See({{{29, 240}, 20}}).found);
  for (int x = 24; x >= 0; x -= 6) EXPECT_TRUE(f.See({{{x, 240}, 20}}).found) << "x " << x;
  // The edge still counts as red a new target must dominate: no guess beside it.
  Finder g;
  EXPECT_FALSE(g.See({{{320, 240}, 12}, {{636, 240}, 30}}).found);
  // acquire_margin_px 0: the old rule, a red thing at the edge is a new target.
  TargetParams any;
  any.acquire_margin_px = 0;
  Finder h(any);
  EXPECT_TRUE(h.See({{{6, 240}, 20}}).found);
}

// On clipgen's photo tuning clips (seeds 11-40) 6 of 11 wrong cues came after the target left
// the view: 1-6 frames later the sweeping view brought in a red part of the photograph, which
// was taken for a new target and cued (4 of the 6 go with the rule). The followed target may
// come back: for lost_wait_frames (kTrackFrames) nothing else is taken.
TEST(TargetFinder, AFollowedTargetThatLeftTheViewIsWaitedForBeforeAnotherIsTaken) {
  const TargetParams defaults;
  ASSERT_EQ(defaults.lost_wait_frames, TargetParams::kTrackFrames);
  const auto leave_then_show_another = [](Finder& f, int frames) {
    for (int x = 560; x <= 620; x += 20) EXPECT_TRUE(f.See({{{x, 240}, 20}}).found) << "x " << x;
    int first = -1;
    for (int k = 1; k <= frames && first < 0; ++k) {
      if (f.See({{{120, 100}, 20}}).found) first = k;
    }
    return first;  // the frame after the last sighting the other is first taken, -1: never
  };
  Finder f;
  EXPECT_EQ(leave_then_show_another(f, 30), defaults.lost_wait_frames + 1);
  // The one followed, back within the wait, is followed again.
  Finder back;
  leave_then_show_another(back, 5);
  const TargetEstimate again = back.See({{{600, 250}, 20}});
  EXPECT_TRUE(again.found);
  EXPECT_NEAR(again.x, 600, 2);
  // lost_wait_frames 0: the rule before, the other is taken at once.
  TargetParams now;
  now.lost_wait_frames = 0;
  Finder g(now);
  EXPECT_EQ(leave_then_show_another(g, 30), 1);
}

TEST(TargetFinder, ARaggedRedRegionIsNeverAcquiredAndStillCountsAgainstTheTarget) {
  // disc_radius 0: no strawberry.
  const auto frame_with = [](int disc_radius, bool stripe) {
    cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
    cv::ellipse(img, {170, 170}, {50, 50}, 0, 0, 360, kRed, 2);  // a lid's rim: hollow
    if (stripe) cv::line(img, {60, 420}, {100, 400}, kRed, 2);   // a diagonal stripe
    if (disc_radius > 0) cv::circle(img, {470, 300}, disc_radius, kRed, cv::FILLED);
    return testing::ToI420(img);
  };
  // A far strawberry, smaller than the rim: the ring cannot tell, it says nothing.
  Finder f;
  f.frame = frame_with(6, true);
  const TargetEstimate small = f.finder.Process(f.frame.view);
  EXPECT_FALSE(small.found);
  EXPECT_TRUE(small.ambiguous);
  EXPECT_EQ(small.ragged, 2);
  // The rim alone in view is no target; with the fill test off it is, a confident wrong one.
  Finder alone;
  alone.frame = frame_with(0, false);
  const TargetEstimate none = alone.finder.Process(alone.frame.view);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.ragged, 1);
  TargetParams any;
  any.min_fill = 0;
  Finder g(any);
  g.frame = alone.frame;
  const TargetEstimate rim = g.finder.Process(g.frame.view);
  ASSERT_TRUE(rim.found);
  EXPECT_LT(std::hypot(rim.x - 170, rim.y - 170), 5);
  EXPECT_EQ(rim.ragged, 0);
  // A near strawberry, more than eight times the rim: the target (its 10 000 px over
  // acquire_max_area, which ABigRedRegionIsFollowedButNeverAcquired checks).
  TargetParams big;
  big.acquire_max_area = 0;
  Finder near(big);
  near.frame = frame_with(57, true);
  const TargetEstimate t = near.finder.Process(near.frame.view);
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(t.x, 470, 1.5);
  EXPECT_NEAR(t.y, 300, 1.5);
}

TEST(TargetFinder, AFollowedTargetThatTurnsRaggedUnderTheToolStaysFollowed) {
  Finder f;
  ASSERT_TRUE(f.See({{{300, 200}, 30}}).found);
  // At contact the spoon covers most of it: what shows is a thin crescent.
  cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
  cv::circle(img, {300, 200}, 30, kRed, cv::FILLED);
  cv::circle(img, {312, 188}, 30, {200, 200, 200}, cv::FILLED);
  f.frame = testing::ToI420(img);
  const TargetEstimate t = f.finder.Process(f.frame.view);
  ASSERT_TRUE(t.found);
  EXPECT_EQ(t.ragged, 1);
  EXPECT_LT(std::hypot(t.x - 300, t.y - 200), 30);
  // Seen afresh (nothing followed), the same crescent is no target.
  Finder fresh;
  fresh.frame = f.frame;
  EXPECT_FALSE(fresh.finder.Process(fresh.frame.view).found);
}

TEST(TargetFinder, ATargetTheToolCutsInTwoIsOneTarget) {
  Finder f;
  cv::Mat img = LoadRealBgr(RealPhotoPaths().front(), {640, 480});
  cv::circle(img, {300, 200}, 40, kRed, cv::FILLED);
  cv::line(img, {250, 140}, {350, 260}, {200, 200, 200}, 12);  // the spoon's handle across it
  f.frame = testing::ToI420(img);
  const TargetEstimate t = f.finder.Process(f.frame.view);
  ASSERT_TRUE(t.found);
  EXPECT_EQ(t.groups, 1);
  EXPECT_NEAR(t.x, 300, 3);
  EXPECT_NEAR(t.y, 200, 3);
  // The quadrant sums count both halves, about the centre.
  const QuadrantSums q = f.finder.Quadrants({300, 200});
  EXPECT_EQ(q.Total(), t.moments.m00);
  EXPECT_GT(q.q1, 0);
  EXPECT_GT(q.q3, 0);
}

TEST(TargetFinder, RedOnTheHeldToolIsNotATarget) {
  TargetParams params;
  params.acquire_area = 0;  // the strawberry here is a speck (200 px): this test is held red's
  Finder f(params);
  // The tracker's opened mask: the tool, with a red part near its end at (500, 380).
  cv::Mat tool = cv::Mat::zeros(480, 640, CV_8U);
  cv::line(tool, {639, 479}, {480, 360}, 1, 50);
  const testing::OwnedBits held = testing::Pack(tool);
  // Held red must have kept its outline for held_frames: until then it is unsure, red the
  // small strawberry cannot dominate.
  const TargetParams defaults;
  TargetEstimate t;
  for (int i = 0; i <= defaults.held_frames; ++i) {
    t = f.See({{{500, 380}, 26}, {{200, 150}, 8}}, &held.image);
    if (i < defaults.held_frames) {
      EXPECT_FALSE(t.found) << "frame " << i;
      EXPECT_GT(t.unsure_area, 1000) << "frame " << i;
    }
  }
  EXPECT_EQ(t.unsure_area, 0);
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(t.x, 200, 1.5);
  EXPECT_NEAR(t.y, 150, 1.5);
  EXPECT_GT(t.held_area, 1000);
  // Without the held mask (a still frame, or reach mode) the bigger red part wins.
  Finder still;
  const TargetEstimate unheld = still.See({{{500, 380}, 26}, {{200, 150}, 8}});
  ASSERT_TRUE(unheld.found);
  EXPECT_NEAR(unheld.x, 500, 2);
  EXPECT_EQ(unheld.held_area, 0);
  // And with exclude_held off, the mask is ignored.
  TargetParams off = params;
  off.exclude_held = false;
  Finder g(off);
  EXPECT_NEAR(g.See({{{500, 380}, 26}, {{200, 150}, 8}}, &held.image).x, 500, 2);
  // With held_frames 0, the opened mask alone makes red held (the rule before stop 32).
  TargetParams mask_alone = params;
  mask_alone.held_frames = 0;
  Finder m(mask_alone);
  EXPECT_NEAR(m.See({{{500, 380}, 26}, {{200, 150}, 8}}, &held.image).x, 200, 1.5);
}

// A plain red napkin under a slowly drifting camera passes the mean-frame test, so it lies in
// the opened mask like held red; but its outline moves with the world. It is never held, so a
// red ball elsewhere is not acquired beside it.
TEST(TargetFinder, StationaryRedWhoseOutlineMovesIsNotHeld) {
  Finder f;
  cv::Mat right = cv::Mat::zeros(480, 640, CV_8U);  // the opened mask: the napkin's side
  right(cv::Rect(200, 0, 440, 480)).setTo(1);
  const testing::OwnedBits held = testing::Pack(right);
  TargetEstimate t;
  int found = 0;
  for (int i = 0; i < 60; ++i) {
    // 0.5 px a frame: 16 px over two snapshots, while 5 px over the ten-frame window.
    const int x = 300 + i / 2;
    t = f.See({{{x, 260}, 45}, {{100, 100}, 15}}, &held.image);
    found += t.found;
    EXPECT_EQ(t.held_area, 0) << "frame " << i;
    EXPECT_GT(t.unsure_area, 5000) << "frame " << i;
  }
  EXPECT_EQ(found, 0);
  // The same napkin held still in the frame becomes held once its outline stayed put.
  Finder still;
  for (int i = 0; i < 60; ++i) t = still.See({{{300, 260}, 45}, {{100, 100}, 15}}, &held.image);
  EXPECT_GT(t.held_area, 5000);
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(t.x, 100, 1.5);
}

}  // namespace
}  // namespace fs::vision
