// What --truth adds to the bench: the contact verdicts' confusion matrix (one event per labelled
// run of frames, a verdict window after it), the target error, and the per-frame tip error the
// CSV carries. Hand-made records pin the rules; the generator's contact clips (the suite fixture)
// check the whole chain.
#include "fs/bench/truth.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fs/bench/bench.h"

namespace fs::bench {
namespace {

constexpr int kWarmup = 9;  // n - 1 with the default window

size_t Column(Motion m) {
  for (size_t c = 0; c < MotionConfusion::kVerdicts.size(); ++c) {
    if (MotionConfusion::kVerdicts[c] == m) return c;
  }
  return MotionConfusion::kNoneColumn;
}

bool HasRow(const MotionConfusion& m, const std::string& event) {
  for (const MotionConfusion::Row& r : m.rows) {
    if (r.event == event) return true;
  }
  return false;
}

// The row's counts, zeros when there is no such row.
std::array<int, MotionConfusion::kNoneColumn + 1> Counts(const MotionConfusion& m,
                                                         const std::string& event) {
  for (const MotionConfusion::Row& r : m.rows) {
    if (r.event == event) return r.counts;
  }
  return {};
}

// `frames` records and truth rows with nothing in them.
struct Scripted {
  std::vector<FrameRecord> records;
  std::vector<TruthRow> truth;
  explicit Scripted(int frames) : records(static_cast<size_t>(frames)), truth(records.size()) {
    for (int i = 0; i < frames; ++i) {
      records[static_cast<size_t>(i)].frame = i;
      truth[static_cast<size_t>(i)].frame = i;
      truth[static_cast<size_t>(i)].event = "none";
    }
  }
  void Label(int from, int to, const std::string& event) {
    for (int i = from; i <= to; ++i) truth[static_cast<size_t>(i)].event = event;
  }
  void Verdict(int frame, Motion m) { records[static_cast<size_t>(frame)].motion = m; }
};

// Direction cues against the true tip-to-target direction (the wearer's metric).
Scripted CueScene() {
  Scripted s(6);
  for (TruthRow& t : s.truth) {
    t.tip_x = 300;
    t.tip_y = 300;
    t.target_x = 400;  // the target is right of the tip and a little above: "right" is right
    t.target_y = 280;
    t.target_area = 900;
  }
  return s;
}

// A 1920x1080 clip scaled to 640x360 (a third): each output pixel covers a 3x3 block, so the
// centre of block k (source pixel 3k + 1) is output pixel k, and areas shrink ninefold.
TEST(TruthScale, CoordinatesScaleAboutPixelCentresAndAreasByTheAreaRatio) {
  TruthRow row;
  row.tip_x = 3 * 100 + 1;
  row.tip_y = 3 * 50 + 1;
  row.target_x = 3 * 200 + 1;
  row.target_y = 1;
  row.target_area = 900;
  row.motion_px = 6;
  TruthRow none;  // no tip, no target: stays so
  std::vector<TruthRow> rows = {row, none};
  ScaleTruth(rows, 1920, 1080, 640, 360);
  EXPECT_DOUBLE_EQ(rows[0].tip_x, 100);
  EXPECT_DOUBLE_EQ(rows[0].tip_y, 50);
  EXPECT_DOUBLE_EQ(rows[0].target_x, 200);
  EXPECT_DOUBLE_EQ(rows[0].target_y, 0);
  EXPECT_DOUBLE_EQ(rows[0].target_area, 100);
  EXPECT_DOUBLE_EQ(rows[0].motion_px, 2);
  EXPECT_EQ(rows[1].tip_x, -1);
  EXPECT_EQ(rows[1].target_x, -1);
  EXPECT_EQ(rows[1].target_area, 0);
  // Not scaled: untouched.
  std::vector<TruthRow> same = {row};
  ScaleTruth(same, 640, 480, 640, 480);
  EXPECT_EQ(same[0].tip_x, row.tip_x);
}

TEST(TruthScale, ATruthMustCoverTheClipsFramesExactly) {
  std::vector<TruthRow> rows(60);
  for (int i = 0; i < 60; ++i) rows[static_cast<size_t>(i)].frame = i;
  EXPECT_TRUE(CheckTruthCoversClip("t.csv", rows, 60).ok());
  EXPECT_TRUE(CheckTruthCoversClip("t.csv", rows, -1).ok());  // a count the file does not say
  const Status s = CheckTruthCoversClip("t.csv", rows, 300);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(),
            "t.csv has rows for frames 0-59, the clip has 300 frames (the truth of another "
            "clip? give the clip's own .csv)");
}

TEST(TruthTips, TheQuartilesAreOrderedOrderStatisticsOfTheErrors) {
  // Tips 0..99 px off to the right of a truth at x = 100, one frame each, no warm-up.
  std::vector<FrameRecord> records(100);
  std::vector<TruthRow> truth(100);
  for (int i = 0; i < 100; ++i) {
    FrameRecord& r = records[static_cast<size_t>(i)];
    r.frame = i;
    r.tool = vision::ToolState::kTracking;
    r.tip = {100 + i, 200};
    truth[static_cast<size_t>(i)].frame = i;
    truth[static_cast<size_t>(i)].tip_x = 100;
    truth[static_cast<size_t>(i)].tip_y = 200;
  }
  const TipAccuracy a = CompareTips(records, truth, 0);
  EXPECT_EQ(a.detected, 100);
  EXPECT_DOUBLE_EQ(a.p10_px, 10);
  EXPECT_DOUBLE_EQ(a.q1_px, 25);
  EXPECT_DOUBLE_EQ(a.median_px, 50);
  EXPECT_DOUBLE_EQ(a.q3_px, 75);
  EXPECT_DOUBLE_EQ(a.p90_px, 90);
}

TEST(TruthCues, ACueTowardTheTargetOnItsLargerAxisIsRight) {
  Scripted s = CueScene();
  s.records[1].cue = firmware::Cue::kRight;
  const CueAccuracy c = CompareCues(s.records, s.truth, {});
  EXPECT_EQ(c.cues, 1);
  EXPECT_EQ(c.judged, 1);
  EXPECT_EQ(c.wrong, 0);
}

TEST(TruthCues, AwayFromTheTargetOrAlongTheSmallerAxisIsWrong) {
  Scripted s = CueScene();
  s.records[1].cue = firmware::Cue::kLeft;       // away
  s.records[2].cue = firmware::Cue::kUp;         // the right sign, but 20 px against 100 px across
  s.records[3].cue = firmware::Cue::kDown;       // both wrong
  s.records[4].cue = firmware::Cue::kOutOfView;  // not a direction cue: not counted
  const CueAccuracy c = CompareCues(s.records, s.truth, {});
  EXPECT_EQ(c.cues, 3);
  EXPECT_EQ(c.wrong, 3);
  EXPECT_EQ(c.no_truth, 0);
  EXPECT_DOUBLE_EQ(c.wrong_rate(), 1.0);
}

TEST(TruthCues, WithinHysteresisTheOtherAxisIsStillRight) {
  Scripted s = CueScene();
  s.truth[1].target_y = 220;  // e = (100, -80): up is within 1.3x of right
  s.records[1].cue = firmware::Cue::kUp;
  EXPECT_EQ(CompareCues(s.records, s.truth, {}).wrong, 0);
}

TEST(TruthCues, TheMountingIsUndoneBeforeJudging) {
  Scripted s = CueScene();
  s.records[1].cue = firmware::Cue::kDown;  // ring down = image right when mounted 90 deg
  CueJudge judge;
  judge.mounting = {90, false};
  EXPECT_EQ(CompareCues(s.records, s.truth, judge).wrong, 0);
  EXPECT_EQ(CompareCues(s.records, s.truth, {}).wrong, 1);
}

TEST(TruthCues, ACueFromATipOrTargetThatIsNotThereIsWrong) {
  Scripted s = CueScene();
  s.truth[1].tip_x = s.truth[1].tip_y = -1;
  s.truth[2].target_area = 0;
  s.records[1].cue = firmware::Cue::kRight;
  s.records[2].cue = firmware::Cue::kRight;
  const CueAccuracy c = CompareCues(s.records, s.truth, {});
  EXPECT_EQ(c.wrong, 2);
  EXPECT_EQ(c.no_truth, 2);
}

TEST(TruthCues, ATruthWithoutTargetsJudgesNothing) {
  Scripted s = CueScene();
  for (TruthRow& t : s.truth) t.target_area = 0;
  s.records[1].cue = firmware::Cue::kRight;
  const CueAccuracy c = CompareCues(s.records, s.truth, {});
  EXPECT_EQ(c.cues, 1);
  EXPECT_EQ(c.judged, 0);
  EXPECT_FALSE(c.has_rate());
}

TEST(TruthCues, ReachModeJudgesFromTheAimPoint) {
  Scripted s = CueScene();
  s.truth[1].tip_x = s.truth[1].tip_y = -1;  // no tool needed in reach mode
  s.records[1].cue = firmware::Cue::kUp;
  firmware::GuidanceParams g;
  g.mode = firmware::Mode::kReach;  // aim at the centre (320, 240): the target is 40 px below
  EXPECT_EQ(CompareCues(s.records, s.truth, CueJudgeFor(g, 640, 480)).wrong, 1);
  s.records[1].cue = firmware::Cue::kRight;  // e = (80, 40): right
  EXPECT_EQ(CompareCues(s.records, s.truth, CueJudgeFor(g, 640, 480)).wrong, 0);
}

TEST(TruthMotions, EachLabelledRunIsOneEventJudgedByTheFirstVerdictInItsWindow) {
  Scripted s(120);
  s.Label(10, 25, "bump");
  s.Label(60, 75, "miss");
  s.Verdict(12, Motion::kBump);
  s.Verdict(14, Motion::kMiss);      // a second verdict in the same window: not the answer
  s.Verdict(80, Motion::kRollLeft);  // 20 frames after the miss started: too late
  const MotionConfusion m = CompareMotions(s.records, s.truth);
  EXPECT_EQ(m.events, 2);
  EXPECT_EQ(m.correct, 1);
  EXPECT_DOUBLE_EQ(m.accuracy(), 0.5);
  EXPECT_EQ(m.unmatched, 2);  // frame 14 and frame 80
  EXPECT_TRUE(HasRow(m, "bump"));
  EXPECT_TRUE(HasRow(m, "miss"));
  EXPECT_EQ(Counts(m, "bump")[Column(Motion::kBump)], 1);
  EXPECT_EQ(Counts(m, "miss")[MotionConfusion::kNoneColumn], 1);
  // The four classes are always rows, in order, for sums over many clips.
  ASSERT_GE(m.rows.size(), 4u);
  EXPECT_EQ(m.rows[2].event, "roll_left");
  EXPECT_EQ(m.rows[3].event, "roll_right");
}

TEST(TruthMotions, TheWindowEndsFifteenFramesAfterTheEventStarted) {
  Scripted s(200);
  s.Label(20, 30, "roll_left");
  s.Verdict(20 + MotionConfusion::kWindowFrames, Motion::kRollLeft);  // the last frame in it
  s.Label(100, 110, "roll_right");
  s.Verdict(100 + MotionConfusion::kWindowFrames + 1, Motion::kRollRight);  // one past it
  s.Verdict(99, Motion::kRollRight);  // and one before it started
  const MotionConfusion m = CompareMotions(s.records, s.truth);
  EXPECT_EQ(m.events, 2);
  EXPECT_EQ(Counts(m, "roll_left")[Column(Motion::kRollLeft)], 1);
  EXPECT_EQ(Counts(m, "roll_right")[MotionConfusion::kNoneColumn], 1);
  EXPECT_EQ(m.unmatched, 2);
}

TEST(TruthMotions, UnsureIsNeverCorrectAndNoWrongSequenceButAWrongClassIs) {
  Scripted s(200);
  s.Label(10, 25, "bump");
  s.Verdict(12, Motion::kUnsure);  // said it did not know: no sequence
  s.Label(60, 75, "miss");
  s.Verdict(62, Motion::kBump);       // the wrong sequence
  s.Verdict(120, Motion::kRollLeft);  // a sequence with no event
  s.Verdict(150, Motion::kUnsure);    // an unsure with no event plays nothing either
  const MotionConfusion m = CompareMotions(s.records, s.truth);
  EXPECT_EQ(m.events, 2);
  EXPECT_EQ(m.correct, 0);
  EXPECT_EQ(m.unsure, 1);
  EXPECT_EQ(Counts(m, "bump")[Column(Motion::kUnsure)], 1);
  EXPECT_EQ(m.unmatched, 2);
  EXPECT_EQ(m.wrong_sequences, 2);    // frame 62 and frame 120
  EXPECT_FALSE(HasRow(m, "unsure"));  // no event is "unsure"
}

TEST(TruthMotions, AnUnknownLabelGetsARowOfItsOwn) {
  Scripted s(40);
  s.Label(5, 8, "spin");
  s.Verdict(6, Motion::kMiss);
  const MotionConfusion m = CompareMotions(s.records, s.truth);
  EXPECT_TRUE(HasRow(m, "spin"));
  EXPECT_EQ(Counts(m, "spin")[Column(Motion::kMiss)], 1);
  EXPECT_EQ(m.correct, 0);
}

TEST(TruthTargets, CentroidErrorOverFramesWhereBothSeeATarget) {
  Scripted s(4);
  for (TruthRow& t : s.truth) {
    t.target_x = 100;
    t.target_y = 100;
    t.target_area = 500;
  }
  s.truth[3].target_x = s.truth[3].target_y = -1;  // no target in the truth
  s.truth[3].target_area = 0;
  const auto seen = [&s](int i, float x, float y) {
    s.records[static_cast<size_t>(i)].target = true;
    s.records[static_cast<size_t>(i)].target_x = x;
    s.records[static_cast<size_t>(i)].target_y = y;
  };
  seen(0, 103, 104);  // 5 px off
  seen(1, 100, 101);  // 1 px off
  // frame 2: missed
  seen(3, 10, 10);  // not in the truth
  const TargetAccuracy a = CompareTargets(s.records, s.truth);
  EXPECT_EQ(a.frames, 3);
  EXPECT_EQ(a.detected, 2);
  EXPECT_EQ(a.false_seen, 1);
  EXPECT_DOUBLE_EQ(a.mean_px, 3.0);
  EXPECT_DOUBLE_EQ(a.median_px, 5.0);  // the upper middle of two
}

TEST(TruthTips, PerFrameErrorsAreTheOnesCompareTipsAverages) {
  Scripted s(14);
  for (size_t i = 0; i < s.truth.size(); ++i) {
    s.truth[i].tip_x = 300;
    s.truth[i].tip_y = 200;
    s.records[i].tool = vision::ToolState::kTracking;
    s.records[i].tip = {300 + static_cast<int>(i), 200};
  }
  s.records[11].tool = vision::ToolState::kNone;
  const std::vector<double> e = TipErrors(s.records, s.truth, kWarmup);
  ASSERT_EQ(e.size(), s.records.size());
  for (int i = 0; i < kWarmup; ++i) EXPECT_EQ(e[static_cast<size_t>(i)], -1) << i;
  EXPECT_EQ(e[9], 9);
  EXPECT_EQ(e[11], -1);
  const TipAccuracy a = CompareTips(s.records, s.truth, kWarmup);
  EXPECT_EQ(a.detected, 4);  // 9, 10, 12, 13
  EXPECT_DOUBLE_EQ(a.mean_px, (9 + 10 + 12 + 13) / 4.0);
}

TEST(TruthCsv, ReadsTheGeneratorsRowsAndRefusesFrameNumbersOutsideInt) {
  const std::string header =
      "frame,tip_x,tip_y,target_x,target_y,target_area,phase,event,motion_px\n";
  std::vector<TruthRow> rows;
  ASSERT_TRUE(ReadTruthText(header + "0,468.0,349.0,256.7,153.0,736,approach,none,0.00\n"
                                     "2147483647,-1,-1,-1,-1,0,lost,none,1.5\n",
                            "gt.csv", rows)
                  .ok());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].frame, 0);
  EXPECT_DOUBLE_EQ(rows[0].tip_x, 468.0);
  EXPECT_EQ(rows[0].phase, "approach");
  EXPECT_EQ(rows[1].frame, 2147483647);
  // 2^31 and 1e10 do not fit an int (the conversion was undefined: tests/fuzz found it);
  // negatives and fractions are no frame numbers either.
  for (const std::string frame : {"2147483648", "1e10", "-1", "2.5"}) {
    const Status s = ReadTruthText(header + frame + ",1,1,1,1,1,approach,none,0\n", "gt.csv", rows);
    EXPECT_EQ(s.message(),
              "gt.csv:2: frame '" + frame + "' is not a whole number 0..2147483647 (fix the row)");
  }
}

