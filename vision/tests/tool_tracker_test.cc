// The tool tracker's behaviour on scenes where we know the answer: it finds a tool that stays
// still while the background moves, and it never makes up a tip when the method cannot work.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "fs/vision/analyzer.h"
#include "support/opencv_reference.h"
#include "support/synthetic.h"
#include "support/test_images.h"

namespace fs::vision {
namespace {

constexpr int64_t kFrameUs = 33333;  // 30 fps, on the tests' own clock

struct Tracker {
  std::vector<std::byte> memory;
  ToolTracker tracker;
  explicit Tracker(const ToolParams& params = {}, cv::Size size = {640, 480})
      : memory(ToolTracker::BytesNeeded(size.width, size.height, params)) {
    Arena arena(memory);
    EXPECT_EQ(tracker.Init(size.width, size.height, params, arena), InitError::kNone);
  }
};

std::vector<ToolEstimate> Track(const std::vector<cv::Mat>& frames, const ToolParams& params = {}) {
  Tracker t(params, frames.front().size());
  std::vector<ToolEstimate> out;
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat gray;
    cv::cvtColor(frames[i], gray, cv::COLOR_BGR2GRAY);
    out.push_back(t.tracker.Process(testing::View(gray), static_cast<int64_t>(i) * kFrameUs));
  }
  return out;
}

double Distance(Point a, cv::Point b) { return std::hypot(a.x - b.x, a.y - b.y); }

// The drawn tool's axis, from the hand's corner (MakeScene's, off the bottom right) through
// spec.tip, and the direction across it.
struct Axis {
  cv::Point2d along;
  cv::Point2d across;
};
Axis ToolAxis(const testing::SceneSpec& spec) {
  const cv::Point2d corner(spec.size.width + 10, spec.size.height + 10);
  const cv::Point2d to_tip = cv::Point2d(spec.tip) - corner;
  const cv::Point2d along = to_tip / cv::norm(to_tip);
  return {along, {-along.y, along.x}};
}

// Frames from the 30th on whose tip is tracked within `radius` of `at`.
int TrackedNear(const std::vector<ToolEstimate>& est, cv::Point at, double radius) {
  int near = 0;
  for (size_t i = 30; i < est.size(); ++i) {
    near += est[i].state == ToolState::kTracking && Distance(est[i].tip, at) < radius;
  }
  return near;
}

TEST(ToolTracker, ReportsNothingWhileTheWindowFills) {
  const std::vector<ToolEstimate> est = Track(testing::MakeScene({.frames = 12}));
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(est[i].state, ToolState::kNone);
    EXPECT_EQ(est[i].reason, ToolReason::kWarmingUp);
  }
}

TEST(ToolTracker, FindsTheStillToolTipOverAMovingRealBackground) {
  const testing::SceneSpec spec{.frames = 60};
  ToolParams no_gate;  // every frame the mask can answer; the outline gate is tested below
  no_gate.min_edge_support = 0;
  const std::vector<ToolEstimate> est = Track(testing::MakeScene(spec), no_gate);
  std::vector<double> errors;
  for (size_t i = 10; i < est.size(); ++i) {
    if (est[i].state == ToolState::kTracking) errors.push_back(Distance(est[i].tip, spec.tip));
  }
  ASSERT_GE(errors.size(), 45u);
  // On a real photo, flat patches of the background sometimes join the tool for a frame (the
  // paper's 23 px mean error); most frames are on the tip.
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 5.0);
  const auto near = std::count_if(errors.begin(), errors.end(), [](double e) { return e < 12; });
  EXPECT_GE(near, static_cast<long>(errors.size() * 8 / 10));
  EXPECT_LT(errors.back(), 60.0);
}

TEST(ToolTracker, WithTheOutlineGateItSaysLessAndNeverFarOff) {
  // The light-grey tool against a real photo has stretches of outline with no contrast: there
  // the gate says "I don't know" instead of trusting the mask. What it does report is on the tip.
  const testing::SceneSpec spec{.frames = 60};
  const std::vector<ToolEstimate> est = Track(testing::MakeScene(spec));
  int tracked = 0;
  int weak = 0;
  for (size_t i = 10; i < est.size(); ++i) {
    weak += est[i].reason == ToolReason::kWeakOutline;
    if (est[i].state != ToolState::kTracking) continue;
    ++tracked;
    EXPECT_LT(Distance(est[i].tip, spec.tip), 12.0) << "frame " << i;
    EXPECT_GE(est[i].edge_support, 0.5f);
  }
  EXPECT_GE(tracked, 25);
  EXPECT_GT(weak, 0) << "the scene has frames the gate should refuse";
}

