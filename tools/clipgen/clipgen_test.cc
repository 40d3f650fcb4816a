#include "fs/clipgen/clipgen.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "fs/base/frame_size.h"
#include "fs/base/status.h"
#include "fs/bench/truth_file.h"

namespace fs::clipgen {
namespace {

// Short clips keep the whole test to a few seconds (tens in a debug build).
constexpr int kShortClip = 12;
constexpr int kContactClip = 90;  // the contact timeline shrinks to fit, without the waving

struct Rendered {
  cv::Mat bgr;
  bench::TruthRow truth;
  cv::Mat tool_mask;
  cv::Mat attached_mask;
  cv::Mat target_mask;
};

ClipSpec Spec(ClipType type, uint32_t seed, int frames) {
  ClipSpec spec;
  spec.name = "test";
  spec.type = type;
  spec.seed = seed;
  spec.frames = frames;
  return spec;
}

std::vector<Rendered> Render(const ClipSpec& spec) {
  ClipGenerator generator(spec);
  std::vector<Rendered> out;
  Rendered r;
  while (generator.Next(r.bgr, r.truth)) {
    out.push_back({r.bgr.clone(), r.truth, generator.tool_mask().clone(),
                   generator.attached_mask().clone(), generator.target_mask().clone()});
  }
  return out;
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Mean absolute grey-level change between consecutive frames, over the pixels that mask_of()
// selects in both.
double MeanChange(const std::vector<Rendered>& clip, auto mask_of) {
  double sum = 0;
  int count = 0;
  for (size_t i = 1; i < clip.size(); ++i) {
    cv::Mat prev, cur, diff;
    cv::cvtColor(clip[i - 1].bgr, prev, cv::COLOR_BGR2GRAY);
    cv::cvtColor(clip[i].bgr, cur, cv::COLOR_BGR2GRAY);
    cv::absdiff(prev, cur, diff);
    const cv::Mat mask = mask_of(clip[i - 1]) & mask_of(clip[i]);
    sum += cv::sum(diff & mask)[0];
    count += cv::countNonZero(mask);
  }
  return count > 0 ? sum / count : -1;
}

// The tool without its anti-aliased rim (2 px in), where only wobble and noise change it.
cv::Mat ToolCore(const Rendered& r) {
  cv::Mat core;
  cv::erode(r.tool_mask, core, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  return core;
}

// Everything that is desk: not tool, not finger (with a margin), not target.
cv::Mat Background(const Rendered& r) {
  cv::Mat near_hand;
  cv::dilate(r.attached_mask, near_hand, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9)));
  return ~(near_hand | r.target_mask);
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

TEST(ClipGenerator, SameSpecAndSeedGiveByteIdenticalFramesAndTruth) {
  const ClipSpec spec = Spec(ClipType::kDemo, 7, 24);  // waving with a target, then approach
  const std::vector<Rendered> a = Render(spec);
  const std::vector<Rendered> b = Render(spec);
  ASSERT_EQ(a.size(), 24u);
  ASSERT_EQ(b.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(SameBytes(a[i].bgr, b[i].bgr)) << "frame " << i;
    EXPECT_EQ(FormatTruthRow(a[i].truth), FormatTruthRow(b[i].truth)) << "frame " << i;
  }
}

TEST(ClipGenerator, DifferentSeedsGiveDifferentFrames) {
  const std::vector<Rendered> a = Render(Spec(ClipType::kChecker, 1, 2));
  const std::vector<Rendered> b = Render(Spec(ClipType::kChecker, 2, 2));
  cv::Mat diff;
  cv::absdiff(a[1].bgr, b[1].bgr, diff);
  EXPECT_GT(cv::mean(diff)[0], 20);
  EXPECT_NE(FormatTruthRow(a[1].truth), FormatTruthRow(b[1].truth));
}

TEST(ClipGenerator, TipIsTheToolPixelFarthestFromTheHandCorner) {
  for (const Hand hand : {Hand::kRight, Hand::kLeft}) {
    ClipSpec spec = Spec(ClipType::kChecker, 3, 4);
    spec.hand = hand;
    const cv::Point2d corner(hand == Hand::kRight ? spec.width - 1 : 0, spec.height - 1);
    for (const Rendered& r : Render(spec)) {
      const cv::Point tip(static_cast<int>(r.truth.tip_x), static_cast<int>(r.truth.tip_y));
      ASSERT_GT(r.tool_mask.at<uchar>(tip), 0) << "tip off the tool, frame " << r.truth.frame;
      const double tip_distance = std::hypot(tip.x - corner.x, tip.y - corner.y);
      std::vector<cv::Point> tool;
      cv::findNonZero(r.tool_mask, tool);
      for (const cv::Point& p : tool) {
        ASSERT_LE(std::hypot(p.x - corner.x, p.y - corner.y), tip_distance);
      }
      // Near posture: the tip reaches about half-way from the corner to the image centre.
      const double to_centre = std::hypot(spec.width / 2.0, spec.height / 2.0);
      EXPECT_GT(tip_distance, 0.4 * to_centre);
      EXPECT_LT(tip_distance, 0.65 * to_centre);
      EXPECT_EQ(tip.x > spec.width / 2, hand == Hand::kRight) << "tool enters from the hand side";
      EXPECT_GT(tip.y, spec.height / 2);
    }
  }
}

TEST(ClipGenerator, ToolStaysNearlyConstantWhileTheCheckerboardSweepsPast) {
  const std::vector<Rendered> clip = Render(Spec(ClipType::kChecker, 4, kShortClip));
  for (const Rendered& r : clip) EXPECT_GT(r.truth.motion_px, r.truth.frame > 0 ? 2.0 : -1.0);
  const double tool = MeanChange(clip, ToolCore);
  const double desk = MeanChange(clip, Background);
  EXPECT_GE(tool, 0);
  EXPECT_LT(tool, 6) << "the tool must stay well inside the detector's h = 13";
  EXPECT_GT(desk, 20) << "the background must move well past h = 13";
}

TEST(ClipGenerator, StaticAndPlainClipsChangeLittleAnywhere) {
  for (const ClipType type : {ClipType::kStatic, ClipType::kPlain}) {
    const std::vector<Rendered> clip = Render(Spec(type, 5, kShortClip));
    EXPECT_LT(MeanChange(clip, ToolCore), 6) << ToString(type);
    EXPECT_LT(MeanChange(clip, Background), 6) << ToString(type);
    if (type == ClipType::kStatic) {
      for (const Rendered& r : clip) EXPECT_EQ(r.truth.motion_px, 0);
    }
  }
}

TEST(ClipGenerator, ContactClipsCarryTheirPhasesEventsAndTargetMotion) {
  struct Case {
    ClipType type;
    std::string_view event;
  };
  for (const Case c : {Case{ClipType::kContactMiss, "miss"}, Case{ClipType::kContactBump, "bump"},
                       Case{ClipType::kContactRollLeft, "roll_left"},
                       Case{ClipType::kContactRollRight, "roll_right"}}) {
    SCOPED_TRACE(std::string(c.event));
    // Half size: the geometry scales with the width, and the render costs a quarter.
    ClipSpec spec = Spec(c.type, 6, kContactClip);
    spec.width = 320;
    spec.height = 240;
    const double k = ReferenceScale(spec.width);
    const std::vector<Rendered> clip = Render(spec);
    // Phases run approach -> contact -> after; the event names exactly the contact frames.
    std::vector<const bench::TruthRow*> contact;
    std::string last_phase = "approach";
    for (const Rendered& r : clip) {
      const std::string& phase = r.truth.phase;
      ASSERT_TRUE(phase == "approach" || phase == "contact" || phase == "after") << phase;
      if (phase != last_phase) {
        EXPECT_TRUE((last_phase == "approach" && phase == "contact") ||
                    (last_phase == "contact" && phase == "after"))
            << last_phase << " -> " << phase;
      }
      last_phase = phase;
      EXPECT_EQ(r.truth.event, phase == "contact" ? c.event : "none");
      if (phase == "contact") contact.push_back(&r.truth);
    }
    ASSERT_GE(contact.size(), 2u);
    EXPECT_EQ(last_phase, "after");

    // At contact the target sits just beyond the tip.
    const bench::TruthRow& first = *contact.front();
    ASSERT_GT(first.target_area, 0);
    EXPECT_LT(std::hypot(first.target_x - first.tip_x, first.target_y - first.tip_y), 60 * k);

    const bench::TruthRow& last = *contact.back();
    const bench::TruthRow& end = clip.back().truth;
    if (c.type == ClipType::kContactMiss) {
      EXPECT_EQ(end.target_area, 0) << "the target slid out of view behind the tool";
    } else if (c.type == ClipType::kContactBump) {
      EXPECT_LT(last.target_area, 0.85 * first.target_area) << "pushed away, it shrinks";
      // Still in line with the tool: the target moved away from the hand corner.
      EXPECT_LT(last.target_x, first.target_x);
      EXPECT_LT(last.target_y, first.target_y);
    } else {
      const double dx = last.target_x - first.target_x;
      EXPECT_GT(std::abs(dx), 40 * k);
      EXPECT_EQ(dx < 0, c.type == ClipType::kContactRollLeft);
    }
  }
}

TEST(ClipGenerator, NonContactClipsHaveNoPhaseOrEvent) {
  for (const Rendered& r : Render(Spec(ClipType::kChecker, 8, 3))) {
    EXPECT_EQ(r.truth.phase, "none");
    EXPECT_EQ(r.truth.event, "none");
    EXPECT_EQ(r.truth.target_area, 0);
    EXPECT_EQ(r.truth.target_x, -1);
  }
}

TEST(ClipGenerator, InvalidSpecRendersNothing) {
  ClipSpec spec = Spec(ClipType::kChecker, 1, 10);
  spec.width = 641;
  ASSERT_EQ(ValidateSpec(spec).code(), StatusCode::kInvalidArgument);
  ClipGenerator generator(spec);
  cv::Mat frame;
  bench::TruthRow row;
  EXPECT_FALSE(generator.Next(frame, row));
}

TEST(WriteClip, RoundTripsThroughVideoCapture) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fs_clipgen_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ClipSpec spec = Spec(ClipType::kContactRollLeft, 9, 24);
  spec.width = 320;
  spec.height = 240;
  const std::string video = (dir / "clip.avi").string();
  const std::string csv = (dir / "clip.csv").string();
  const Result<WriteReport> report = WriteClip(spec, video, csv);
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_EQ(report->frames, 24);

  cv::VideoCapture capture(video);
  ASSERT_TRUE(capture.isOpened());
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_COUNT), 24);
  int frames = 0;
  cv::Mat frame;
  while (capture.read(frame)) {
    EXPECT_EQ(frame.size(), cv::Size(320, 240));
    ++frames;
  }
  EXPECT_EQ(frames, 24);

  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, bench::kTruthCsvHeader);
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 24);

  // The same spec writes the same bytes (the built-in encoder, one stripe).
  const std::string again = (dir / "again.avi").string();
  const Result<WriteReport> again_report = WriteClip(spec, again, (dir / "again.csv").string());
  ASSERT_TRUE(again_report.ok()) << again_report.status().message();
  EXPECT_EQ(ReadFile(video), ReadFile(again));
  EXPECT_EQ(ReadFile(csv), ReadFile(dir / "again.csv"));
  std::filesystem::remove_all(dir);
}