TEST(TruthCsv, FormattedRowsReadBackAsWritten) {
  TruthRow contact;
  contact.frame = 12;
  contact.tip_x = 410;
  contact.tip_y = 356;
  contact.target_x = 380.3;
  contact.target_y = 301.7;
  contact.target_area = 2214;
  contact.phase = "contact";
  contact.event = "roll_left";
  contact.motion_px = 3.46;
  const std::vector<TruthRow> written = {contact, TruthRow{}};
  std::string text = std::string(kTruthCsvHeader) + "\n";
  for (const TruthRow& r : written) text += FormatTruthRow(r) + "\n";
  std::vector<TruthRow> read;
  const Status s = ReadTruthText(text, "gt.csv", read);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(FormatTruthRow(read[i]), FormatTruthRow(written[i])) << "row " << i;
    EXPECT_EQ(read[i].phase, written[i].phase);
    EXPECT_DOUBLE_EQ(read[i].motion_px, written[i].motion_px);
  }
}

// ---- the generator's contact clips (fs_generate_suite) ----

struct Replayed {
  std::unique_ptr<Bench> bench;
  std::vector<TruthRow> truth;
  TruthComparison compared;
};

Replayed Replay(const std::string& clip) {
  const std::string base = std::string(FS_SUITE_DIR) + "/" + clip;
  Replayed run;
  auto bench_made = Bench::Open({.video = base + ".avi", .preload = true}, {});
  const Status opened = bench_made.status();
  if (bench_made.ok()) run.bench = std::move(bench_made).value();
  EXPECT_TRUE(opened.ok()) << opened.message();
  if (!opened.ok()) return run;
  EXPECT_TRUE(run.bench->Preload().ok());
  run.bench->RunPreloaded(1);
  EXPECT_TRUE(ReadTruth(base + ".csv", run.truth).ok());
  run.compared = CompareWithTruth(run.bench->records(), run.truth, kWarmup);
  return run;
}