TEST(ToolTracker, InThePapersModeAgreesWithTheOpenCvPipelineOnTheRawTip) {
  const std::vector<cv::Mat> frames = testing::MakeScene({.frames = 40});
  ToolParams
      paper;  // largest blob, no joining, no thin parts, no support map: seed 001's steps 1-5
  paper.anchored = false;
  paper.merge_gap_px = 0;
  paper.thin_k = 0;
  paper.support = false;
  paper.min_edge_support = 0;
  paper.exposure = false;
  paper.min_tip_persist = 0;
  Tracker t(paper);
  testing::OpenCvToolDetector reference(10, 13, 11, /*right_hand=*/true);
  int compared = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat gray;
    cv::cvtColor(frames[i], gray, cv::COLOR_BGR2GRAY);
    const ToolEstimate ours = t.tracker.Process(testing::View(gray), i * kFrameUs);
    const testing::OpenCvTool theirs = reference.Process(gray);
    if (!theirs.found) continue;
    // Same mask (checked exactly), same largest blob: the farthest pixel is on the contour.
    EXPECT_EQ(cv::countNonZero(testing::Unpack(t.tracker.opened()) * 255 != reference.last_mask()),
              0);
    EXPECT_EQ(ours.raw_tip, (Point{theirs.tip.x, theirs.tip.y})) << "frame " << i;
    ++compared;
  }
  EXPECT_GE(compared, 30);
}

TEST(ToolTracker, FindsTheEndOfATineThatTheOpeningErases) {
  // A 3 px tine, 40 px long, beyond the drawn tool's end, pointing away from the hand corner:
  // the k = 11 opening removes it; the thin parts (still on every recent frame) bring it back.
  const testing::SceneSpec spec{.frames = 60};
  std::vector<cv::Mat> frames = testing::MakeScene(spec);
  const cv::Point end = spec.tip + cv::Point(-28, -28);
  for (cv::Mat& f : frames) cv::line(f, spec.tip, end, cv::Scalar(235, 235, 235), 3);
  ToolParams with;
  with.min_edge_support = 0;  // the thin parts alone (the outline gate is tested above)
  ToolParams without = with;
  without.thin_k = 0;
  EXPECT_GE(TrackedNear(Track(frames, with), end, 6), 25) << "of 30 frames";
  EXPECT_EQ(TrackedNear(Track(frames, without), end, 6), 0);
}

TEST(ToolTracker, WalksOutAlongTinesThatTheGripsWobbleKeepsOutOfTheMask) {
  // Three 4 px tines, 36 px long, that wobble a pixel across their length from frame to frame
  // (the grip): each keeps a still core of 2 px, which the thin parts' k = 3 opening erases. The
  // walk along the axis finds their ends; without it the tip stays at the head.
  const testing::SceneSpec spec{.frames = 60};
  std::vector<cv::Mat> frames = testing::MakeScene(spec);
  const auto [axis, across] = ToolAxis(spec);
  const cv::Point2d end = cv::Point2d(spec.tip) + 36 * axis;  // the middle tine's end
  for (size_t i = 0; i < frames.size(); ++i) {
    const int wobble[] = {0, 1, 0, -1};
    for (int t = -1; t <= 1; ++t) {
      const cv::Point2d o = (7.0 * t + wobble[i % 4]) * across;
      const cv::Point2d from = cv::Point2d(spec.tip) - 4 * axis + o;
      cv::line(frames[i], cv::Point(from), cv::Point(end + o), cv::Scalar(235, 235, 235), 4);
    }
  }
  ToolParams with;
  with.min_edge_support = 0;  // the walk alone (the outline gates are tested above)
  with.min_tip_persist = 0;
  ToolParams without = with;
  without.tine_px = 0;
  const std::vector<ToolEstimate> walked = Track(frames, with);
  const std::vector<ToolEstimate> plain = Track(frames, without);
  for (size_t i = 30; i < frames.size(); ++i) {
    // Elsewhere the walk stops on the tines (the outer ones 7 px, +1 of wobble, +2 of line, off
    // the axis), or does not move the tip at all.
    const cv::Point2d p(walked[i].raw_tip.x, walked[i].raw_tip.y);
    const double t = std::clamp((p - cv::Point2d(spec.tip)).dot(axis), 0.0, 36.0);
    const double off_tines = cv::norm(p - (cv::Point2d(spec.tip) + t * axis));
    EXPECT_TRUE(walked[i].raw_tip == plain[i].raw_tip || off_tines < 12) << "frame " << i;
  }
  // Any of the three ends is the tool's end; they lie 7 px either side of the middle one.
  EXPECT_GE(TrackedNear(walked, cv::Point(end), 12), 20) << "of 30 frames";
  EXPECT_EQ(TrackedNear(plain, cv::Point(end), 12), 0);
}

