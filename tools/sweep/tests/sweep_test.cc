// The parameter sweep (seed 001 §2.2.1) on short generated clips: every file written, one CSV
// row per clip x setting, the paper's qualitative result (h = 1 finds nothing, h = 13, k = 11
// finds the tip well), and results that do not depend on the thread count.
#include "fs/sweep/sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/clipgen/clipgen.h"
#include "fs/firmware/config.h"
#include "fs/firmware/summary.h"

namespace fs::sweep {
namespace {

constexpr int kClipFrames = 90;
// The paper's mean tip error at 7 cm (seed 001, h = 13, k = 11): the sweep's default cell must
// do at least as well on the near spoon (the whole-run tests measure about 5 px there).
constexpr double kGoodMeanPx = 23.4;

namespace stdfs = std::filesystem;

// Two short suite clips and the 2x2 sweep on two threads, each made on first use and kept for
// the rest of the program (ctest runs every test in a process of its own, possibly in parallel:
// the directory is per process).
class SweepTest : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    if (dir_ != nullptr) stdfs::remove_all(*dir_);
    delete dir_;
    delete clips_;
    delete two_threads_;
    dir_ = nullptr;
    clips_ = nullptr;
    two_threads_ = nullptr;
  }

  static const stdfs::path& Dir() {
    if (dir_ == nullptr) {
      dir_ = new stdfs::path(stdfs::temp_directory_path() /
                             ("fs_sweep_test_" + std::to_string(::getpid())));
      stdfs::remove_all(*dir_);
      stdfs::create_directories(*dir_);
    }
    return *dir_;
  }

  static const std::vector<std::string>& Clips() {
    if (clips_ != nullptr) return *clips_;
    clips_ = new std::vector<std::string>();
    for (const char* name : {"checker_spoon_near", "photo_spoon_near"}) {
      Result<clipgen::ClipSpec> spec = clipgen::FindInSuite(name);
      EXPECT_TRUE(spec.ok()) << spec.status().message();
      if (!spec.ok()) continue;
      spec->frames = kClipFrames;
      const std::string video = (Dir() / (std::string(name) + ".avi")).string();
      const Result<clipgen::WriteReport> written =
          clipgen::WriteClip(*spec, video, (Dir() / (std::string(name) + ".csv")).string());
      EXPECT_TRUE(written.ok()) << written.status().message();
      clips_->push_back(video);
    }
    return *clips_;
  }

  // The sweep most tests look at, with its files in Dir() / "out".
  static const SweepResult& TwoThreads() {
    if (two_threads_ == nullptr) {
      two_threads_ = new SweepResult();
      const Status s = RunSweep(Grid(2, (Dir() / "out").string()), nullptr, *two_threads_);
      EXPECT_TRUE(s.ok()) << s.message();
    }
    return *two_threads_;
  }

  static SweepOptions Grid(int threads, const std::string& out_dir = {}) {
    SweepOptions o;
    o.clips = Clips();
    o.h = {1, 13};
    o.k = {11, 17};
    o.threads = threads;
    o.out_dir = out_dir;
    return o;
  }

  // Pointers: state kept for the whole program must not need destructors at exit.
  static inline stdfs::path* dir_ = nullptr;
  static inline std::vector<std::string>* clips_ = nullptr;
  static inline SweepResult* two_threads_ = nullptr;
};