const char* const kContactClasses[] = {"miss", "bump", "roll_left", "roll_right"};

// The comparison of a clip, replayed once per test binary (the bench's frames are not kept).
const TruthComparison& Compared(const std::string& clip) {
  static std::map<std::string, TruthComparison> cache;
  if (auto it = cache.find(clip); it != cache.end()) return it->second;
  return cache.emplace(clip, Replay(clip).compared).first->second;
}

TEST(TruthOnContactClips, EveryVerdictIsOnTheDiagonal) {
  for (const std::string event : kContactClasses) {
    const MotionConfusion& m = Compared("contact_" + event).motion;
    EXPECT_EQ(m.events, 1) << event;
    EXPECT_EQ(m.correct, 1) << event;
    EXPECT_EQ(m.unmatched, 0) << event;
    for (const MotionConfusion::Row& r : m.rows) {
      for (size_t c = 0; c < r.counts.size(); ++c) {
        const bool diagonal = r.event == event && c < MotionConfusion::kVerdicts.size() &&
                              MotionName(MotionConfusion::kVerdicts[c]) == event;
        EXPECT_EQ(r.counts[c], diagonal ? 1 : 0) << event << " row " << r.event << " col " << c;
      }
    }
  }
}

// Two chroma-grid cells: the finder thresholds the 2x2-subsampled chroma, and the truth is the
// target's rendered pixels before blur and JPEG, whose colour spreads beyond it. Measured on these
// clips (2026-12-18, printed): means 2.4-2.8 px, medians 2.3-2.5 px, so the bound is today's
// worst + 1.2 px.
constexpr double kTargetErrorPx = 4.0;