// A fork over a dark world of little contrast (a crowd in the dark, as on scenegen's photo
// forks): four 4 px tines 1.5 px apart, drawn soft and wobbling, so each gap is part tine and
// part world and mostly stays within tine_h of its mean like the tines: at tine_h the
// cross-section is one wide still run, no tine. At tine_h / 2 the tines stand out from their
// gaps. Returns the frames; `end` is set to the tines' ends on the axis.
std::vector<cv::Mat> SoftForkOverADarkWorld(cv::Point2d& end) {
  const testing::SceneSpec spec{.frames = 60, .world_grey = 40, .world_contrast = 0.6};
  std::vector<cv::Mat> frames = testing::MakeScene(spec);
  const auto [axis, across] = ToolAxis(spec);
  end = cv::Point2d(spec.tip) + 36 * axis;
  constexpr int kScale = 4;  // drawn at 4x and shrunk: a sub-pixel wobble and soft edges
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat big = cv::Mat::zeros(spec.size * kScale, CV_8U);
    const double wobble = 0.3 * std::sin(0.5 * static_cast<double>(i));
    for (int t = 0; t < 4; ++t) {
      const cv::Point2d o = (5.5 * (t - 1.5) + wobble) * across;
      const cv::Point2d from = cv::Point2d(spec.tip) - 4 * axis + o;
      cv::line(big, cv::Point(kScale * from), cv::Point(kScale * (end + o)), cv::Scalar(255),
               4 * kScale);
    }
    cv::Mat alpha;
    cv::resize(big, alpha, spec.size, 0, 0, cv::INTER_AREA);
    alpha.convertTo(alpha, CV_32F, 1.0 / 255);
    cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), 1.2);
    cv::cvtColor(alpha, alpha, cv::COLOR_GRAY2BGR);
    cv::Mat frame;
    frames[i].convertTo(frame, CV_32FC3);
    const cv::Mat ones(spec.size, CV_32FC3, cv::Scalar::all(1));
    frame = frame.mul(ones - alpha) + alpha * 235;
    frame.convertTo(frames[i], CV_8UC3);
  }
  return frames;
}

// The walk alone (the outline gates are tested above).
ToolParams WalkAlone() {
  ToolParams p;
  p.min_edge_support = 0;
  p.min_tip_persist = 0;
  return p;
}

TEST(ToolTracker, FindsTinesWhoseGapsBlurIntoAPlainDarkWorld) {
  // (Measured: 19 of the 30 frames near the end; 2 without the second reading.)
  cv::Point2d end;
  const std::vector<cv::Mat> frames = SoftForkOverADarkWorld(end);
  const ToolParams with = WalkAlone();
  ToolParams without = with;
  without.tine_px = 0;
  // The outer tines' ends lie 8.25 px either side of the axis.
  EXPECT_GE(TrackedNear(Track(frames, with), cv::Point(end), 12), 14) << "of 30 frames";
  EXPECT_EQ(TrackedNear(Track(frames, without), cv::Point(end), 12), 0);
}

TEST(ToolTracker, HoldsTheTinesEndAWalkFoundNotTheHeadsEndOfTheLastFrame) {
  // On the soft fork above the walk finds the tines on some frames and stops at the head's end
  // on others. The frames after one that stopped at the head are not believed (here: the
  // background stops, a pause): the tip held is the tines' end the history agrees on.
  cv::Point2d end;
  const std::vector<cv::Mat> frames = SoftForkOverADarkWorld(end);
  const std::vector<ToolEstimate> moving = Track(frames, WalkAlone());
  // The first frame from the 30th whose walk stopped at the head's end, after two at the end.
  size_t cut = 0;
  int at_end = 0;
  for (size_t i = 10; i < frames.size() && cut == 0; ++i) {
    if (moving[i].state != ToolState::kTracking) continue;
    const double d = Distance(moving[i].raw_tip, cv::Point(end));
    if (d < 12) ++at_end;
    if (i >= 30 && at_end >= 2 && d > 20) cut = i;
  }
  ASSERT_GT(cut, 0u) << "no frame stopped at the head after the walk found the tines";
  std::vector<cv::Mat> paused(frames.begin(),
                              frames.begin() + static_cast<std::ptrdiff_t>(cut) + 1);
  for (int k = 0; k < 20; ++k) paused.push_back(frames[cut].clone());
  const std::vector<ToolEstimate> est = Track(paused, WalkAlone());
  int held = 0;
  int held_near = 0;
  for (size_t i = cut + 1; i < est.size(); ++i) {
    if (est[i].state != ToolState::kHeld) continue;
    ++held;
    held_near += Distance(est[i].tip, cv::Point(end)) < 12;
  }
  EXPECT_GE(held, 5);
  EXPECT_EQ(held_near, held) << "frame " << cut << " tip " << moving[cut].raw_tip.x << ","
                             << moving[cut].raw_tip.y;
}