std::vector<std::string> Lines(const stdfs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string Slurp(const stdfs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_F(SweepTest, WritesTheCsvTablesAndPlotWithOneRowPerClipAndSetting) {
  ASSERT_EQ(TwoThreads().cells.size(), 8u);
  const stdfs::path out = Dir() / "out";
  const std::vector<std::string> csv = Lines(out / "sweep.csv");
  ASSERT_EQ(csv.size(), 1u + 2 * 2 * 2);
  EXPECT_EQ(csv[0],
            "clip,h,k,frames,detections,mean_px,std_px,median_px,cues_judged,wrong_cues,p10_px,"
            "q1_px,q3_px,p90_px");
  EXPECT_EQ(csv[1].rfind("checker_spoon_near,1,11,", 0), 0u) << csv[1];
  EXPECT_EQ(csv[8].rfind("photo_spoon_near,13,17,", 0), 0u) << csv[8];

  const std::string md = Slurp(out / "sweep.md");
  EXPECT_NE(md.find("## checker_spoon_near"), std::string::npos);
  EXPECT_NE(md.find("## photo_spoon_near"), std::string::npos);
  EXPECT_NE(md.find("| h \\ k | 11 | 17 |"), std::string::npos);
  EXPECT_NE(md.find("23.4 px and 68.4 px"), std::string::npos);  // the paper's figures

  const cv::Mat png = cv::imread((out / "sweep.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 1000);
  EXPECT_EQ(png.rows, 600);
}

// The spread beside the mean, in every output a person or a script reads.
TEST_F(SweepTest, TheJsonSvgAndTablesCarryTheQuartilesAndWhatMadeThem) {
  const SweepResult& r = TwoThreads();
  ASSERT_EQ(r.cells.size(), 8u);
  const stdfs::path out = Dir() / "out";
  const nlohmann::json j = nlohmann::json::parse(Slurp(out / "sweep.json"));
  EXPECT_EQ(j["version"], firmware::Version());
  EXPECT_EQ(j["config"]["tool.n"], "10");  // every key the runs started from
  EXPECT_EQ(j["config"].size(), firmware::Keys().size());
  ASSERT_EQ(j["cells"].size(), 8u);
  int with_tips = 0;
  for (const nlohmann::json& c : j["cells"]) {
    if (c["detections"] == 0) continue;
    ++with_tips;
    EXPECT_LE(c["p10_px"], c["q1_px"]);
    EXPECT_LE(c["q1_px"], c["median_px"]);
    EXPECT_LE(c["median_px"], c["q3_px"]);
    EXPECT_LE(c["q3_px"], c["p90_px"]);
    EXPECT_LT(c["q1_px"], c["q3_px"]) << "a real error spreads";
  }
  EXPECT_EQ(with_tips, 4);  // h = 13 on both clips at both k

  const std::string svg = Slurp(out / "sweep.svg");
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1000\" height=\"600\"", 0),
            0u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  // Per cell with tips: the box (fill and outline) and the mean's dot.
  size_t rects = 0;
  size_t dots = 0;
  for (size_t at = 0; (at = svg.find("<rect", at)) != std::string::npos; ++at) ++rects;
  for (size_t at = 0; (at = svg.find("<circle", at)) != std::string::npos; ++at) ++dots;
  EXPECT_GE(rects, 2u * with_tips);
  EXPECT_EQ(dots, static_cast<size_t>(with_tips));
  EXPECT_NE(svg.find(">photo_spoon_near</text>"), std::string::npos);

  const std::string md = Slurp(out / "sweep.md");
  EXPECT_NE(md.find(", median "), std::string::npos) << md;
  EXPECT_NE(md.find(firmware::Version()), std::string::npos);
}

TEST_F(SweepTest, TheTruthOfAnotherClipIsRefusedBeforeAnyJob) {
  // The first 30 rows of a 90-frame clip's truth.
  const std::vector<std::string> rows = Lines(stdfs::path(Clips()[0]).replace_extension(".csv"));
  ASSERT_GT(rows.size(), 31u);
  const stdfs::path short_truth = Dir() / "short.csv";
  {
    std::ofstream f(short_truth);
    for (size_t i = 0; i <= 30; ++i) f << rows[i] << "\n";
  }
  SweepOptions o = Grid(1);
  o.clips = {Clips()[0]};
  o.truths = {short_truth.string()};
  SweepResult r;
  const Status s = RunSweep(o, nullptr, r);
  EXPECT_EQ(s.message(), short_truth.string() +
                             " has rows for frames 0-29, the clip has 90 frames (the truth of "
                             "another clip? give the clip's own .csv)");
}

TEST_F(SweepTest, ThresholdOneFindsNothingAndThirteenElevenFindsTheTip) {
  const SweepResult& r = TwoThreads();
  ASSERT_EQ(r.cells.size(), 8u);
  for (size_t clip = 0; clip < r.clips.size(); ++clip) {
    for (size_t ki = 0; ki < r.k.size(); ++ki) {
      const bench::TipAccuracy& a = r.At(clip, 0, ki).accuracy;
      EXPECT_EQ(r.At(clip, 0, ki).h, 1);
      EXPECT_GT(a.frames, 0) << r.clips[clip];
      EXPECT_EQ(a.detected, 0) << r.clips[clip] << " k=" << r.k[ki];
    }
  }
  const SweepCell& best = r.At(0, 1, 0);  // checker_spoon_near, h = 13, k = 11
  ASSERT_EQ(best.h, 13);
  ASSERT_EQ(best.k, 11);
  EXPECT_GT(best.accuracy.detected, 0);
  EXPECT_LT(best.accuracy.mean_px, kGoodMeanPx);
}

TEST_F(SweepTest, JudgesTheDirectionCuesOnAClipWithATarget) {
  // The suite's demo (waving with a cherry in view, then an approach): cues can be judged.
  Result<clipgen::ClipSpec> spec = clipgen::FindInSuite("demo");
  ASSERT_TRUE(spec.ok());
  spec->frames = 150;
  const std::string video = (Dir() / "demo.avi").string();
  ASSERT_TRUE(clipgen::WriteClip(*spec, video, (Dir() / "demo.csv").string()).ok());
  SweepOptions o;
  o.clips = {video};
  o.h = {13};
  o.k = {11};
  o.threads = 1;
  SweepResult r;
  ASSERT_TRUE(RunSweep(o, nullptr, r).ok());
  ASSERT_EQ(r.cells.size(), 1u);
  EXPECT_GT(r.cells[0].cues.judged, 0);
  EXPECT_LE(r.cells[0].cues.wrong, r.cells[0].cues.judged / 10) << "a wrong cue in ten at most";
  // The clips without a target judge nothing.
  for (const SweepCell& c : TwoThreads().cells) EXPECT_EQ(c.cues.judged, 0);
}

TEST_F(SweepTest, OneThreadAndTwoThreadsGiveIdenticalResults) {
  const SweepResult& two = TwoThreads();
  SweepResult one;
  ASSERT_TRUE(RunSweep(Grid(1), nullptr, one).ok());
  ASSERT_EQ(one.cells.size(), two.cells.size());
  for (size_t i = 0; i < one.cells.size(); ++i) {
    const bench::TipAccuracy& a = one.cells[i].accuracy;
    const bench::TipAccuracy& b = two.cells[i].accuracy;
    EXPECT_EQ(one.cells[i].h, two.cells[i].h);
    EXPECT_EQ(one.cells[i].k, two.cells[i].k);
    EXPECT_EQ(a.frames, b.frames) << i;
    EXPECT_EQ(a.detected, b.detected) << i;
    EXPECT_EQ(a.mean_px, b.mean_px) << i;  // bit-identical: same work, same order per job
    EXPECT_EQ(a.std_px, b.std_px) << i;
    EXPECT_EQ(a.median_px, b.median_px) << i;
  }
}

TEST_F(SweepTest, ProgressGetsOneLinePerJob) {
  std::FILE* progress = std::tmpfile();
  ASSERT_NE(progress, nullptr);
  SweepResult r;
  SweepOptions o = Grid(2);
  o.clips.resize(1);
  ASSERT_TRUE(RunSweep(o, progress, r).ok());
  std::rewind(progress);
  std::vector<std::string> lines;
  char buf[256];
  while (std::fgets(buf, sizeof buf, progress) != nullptr) lines.emplace_back(buf);
  std::fclose(progress);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].rfind("[1/4] checker_spoon_near h=", 0), 0u) << lines[0];
  EXPECT_EQ(lines[3].rfind("[4/4] ", 0), 0u) << lines[3];
  bool none = false;
  for (const std::string& l : lines) none |= l.find("h=1 k=11: no detection, 0/") != l.npos;
  EXPECT_TRUE(none);
}

TEST_F(SweepTest, AMissingTruthNamesTheExpectedFileAndTheFlag) {
  const stdfs::path lonely = Dir() / "lonely.avi";
  stdfs::copy_file(Clips()[0], lonely, stdfs::copy_options::overwrite_existing);
  SweepOptions o = Grid(1);
  o.clips = {lonely.string()};
  SweepResult r;
  const Status s = RunSweep(o, nullptr, r);
  EXPECT_EQ(s.message(), "no ground truth for " + lonely.string() + " (expected " +
                             (Dir() / "lonely.csv").string() + " next to it; pass --truth)");
  // An explicit truth makes it run.
  o.truths = {stdfs::path(Clips()[0]).replace_extension(".csv").string()};
  o.h = {13};
  o.k = {11};
  EXPECT_TRUE(RunSweep(o, nullptr, r).ok());
}

TEST_F(SweepTest, BadInputsAreRefusedBeforeAnyRunWithTheFix) {
  // Every check but the files' comes before the files are looked at: no clips needed.
  const auto grid = [] {
    SweepOptions o;
    o.clips = {"a.avi", "b.avi"};
    o.h = {1, 13};
    o.k = {11, 17};
    return o;
  };
  SweepResult r;
  SweepOptions o = grid();
  o.clips = {(Dir() / "nope.avi").string()};
  EXPECT_EQ(RunSweep(o, nullptr, r).message(),
            "clip " + o.clips[0] + ": no such file (check the --clips path)");

  o = grid();
  o.clips.clear();
  EXPECT_NE(RunSweep(o, nullptr, r).message().find("no clips"), std::string::npos);

  o = grid();
  o.k.clear();
  EXPECT_EQ(RunSweep(o, nullptr, r).message(),
            "--k is empty (give at least one value, e.g. --k 11,17,23)");

  o = grid();
  o.k = {11, 12};
  EXPECT_EQ(RunSweep(o, nullptr, r).message(), "--k 12: tool.k: 12 is out of range (odd, 1..63)");

  o = grid();
  o.h = {300};
  EXPECT_EQ(RunSweep(o, nullptr, r).message(), "--h 300: tool.h: 300 is out of range (0..255)");

  o = grid();
  o.h = {13, 13};
  EXPECT_NE(RunSweep(o, nullptr, r).message().find("twice"), std::string::npos);

  o = grid();
  o.truths = {"a.csv"};
  EXPECT_NE(RunSweep(o, nullptr, r).message().find("1 truth file(s) for 2 clips"),
            std::string::npos);
  // A bad --set is firmware::LoadConfig's to refuse, before the sweep runs (config_test and the
  // bad-input table).
}

}  // namespace
}  // namespace fs::sweep