TEST(TruthOnContactClips, TheTargetCentroidIsWithinAFewPixels) {
  for (const std::string event : kContactClasses) {
    const TargetAccuracy& t = Compared("contact_" + event).target;
    EXPECT_GT(t.frames, 150) << event;  // the miss leaves the view
    // Misses are slivers at the edge of the view, below the finder's minimum area, and a
    // target coming into view is acquired once target.acquire_area (400 px) of it is in (stop
    // 32: roll_right's target enters from the edge, 193 of 213 frames; 95 % before), and
    // once clear of the frame's edge, target.acquire_margin_px (stop 36: 181 of 213; the bound
    // leaves 3 % for the clip as Debian 13's OpenCV writes it).
    EXPECT_GE(t.detected, t.frames * 82 / 100) << event;
    EXPECT_EQ(t.false_seen, 0) << event;
    std::printf("  %-11s target seen on %d of %d frames, error mean %.2f px, median %.2f px\n",
                event.c_str(), t.detected, t.frames, t.mean_px, t.median_px);
    EXPECT_LT(t.mean_px, kTargetErrorPx) << event;
    EXPECT_LT(t.median_px, kTargetErrorPx) << event;
  }
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(TruthOnContactClips, TheCsvErrColumnAveragesToCompareTipsMean) {
  const Replayed run = Replay("contact_bump");
  const auto csv = std::filesystem::temp_directory_path() / "fs_truth_test.csv";
  ASSERT_TRUE(run.bench->WriteCsv(csv.string(), run.compared.err_px).ok());
  const auto rows = ReadCsv(csv.string());
  std::filesystem::remove(csv);
  ASSERT_EQ(rows.size(), run.bench->records().size() + 1);
  ASSERT_EQ(rows[0].back(), "err_px");
  double sum = 0;
  int counted = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size()) << "row " << i;
    const double e = std::stod(rows[i].back());
    if (i - 1 < static_cast<size_t>(kWarmup) || rows[i][1] == "0") {
      EXPECT_EQ(e, -1) << "warm-up or no tip, row " << i;
    }
    if (e < 0) continue;
    sum += e;
    ++counted;
  }
  const TipAccuracy& tip = run.compared.tip;
  EXPECT_EQ(counted, tip.detected);
  ASSERT_GT(counted, 100);
  EXPECT_NEAR(sum / counted, tip.mean_px, 1e-3);
  // Without truth, the CSV keeps its columns (design §10).
  const auto plain = std::filesystem::temp_directory_path() / "fs_truth_test_plain.csv";
  ASSERT_TRUE(run.bench->WriteCsv(plain.string()).ok());
  const auto rows_plain = ReadCsv(plain.string());
  std::filesystem::remove(plain);
  ASSERT_EQ(rows_plain[0].back(), "reason");
  // The reason goes with the state: "ok" exactly on the frames whose tip was seen.
  int seen = 0;
  for (size_t i = 1; i < rows_plain.size(); ++i) {
    const bool tracking = rows_plain[i][1] == "1" && rows_plain[i][4] == "0";
    EXPECT_EQ(rows_plain[i].back() == "ok", tracking)
        << "row " << i << ": " << rows_plain[i].back();
    seen += tracking;
  }
  EXPECT_GT(seen, 100);
}