TEST(ToolTracker, ReportsTheTinesEndAWalkFoundWhenThisFramesWalkStoppedAtTheHead) {
  // The same soft fork, moving on: a believed frame whose own walk stopped at the head reports
  // the tines' end that recent walks found (scenegen's photo fork tuning seeds 55-74: tip
  // median / p90 12.5 / 33.3 -> 11.2 / 29.1 px).
  cv::Point2d end;
  const std::vector<cv::Mat> frames = SoftForkOverADarkWorld(end);
  const std::vector<ToolEstimate> est = Track(frames, WalkAlone());
  int at_end = 0;
  int stopped = 0;
  int reported_at_end = 0;
  for (size_t i = 10; i < frames.size(); ++i) {
    if (est[i].state != ToolState::kTracking) continue;
    const double walked = Distance(est[i].raw_tip, cv::Point(end));
    if (walked < 12) {
      ++at_end;
    } else if (at_end >= 2 && walked > 20) {
      ++stopped;
      reported_at_end += Distance(est[i].tip, cv::Point(end)) < 12;
    }
  }
  // 4 of 9 here, 0 of 9 with this frame's own tip reported: the rest come where the history
  // holds fewer than two walks to the end.
  ASSERT_GE(stopped, 5) << "too few walks stopped at the head to judge";
  EXPECT_GE(reported_at_end, stopped / 3) << reported_at_end << " of " << stopped;
}

TEST(ToolTracker, TheTineWalkLeavesAToolWithoutTinesAlone) {
  // The drawn spoon ends in a round bowl: nothing ahead of it is a tine, so the tip is the
  // same with the walk as without, frame for frame.
  const std::vector<cv::Mat> frames = testing::MakeScene({.frames = 60});
  ToolParams without;
  without.tine_px = 0;
  const std::vector<ToolEstimate> walked = Track(frames);
  const std::vector<ToolEstimate> plain = Track(frames, without);
  int compared = 0;
  for (size_t i = 10; i < frames.size(); ++i) {
    EXPECT_EQ(walked[i].raw_tip, plain[i].raw_tip) << "frame " << i;
    compared += plain[i].raw_tip.x >= 0;
  }
  EXPECT_GE(compared, 40);
}

TEST(ToolTracker, APlainRegionThatStaysStillForASecondDoesNotCarryTheTipAway) {
  // A plain grey region against the tool's end for 24 frames (a white plate under a slowly
  // drifting hand): after the window fills it is "stationary" for 15 frames. Without the
  // support map the tip runs into it; with it, the tip stays on the tool.
  const testing::SceneSpec spec{.frames = 90};
  std::vector<cv::Mat> frames = testing::MakeScene(spec);
  for (int i = 40; i < 64; ++i) {
    cv::rectangle(frames[static_cast<size_t>(i)], spec.tip + cv::Point(-150, -120),
                  spec.tip + cv::Point(4, 4), cv::Scalar(200, 200, 200), cv::FILLED);
  }
  ToolParams without;
  without.support = false;
  int away = 0;
  int away_without = 0;
  const std::vector<ToolEstimate> with = Track(frames);
  const std::vector<ToolEstimate> plain = Track(frames, without);
  for (size_t i = 30; i < frames.size(); ++i) {
    away += with[i].has_tool() && Distance(with[i].tip, spec.tip) > 30;
    away_without += plain[i].has_tool() && Distance(plain[i].tip, spec.tip) > 30;
  }
  EXPECT_EQ(away, 0);
  EXPECT_GT(away_without, 5) << "the scene should fool the mean-frame mask alone";
}

TEST(ToolTracker, ATipOnAPlainRegionWhoseBorderMovesWithTheWorldIsNotBelieved) {
  // A plain grey cloth under the tool, drifting 1 px a frame up and left (the world under a
  // slow hand): its inside passes |I - M| <= h, joins the blob and puts the "tip" on its far
  // corner, which moves from frame to frame. The tool's own end is the same edge on every
  // frame. The outline and support gates are off, so this gate alone decides.
  const testing::SceneSpec spec{.frames = 90};
  std::vector<cv::Mat> frames = testing::MakeScene(spec);
  testing::SceneSpec world = spec;
  world.tool = false;
  const std::vector<cv::Mat> no_tool = testing::MakeScene(world);
  for (int i = 20; i < spec.frames; ++i) {
    cv::Mat& frame = frames[static_cast<size_t>(i)];
    cv::Mat tool;  // the pixels the drawn tool changed: the cloth goes under them
    cv::cvtColor(cv::abs(frame - no_tool[static_cast<size_t>(i)]) +
                     cv::abs(no_tool[static_cast<size_t>(i)] - frame),
                 tool, cv::COLOR_BGR2GRAY);
    cv::Mat cloth(frame.size(), CV_8U, cv::Scalar(0));
    const cv::Point drift(i - 20, i - 20);
    cv::rectangle(cloth, spec.tip + cv::Point(-150, -120) - drift,
                  spec.tip + cv::Point(140, 140) - drift, cv::Scalar(255), cv::FILLED);
    frame.setTo(cv::Scalar(200, 200, 200), cloth & (tool == 0));
  }
  ToolParams without;
  without.support = false;
  without.min_edge_support = 0;
  without.min_tip_persist = 0;
  ToolParams with = without;
  with.min_tip_persist = ToolParams{}.min_tip_persist;
  int away = 0;
  int away_without = 0;
  int loose = 0;
  const std::vector<ToolEstimate> gated = Track(frames, with);
  const std::vector<ToolEstimate> plain = Track(frames, without);
  for (size_t i = 30; i < frames.size(); ++i) {
    away += gated[i].has_tool() && Distance(gated[i].tip, spec.tip) > 30;
    away_without += plain[i].has_tool() && Distance(plain[i].tip, spec.tip) > 30;
    loose += gated[i].reason == ToolReason::kLooseTip;
  }
  EXPECT_EQ(away, 0);
  EXPECT_GT(loose, 20);
  EXPECT_GT(away_without, 20) << "the scene should fool the mask without the gate";
  // Before the cloth, the tool's own end passes the gate.
  int seen_before = 0;
  for (size_t i = 10; i < 20; ++i) {
    if (gated[i].state != ToolState::kTracking) continue;
    ++seen_before;
    EXPECT_GE(gated[i].tip_persist, 0.15f) << "frame " << i;
  }
  EXPECT_GE(seen_before, 5);
}