TEST(WriteClip, ReportsAnUnwritablePath) {
  const Result<WriteReport> written =
      WriteClip(Spec(ClipType::kChecker, 1, 2), "/nonexistent-dir/x.avi", "/nonexistent-dir/x.csv");
  EXPECT_EQ(written.status().code(), StatusCode::kUnavailable);
  const std::string& error = written.status().message();
  EXPECT_NE(error.find("/nonexistent-dir/x.avi"), std::string::npos) << error;
  EXPECT_NE(error.find("check that the folder exists and is writable"), std::string::npos) << error;
}

TEST(WriteClip, RefusesAnInvalidSpecBeforeOpeningAnyFile) {
  ClipSpec spec = Spec(ClipType::kContactBump, 1, 10);  // contact clips need 20 frames
  const Result<WriteReport> written =
      WriteClip(spec, "/nonexistent-dir/x.avi", "/nonexistent-dir/x.csv");
  EXPECT_EQ(written.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(written.status().message(),
            "bad clip spec: frames must be 20..100000 for a contact_bump clip (got 10)");
}

TEST(TruthCsv, RowsUseTheDocumentedColumnsAndPrecision) {
  EXPECT_EQ(bench::kTruthCsvHeader,
            "frame,tip_x,tip_y,target_x,target_y,target_area,phase,event,motion_px");
  bench::TruthRow row;
  row.frame = 12;
  row.tip_x = 410;
  row.tip_y = 356;
  row.target_x = 380.26;
  row.target_y = 301.74;
  row.target_area = 2214;
  row.phase = "contact";
  row.event = "roll_left";
  row.motion_px = 3.456;
  EXPECT_EQ(FormatTruthRow(row), "12,410.0,356.0,380.3,301.7,2214,contact,roll_left,3.46");
  // What the generator writes for frame 0 of a clip without tool or target.
  EXPECT_EQ(FormatTruthRow(bench::TruthRow{.phase = "none", .event = "none", .motion_px = 0}),
            "0,-1.0,-1.0,-1.0,-1.0,0,none,none,0.00");
  // A row with nothing known: the reader's values for columns a file does not have.
  EXPECT_EQ(FormatTruthRow(bench::TruthRow{}), "0,-1.0,-1.0,-1.0,-1.0,0,,,-1.00");
}

TEST(StandardSuite, HasTheNamedClipsWithValidSpecs) {
  const std::vector<ClipSpec> suite = StandardSuite();
  const std::set<std::string> expected = {"checker_spoon_near",
                                          "checker_spoon_far",
                                          "checker_thin_spoon_near",
                                          "checker_fork_near",
                                          "checker_fork_far",
                                          "checker_spoon_left_hand",
                                          "checker_spoon_dim",
                                          "photo_spoon_near",
                                          "plain_spoon_near",
                                          "slowing_spoon_near",
                                          "static_spoon_near",
                                          "contact_miss",
                                          "contact_bump",
                                          "contact_roll_left",
                                          "contact_roll_right",
                                          "demo"};
  std::set<std::string> names;
  std::set<uint32_t> seeds;
  for (const ClipSpec& s : suite) {
    names.insert(s.name);
    seeds.insert(s.seed);
    EXPECT_TRUE(ValidateSpec(s).ok()) << s.name << ": " << ValidateSpec(s).message();
    EXPECT_FALSE(s.description.empty()) << s.name;
    ASSERT_TRUE(FindInSuite(s.name).ok()) << s.name;
    EXPECT_EQ(FindInSuite(s.name)->seed, s.seed);
  }
  EXPECT_EQ(names, expected);
  EXPECT_EQ(seeds.size(), suite.size());
  const Result<ClipSpec> missing = FindInSuite("no_such_clip");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("fs_clipgen --list shows the names"), std::string::npos)
      << missing.status().message();
  EXPECT_EQ(FindInSuite("contact_bump")->frames, 240);
  EXPECT_EQ(FindInSuite("checker_spoon_left_hand")->hand, Hand::kLeft);
}

TEST(Names, ParseWhatToStringPrints) {
  for (const ClipSpec& s : StandardSuite()) {
    EXPECT_EQ(ParseClipType(ToString(s.type)), s.type);
  }
  for (const ToolKind t : {ToolKind::kSpoon, ToolKind::kThinSpoon, ToolKind::kFork}) {
    EXPECT_EQ(ParseToolKind(ToString(t)), t);
  }
  EXPECT_EQ(ParseDistance("far"), Distance::kFar);
  EXPECT_EQ(ParseLight("dim"), Light::kDim);
  EXPECT_EQ(ParseHand("left"), Hand::kLeft);
  EXPECT_EQ(ToString(ClipType::kContactRollLeft), "contact_roll_left");
  EXPECT_FALSE(ParseClipType("chess").has_value());
}

}  // namespace
}  // namespace fs::clipgen