TEST(TruthOnContactClips, TheSummaryCarriesTheTruthFields) {
  const Replayed run = Replay("contact_roll_right");
  const auto path = std::filesystem::temp_directory_path() / "fs_truth_test.json";
  ASSERT_TRUE(run.bench->WriteSummary(path.string(), &run.compared).ok());
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::filesystem::remove(path);
  EXPECT_EQ(j["schema"].get<int>(), 1);
  EXPECT_EQ(j["command"], "bench");
  EXPECT_FALSE(j["version"].get<std::string>().empty());
  // The effective configuration, every key as --set takes it.
  EXPECT_EQ(j["config"].size(), firmware::Keys().size());
  EXPECT_EQ(j["config"]["tool.h"], "13");
  EXPECT_EQ(j["config"]["camera.exposure"], "lock");
  // The tracker's reasons count every frame once; "ok" is the frames whose tip was seen.
  const nlohmann::json& reasons = j["perception"]["tool_reasons"];
  int64_t all = 0, seen = 0;
  for (const firmware::FrameRecord& r : run.bench->records()) {
    seen += r.tool == vision::ToolState::kTracking;
  }
  for (const auto& [reason, count] : reasons.items()) all += count.get<int64_t>();
  EXPECT_EQ(all, static_cast<int64_t>(run.bench->records().size()));
  EXPECT_EQ(reasons.value("ok", 0), seen);
  EXPECT_GT(seen, 20);
  EXPECT_GT(reasons.value("warming_up", 0), 0);
  const nlohmann::json& t = j["truth"];
  // Pixel figures to 0.01 px: what a mean of whole-pixel tips can mean.
  const auto px = [](double v) { return std::round(v * 100.0) / 100.0; };
  EXPECT_DOUBLE_EQ(t["tip_err_px"]["mean"].get<double>(), px(run.compared.tip.mean_px));
  EXPECT_DOUBLE_EQ(t["tip_err_px"]["q1"].get<double>(), px(run.compared.tip.q1_px));
  EXPECT_DOUBLE_EQ(t["tip_err_px"]["q3"].get<double>(), px(run.compared.tip.q3_px));
  EXPECT_DOUBLE_EQ(t["target_err_px"]["mean"].get<double>(), px(run.compared.target.mean_px));
  EXPECT_DOUBLE_EQ(t["target_err_px"]["median"].get<double>(), px(run.compared.target.median_px));
  EXPECT_EQ(t["target_frames"].get<int>(), run.compared.target.frames);
  EXPECT_GT(t["target_detect_rate"].get<double>(), 0.82);  // 181 of 213 (above)
  EXPECT_EQ(t["motion_confusion"]["window_frames"].get<int>(), MotionConfusion::kWindowFrames);
  EXPECT_EQ(t["motion_confusion"]["columns"].size(), 6u);  // four classes, unsure, none
  EXPECT_EQ(t["motion_confusion"]["rows"]["roll_right"]["roll_right"].get<int>(), 1);
  EXPECT_EQ(t["motion_confusion"]["rows"]["roll_right"]["none"].get<int>(), 0);
  EXPECT_EQ(t["motion_events"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(t["motion_accuracy"].get<double>(), 1.0);
  EXPECT_EQ(t["motion_unmatched_verdicts"].get<int>(), 0);
  EXPECT_EQ(t["motion_unsure"].get<int>(), 0);
  EXPECT_EQ(t["wrong_sequences"].get<int>(), 0);
}

}  // namespace
}  // namespace fs::bench