TEST(ToolTracker, KeepsTheToolThroughAnAutoExposureStep) {
  // From frame 30 the camera's gain is 20 % lower: the whole frame, the held tool with it.
  const testing::SceneSpec spec{.frames = 50};
  std::vector<cv::Mat> frames = testing::MakeScene(spec);
  for (size_t i = 30; i < frames.size(); ++i) frames[i].convertTo(frames[i], CV_8U, 0.8);
  ToolParams with;
  with.min_edge_support = 0;  // the mask's answer on every frame (the gate is tested above)
  ToolParams without = with;
  without.exposure = false;
  auto tips_after_step = [&](const ToolParams& p) {
    const std::vector<ToolEstimate> est = Track(frames, p);
    int right = 0;
    for (size_t i = 30; i < 42; ++i) {
      right += est[i].state == ToolState::kTracking && Distance(est[i].tip, spec.tip) < 10;
    }
    return right;
  };
  EXPECT_GE(tips_after_step(with), 11);    // the step is divided out
  EXPECT_LE(tips_after_step(without), 5);  // the tool fails |I - M| <= h for most of a window
}

TEST(ToolTracker, PersistentEdgesFindASteelToolThatMirrorsEachNewScene) {
  // A steel tool mirrors what it passes over: its brightness changes every frame (here a new
  // grey each frame), so it fails |I - M| <= h, but its outline stays where it is.
  const testing::SceneSpec spec{.frames = 60, .tool = false};
  std::vector<cv::Mat> frames = testing::MakeScene(spec);
  cv::RNG rng(3);
  for (cv::Mat& f : frames) {
    const int grey = rng.uniform(150, 250);
    cv::line(f, {639, 479}, spec.tip, cv::Scalar(grey, grey, grey), 16);
  }
  ToolParams edges;  // the steel-tool settings (README, "A steel tool")
  edges.edge_persist = true;
  edges.min_tip_support = 0.75;
  edges.keep_surer = true;
  // Here the believable frames are few and the partial outlines agree with each other more
  // often than the whole one does: agreement would confirm a partial tip (22 of 40 frames far
  // off with 3). keep_surer is what keeps the sure tip.
  edges.confirm_frames = 1;
  auto on_tip = [&](const ToolParams& p, int* far_off) {
    const std::vector<ToolEstimate> est = Track(frames, p);
    int right = 0;
    *far_off = 0;
    for (size_t i = 20; i < est.size(); ++i) {
      if (!est[i].has_tool()) continue;
      const double d = Distance(est[i].tip, spec.tip);
      right += d < 14;  // the line's round cap reaches 8 px beyond spec.tip
      *far_off += d > 30;
    }
    return right;
  };
  int far_with = 0;
  int far_without = 0;
  const int with = on_tip(edges, &far_with);
  const int without = on_tip(ToolParams{}, &far_without);
  EXPECT_GE(with, 30) << "of 40 frames";
  EXPECT_EQ(far_with, 0);
  EXPECT_LE(without, 5) << "the mean-frame mask alone should not see this tool";
}

