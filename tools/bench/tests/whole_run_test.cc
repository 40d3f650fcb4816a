// Whole runs of the bench on generated clips with known ground truth (tools/clipgen's suite
// from its scoring seeds, made by the fs_generate_scoring_suite fixture: no default was tuned on
// these clips): tip accuracy against the paper's figures, no made-up tips where the method
// cannot work, contact events and their Table I sequences.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fs/bench/bench.h"
#include "fs/bench/truth.h"

namespace fs::bench {
namespace {

using firmware::Cue;
using firmware::CueName;

constexpr double kPaperNearMeanPx = 23.4;  // seed 001, h = 13, k = 11, 7 cm
constexpr double kPaperFarMeanPx = 68.4;   // 10.5 cm

struct Replayed {
  std::vector<FrameRecord> records;
  std::vector<drivers::Edge> edges;
  std::vector<TruthRow> truth;
  TipAccuracy accuracy;
};

Replayed Replay(const std::string& clip, const std::vector<std::string>& sets = {}) {
  const std::string base = std::string(FS_SUITE_DIR) + "/" + clip;
  Config config;
  for (const std::string& s : sets) EXPECT_TRUE(firmware::ApplyAssignment(config, s).ok()) << s;
  Replayed run;
  std::unique_ptr<Bench> bench;
  auto bench_made = Bench::Open({.video = base + ".avi", .preload = true}, config);
  const Status opened = bench_made.status();
  if (bench_made.ok()) bench = std::move(bench_made).value();
  EXPECT_TRUE(opened.ok()) << opened.message();
  if (!opened.ok()) return run;
  EXPECT_TRUE(bench->Preload().ok());
  bench->RunPreloaded(1);
  run.records = bench->records();
  run.edges.assign(bench->edges().begin(), bench->edges().end());
  EXPECT_TRUE(ReadTruth(base + ".csv", run.truth).ok());
  run.accuracy = CompareTips(run.records, run.truth, config.vision.tool.n - 1);
  return run;
}

double DetectRate(const TipAccuracy& a) {
  return a.frames > 0 ? static_cast<double>(a.detected) / a.frames : 0;
}

TEST(WholeRun, SpoonNearIsFoundMoreAccuratelyThanInThePaper) {
  const Replayed run = Replay("checker_spoon_near");
  EXPECT_GE(DetectRate(run.accuracy), 0.95);
  EXPECT_LT(run.accuracy.mean_px, kPaperNearMeanPx);
  EXPECT_LE(run.accuracy.wrong, run.accuracy.frames / 50);
}

TEST(WholeRun, SpoonFarIsFoundMoreAccuratelyThanInThePaper) {
  const Replayed run = Replay("checker_spoon_far");
  EXPECT_GE(DetectRate(run.accuracy), 0.95);
  EXPECT_LT(run.accuracy.mean_px, kPaperFarMeanPx);
}

TEST(WholeRun, LeftHandedWearersTipIsFarthestFromTheLeftCorner) {
  const Replayed run = Replay("checker_spoon_left_hand", {"tool.hand=left"});
  EXPECT_GE(DetectRate(run.accuracy), 0.95);
  EXPECT_LT(run.accuracy.mean_px, kPaperNearMeanPx);
}

TEST(WholeRun, RealPhotoBackgroundsKeepTheMedianErrorSmall) {
  const Replayed run = Replay("photo_spoon_near");
  // Measured 0.90: the tip is first believed on frame 9, but seen a third time (confirmed,
  // tool.confirm_frames) only on frame 39; every frame from there on has it, none 50 px off.
  EXPECT_GE(DetectRate(run.accuracy), 0.85);
  EXPECT_LE(run.accuracy.wrong, run.accuracy.frames / 50);
  EXPECT_LT(run.accuracy.median_px, kPaperNearMeanPx);
}

// The k = 11 opening erases tines and thin necks (the paper's fork problem); the thin parts of
// persistently still pixels bring them back. The goal: a fork's mean error <= 15 px.
TEST(WholeRun, AForksTipIsAtTheEndOfItsTines) {
  const Replayed run = Replay("checker_fork_near");
  EXPECT_GE(DetectRate(run.accuracy), 0.95);
  EXPECT_LT(run.accuracy.mean_px, 15.0);
  EXPECT_LE(run.accuracy.wrong, run.accuracy.frames / 20);
  // The paper's mask: no thin parts and no walk out along the tines (since stop 37 the walk
  // alone finds most of these tines: 19.9 px mean).
  const Replayed paper = Replay("checker_fork_near", {"tool.thin_k=0", "tool.tine_px=0"});
  EXPECT_GT(paper.accuracy.mean_px, 25.0) << "the opening alone should lose the tines";
}

TEST(WholeRun, AThinNeckDoesNotCutTheBowlOff) {
  const Replayed run = Replay("checker_thin_spoon_near");
  EXPECT_GE(DetectRate(run.accuracy), 0.95);
  EXPECT_LT(run.accuracy.mean_px, 15.0);
}

TEST(WholeRun, APlainSurfaceGivesNoTipAtAll) {
  const Replayed run = Replay("plain_spoon_near");
  EXPECT_GT(run.accuracy.frames, 200);
  EXPECT_EQ(run.accuracy.detected, 0);
}

TEST(WholeRun, AStillCameraGivesNoTipAtAll) {
  const Replayed run = Replay("static_spoon_near");
  EXPECT_GT(run.accuracy.frames, 200);
  EXPECT_EQ(run.accuracy.detected, 0);
}

TEST(WholeRun, ThresholdOneDetectsNothingAsInThePaper) {
  const Replayed run = Replay("checker_spoon_near", {"tool.h=1"});
  EXPECT_EQ(run.accuracy.detected, 0);
}

TEST(WholeRun, WhenTheHandStopsTheTipIsHeldNotMadeUp) {
  const Replayed run = Replay("slowing_spoon_near");
  int still = 0;
  for (size_t i = 0; i < run.records.size() && i < run.truth.size(); ++i) {
    // Frames well after the hand stopped (the mean window has caught up).
    if (i < 20 || run.truth[i - 15].motion_px > 0.2 || run.truth[i].motion_px > 0.2) continue;
    ++still;
    EXPECT_NE(run.records[i].tool, vision::ToolState::kTracking) << "frame " << i;
  }
  EXPECT_GT(still, 30);
  EXPECT_LE(run.accuracy.wrong, run.accuracy.frames / 20);
}

TEST(WholeRun, ContactEventsGiveTheirTableOneSequence) {
  for (const std::string event : {"miss", "bump", "roll_left", "roll_right"}) {
    const Replayed run = Replay("contact_" + event);
    Motion first = Motion::kNone;
    Cue cue = Cue::kNone;
    int at = -1;
    for (const FrameRecord& r : run.records) {
      if (r.motion != Motion::kNone) {
        first = r.motion;
        cue = r.cue;
        at = r.frame;
        break;
      }
    }
    int truth_at = -1;
    for (const TruthRow& t : run.truth) {
      if (t.event == event) {
        truth_at = t.frame;
        break;
      }
    }
    EXPECT_STREQ(MotionName(first), event.c_str());
    EXPECT_STREQ(CueName(cue), event.c_str());  // the corrective sequence is named for it
    EXPECT_GE(at, truth_at) << event;           // not before it happened
    EXPECT_LE(at, truth_at + 15) << event;      // and within half a second
  }
}

TEST(WholeRun, AReplayGivesTheSameEdgesEveryTime) {
  const Replayed a = Replay("demo");
  const Replayed b = Replay("demo");
  ASSERT_GT(a.edges.size(), 10u);
  EXPECT_EQ(a.edges, b.edges);
  for (size_t i = 1; i < a.edges.size(); ++i) EXPECT_GE(a.edges[i].t_us, a.edges[i - 1].t_us);
}

}  // namespace
}  // namespace fs::bench