// The held tool's red part is not the target: once the support map has it (a couple of seconds
// of waving), the analyzer leaves it out; a red thing on the table is still found.
TEST(FrameAnalyzer, ARedPartOfTheHeldToolIsNotTheTarget) {
  testing::SceneSpec spec{.frames = 150, .target = true, .target_at = {150, 120}};
  spec.bowl_bgr = {30, 60, 210};  // a red-orange bowl
  const std::vector<cv::Mat> frames = testing::MakeScene(spec);
  const cv::Point bowl = spec.tip + cv::Point(14, 14);
  struct Counts {
    int on_bowl = 0, elsewhere = 0, ambiguous = 0, held = 0;
  };
  auto run = [&](bool exclude_held) {
    AnalyzerParams params;
    params.target.exclude_held = exclude_held;
    std::vector<std::byte> memory(FrameAnalyzer::BytesNeeded(640, 480, params));
    Arena arena(memory);
    FrameAnalyzer analyzer;
    EXPECT_EQ(analyzer.Init(640, 480, params, arena), InitError::kNone);
    Counts c;
    for (size_t i = 0; i < frames.size(); ++i) {
      const testing::I420Frame frame = testing::ToI420(frames[i]);
      const FrameAnalysis a = analyzer.Process(frame.view, static_cast<int64_t>(i) * kFrameUs);
      if (i < 100) continue;  // the support map learns the tool over ~2 s
      const bool at_bowl = std::hypot(a.target.x - bowl.x, a.target.y - bowl.y) < 30;
      c.on_bowl += a.target.found && at_bowl;
      c.elsewhere += a.target.found && !at_bowl;
      c.ambiguous += a.target.ambiguous;
      c.held += a.target.held_area > 0;
    }
    return c;
  };
  const Counts with = run(true);
  EXPECT_EQ(with.on_bowl, 0);
  EXPECT_GE(with.held, 45);       // of 50 frames: the bowl is left out as held
  EXPECT_GE(with.elsewhere, 45);  // and the red thing on the table is the target
  // Without the rule the bowl competes with the table's target on every frame.
  const Counts without = run(false);
  EXPECT_EQ(without.held, 0);
  EXPECT_GE(without.on_bowl + without.ambiguous, 45);
}

TEST(ToolTracker, NeverMakesUpATipWhenTheCameraIsStill) {
  // Everything is stationary: the largest blob is the whole frame. The gate must say so.
  const std::vector<ToolEstimate> est = Track(testing::MakeScene({.frames = 40, .stop_after = 0}));
  for (size_t i = 0; i < est.size(); ++i) {
    EXPECT_EQ(est[i].state, ToolState::kNone) << "frame " << i;
  }
  EXPECT_EQ(est.back().reason, ToolReason::kStillBackground);
}

TEST(ToolTracker, NeverMakesUpATipOnAPlainSurface) {
  const std::vector<ToolEstimate> est = Track(testing::MakeScene({.frames = 40, .plain = true}));
  for (size_t i = 0; i < est.size(); ++i) {
    EXPECT_EQ(est[i].state, ToolState::kNone) << "frame " << i;
  }
}

// The hold alone, over one second: seen tips have confidence 1 (no outline gate), a held tip is
// kept for all of hold_ms (no confidence floor), and a tip is tracked from the first believable
// frame (no confirmation).
ToolParams HoldAlone() {
  ToolParams params;
  params.hold_ms = 1000;
  params.min_edge_support = 0;
  params.min_confidence = 0;
  params.confirm_frames = 1;
  return params;
}

TEST(ToolTracker, HoldsTheLastTipWhenTheHandStopsThenGivesUpAfterHoldMs) {
  const ToolParams params = HoldAlone();
  const testing::SceneSpec spec{.frames = 120, .stop_after = 40};
  const std::vector<ToolEstimate> est = Track(testing::MakeScene(spec), params);
  ASSERT_EQ(est[39].state, ToolState::kTracking);
  int last_reliable = -1;
  Point last_tip;
  bool saw_hold = false;
  for (int i = 10; i < 120; ++i) {
    if (est[i].state == ToolState::kTracking) {
      last_reliable = i;
      last_tip = est[i].tip;
      continue;
    }
    const int64_t since_us = (i - last_reliable) * kFrameUs;
    if (since_us <= 1000 * 1000) {
      // Within hold_ms of the last reliable frame: held, exactly at the last reliable tip.
      EXPECT_EQ(est[i].state, ToolState::kHeld) << "frame " << i;
      EXPECT_EQ(est[i].tip, last_tip) << "frame " << i;
      // Its confidence fades from 1 to 0 over hold_ms.
      EXPECT_NEAR(est[i].confidence, 1.0 - since_us / 1e6, 1e-5) << "frame " << i;
      saw_hold = true;
    } else {
      EXPECT_EQ(est[i].state, ToolState::kNone) << "frame " << i;
    }
  }
  EXPECT_TRUE(saw_hold);
  EXPECT_LT(last_reliable, 70) << "a still hand must not keep producing reliable tips";
  EXPECT_EQ(est.back().state, ToolState::kNone);
  EXPECT_EQ(est.back().reason, ToolReason::kStillBackground);
}

// tool.hold_still: while the background is still, the held tip does not age, so it is held
// through a pause of any length and fades only over frames whose background moved.
TEST(ToolTracker, WithHoldStillAStillBackgroundDoesNotAgeTheHeldTip) {
  ToolParams params = HoldAlone();
  params.hold_still = true;
  const testing::SceneSpec spec{.frames = 150, .stop_after = 40};  // 3.7 s still
  const std::vector<ToolEstimate> est = Track(testing::MakeScene(spec), params);
  int last_reliable = -1;
  for (int i = 10; i < 150; ++i) {
    if (est[i].state == ToolState::kTracking) last_reliable = i;
  }
  ASSERT_GT(last_reliable, 30);
  ASSERT_LT(last_reliable, 70);
  // Past hold_ms of still frames after the last reliable one: held, at its tip, no fainter than
  // the frames that aged it (the first frames after it, while the window still saw motion).
  const float first_still = est[last_reliable + 1].confidence;
  for (int i = last_reliable + 1; i < 150; ++i) {
    EXPECT_EQ(est[i].state, ToolState::kHeld) << "frame " << i;
    EXPECT_EQ(est[i].tip, est[last_reliable].tip) << "frame " << i;
    if (est[i].reason == ToolReason::kStillBackground) {
      EXPECT_GE(est[i].confidence, 0.5f) << "frame " << i;
      EXPECT_LE(est[i].confidence, first_still) << "frame " << i;
    }
  }
  EXPECT_EQ(est.back().reason, ToolReason::kStillBackground);
  // Off (the default), the same clip has lost the tip by its end.
  params.hold_still = false;
  EXPECT_EQ(Track(testing::MakeScene(spec), params).back().state, ToolState::kNone);
}

TEST(ToolTracker, ATipIsReportedOnceTheHistoryHasSeenItThere) {
  ToolParams params;
  params.min_edge_support = 0;  // every blob believable: the confirmation alone
  const std::vector<ToolEstimate> est = Track(testing::MakeScene({.frames = 20}), params);
  // The window is full from frame 9; the first two believable tips wait for a third.
  EXPECT_EQ(est[9].reason, ToolReason::kUnconfirmed);
  EXPECT_EQ(est[9].state, ToolState::kNone);
  EXPECT_EQ(est[10].reason, ToolReason::kUnconfirmed);
  EXPECT_EQ(est[10].state, ToolState::kNone);
  EXPECT_EQ(est[11].state, ToolState::kTracking);
  params.confirm_frames = 1;
  EXPECT_EQ(Track(testing::MakeScene({.frames = 20}), params)[9].state, ToolState::kTracking);
}

TEST(ToolTracker, WanderingTipsOfAFewFramesAreNotReportedNorHeld) {
  // The hand stops just before the window fills: on the three frames that still pass the
  // motion test, the still background fills the mask and the blob's "tips" are in it, 60-80 px
  // apart and far from the tool. Without confirmation the first was held for hold_ms.
  ToolParams params;
  params.min_edge_support = 0;  // every blob believable: the confirmation alone
  const testing::SceneSpec spec{.frames = 40, .stop_after = 7};
  const std::vector<ToolEstimate> est = Track(testing::MakeScene(spec), params);
  int reported = 0;
  int unconfirmed = 0;
  for (const ToolEstimate& e : est) {
    reported += e.has_tool();
    unconfirmed += e.reason == ToolReason::kUnconfirmed;
  }
  EXPECT_EQ(reported, 0);
  EXPECT_GE(unconfirmed, 2);
  params.confirm_frames = 1;  // the old rule: believed once, held for two seconds
  int held_far = 0;
  for (const ToolEstimate& e : Track(testing::MakeScene(spec), params)) {
    held_far += e.state == ToolState::kHeld && Distance(e.tip, spec.tip) > 100;
  }
  EXPECT_GE(held_far, 25);
}

TEST(ToolTracker, AHeldTipFadingBelowMinConfidenceIsNoTip) {
  ToolParams params;
  params.hold_ms = 1000;
  params.min_edge_support = 0;
  params.min_confidence = 0.5;  // held for half of hold_ms
  params.confirm_frames = 1;
  const std::vector<ToolEstimate> est =
      Track(testing::MakeScene({.frames = 100, .stop_after = 40}), params);
  int last_reliable = -1;
  for (int i = 10; i < 100; ++i) {
    if (est[i].state == ToolState::kTracking) {
      EXPECT_FLOAT_EQ(est[i].confidence, 1.0f);
      last_reliable = i;
      continue;
    }
    const double since_s = (i - last_reliable) * kFrameUs / 1e6;
    EXPECT_EQ(est[i].state, since_s <= 0.5 ? ToolState::kHeld : ToolState::kNone) << "frame " << i;
    if (est[i].state == ToolState::kNone) {
      EXPECT_EQ(est[i].confidence, 0.0f);
    }
  }
  ASSERT_GT(last_reliable, 0);
}

TEST(ToolTracker, RejectsAMomentaryJumpAndAcceptsAPersistentOne) {
  ToolParams params;
  params.history = 5;
  // The jump median alone: with the support map the sticker must first stay for about a second
  // before it can hold the blob at all (SupportMap tests), which would hide the median's timing.
  params.support = false;
  params.min_edge_support = 0;
  Tracker t(params);
  const testing::SceneSpec spec{.frames = 80};
  const std::vector<cv::Mat> frames = testing::MakeScene(spec);
  int first_jump = -1;
  int accepted_after_jump = -1;
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat gray;
    cv::cvtColor(frames[i], gray, cv::COLOR_BGR2GRAY);
    // From frame 40 a large bright patch sits still at the bottom (a sticker on the lens,
    // touching the bottom edge on the hand's side like a tool would): once it settles into the
    // mean it is the largest anchored blob, its far end well away from the tool's tip.
    if (i >= 40) cv::rectangle(gray, {320, 400}, {500, 479}, 250, cv::FILLED);
    const ToolEstimate e = t.tracker.Process(testing::View(gray), i * kFrameUs);
    if (i < 40) continue;
    const bool far_from_tool = Distance(e.raw_tip, spec.tip) > 100;
    if (far_from_tool && first_jump < 0) {
      first_jump = static_cast<int>(i);
      EXPECT_EQ(e.reason, ToolReason::kTipJump);
      EXPECT_EQ(e.state, ToolState::kHeld);
      EXPECT_LT(Distance(e.tip, spec.tip), 12.0);
    }
    if (first_jump >= 0 && e.state == ToolState::kTracking && accepted_after_jump < 0) {
      accepted_after_jump = static_cast<int>(i);
    }
  }
  ASSERT_GE(first_jump, 0) << "the sticker never became the largest blob";
  // The new place wins the median once it holds history / 2 + 1 of the entries.
  EXPECT_EQ(accepted_after_jump - first_jump, params.history / 2 + 1);
}

TEST(ToolTracker, AStillRegionRunningOutOfTheTopOfTheViewIsNotATool) {
  // A "tool" whose far end is on the top row: the tracker must not report its end as a tip
  // (a low-texture patch of desk sliding past looks like this), while the same tool ending
  // inside the view is tracked.
  const std::vector<ToolEstimate> cut = Track(testing::MakeScene({.frames = 40, .tip = {372, 0}}));
  for (size_t i = 10; i < cut.size(); ++i) {
    EXPECT_NE(cut[i].state, ToolState::kTracking) << "frame " << i;
    if (cut[i].reason != ToolReason::kStillBackground) {
      EXPECT_EQ(cut[i].reason, ToolReason::kTipOnBorder) << "frame " << i;
    }
  }
  const std::vector<ToolEstimate> inside =
      Track(testing::MakeScene({.frames = 40, .tip = {372, 40}}));
  int tracked = 0;
  for (size_t i = 10; i < inside.size(); ++i) tracked += inside[i].state == ToolState::kTracking;
  EXPECT_GE(tracked, 20);
  // Ending 8 px below the top (a plain plate running off the view ends about there once opened
  // and joined): still on the border, within the opening's size of it. 2 k below it is a tip.
  for (const auto& [y, tip] : {std::pair{8, false}, std::pair{22, true}}) {
    const std::vector<ToolEstimate> near =
        Track(testing::MakeScene({.frames = 40, .tip = {372, y}}));
    int seen = 0;
    for (size_t i = 10; i < near.size(); ++i) seen += near[i].state == ToolState::kTracking;
    if (tip) {
      EXPECT_GE(seen, 20) << "tip " << y << " px below the top";
    } else {
      EXPECT_EQ(seen, 0) << "tip " << y << " px below the top";
    }
  }
}

TEST(ToolTracker, RejectsParametersOutsideTheirRanges) {
  const std::pair<ToolParams, ToolField> cases[] = {
      {ToolParams{.n = 0}, ToolField::kN},
      {ToolParams{.h = -1}, ToolField::kH},
      {ToolParams{.k = 12}, ToolField::kK},
      {ToolParams{.k = 65}, ToolField::kK},
      {ToolParams{.block = ToolParams::kMinBlock - 1}, ToolField::kBlock},
      {ToolParams{.min_moving_blocks = 1.5}, ToolField::kMinMovingBlocks},
      {ToolParams{.history = 0}, ToolField::kHistory},
      {ToolParams{.hold_ms = -1}, ToolField::kHoldMs},
      {ToolParams{.tine_px = ToolParams::kMaxTinePx + 1}, ToolField::kTinePx},
      {ToolParams{.tine_h = 256}, ToolField::kTineH}};
  for (const auto& [bad, field] : cases) {
    EXPECT_EQ(CheckToolParams(bad), field) << FieldName(field);
    std::vector<std::byte> memory(ToolTracker::BytesNeeded(64, 48, ToolParams{}));
    Arena arena(memory);
    ToolTracker tracker;
    EXPECT_EQ(tracker.Init(64, 48, bad, arena), InitError::kBadParameter);
  }
  EXPECT_EQ(CheckToolParams(ToolParams{}), ToolField::kNone);
  EXPECT_STREQ(FieldName(ToolField::kMergeGapPx), "merge_gap_px");
}

TEST(ToolTracker, FailsInitOnATooSmallArenaInsteadOfOverrunning) {
  std::vector<std::byte> memory(1000);
  Arena arena(memory);
  ToolTracker tracker;
  EXPECT_EQ(tracker.Init(640, 480, ToolParams{}, arena), InitError::kArenaTooSmall);
}

}  // namespace
}  // namespace fs::vision
