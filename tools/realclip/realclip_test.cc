#include "fs/realclip/realclip.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/bench/bench.h"
#include "fs/bench/truth.h"
#include "fs/bench/truth_file.h"

namespace fs::realclip {
namespace {

namespace stdfs = std::filesystem;

constexpr int kAdaFiles = 17;
const std::string kAdaDir = FS_ADA_DIR;
const std::string kAdaLabels = kAdaDir + "/tips.csv";

// A fresh folder under the build tree's TMPDIR, removed at the end of the test.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(stdfs::temp_directory_path() /
              ("fs_realclip_" + name + "_" + std::to_string(::getpid()))) {
    stdfs::remove_all(path_);
    stdfs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    stdfs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& file) const { return (path_ / file).string(); }
  std::string str() const { return path_.string(); }

 private:
  stdfs::path path_;
};

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<TipLabel> AdaLabels() {
  std::vector<TipLabel> labels;
  const Status read = ReadLabels(kAdaLabels, labels);
  EXPECT_TRUE(read.ok()) << read.message();
  return labels;
}

// The message of ReadLabelsText on `text` (origin "l.csv"), which must fail.
std::string LabelError(const std::string& text) {
  std::vector<TipLabel> labels;
  const Status status = ReadLabelsText(text, "l.csv", labels);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << text;
  return status.message();
}

TEST(RealClipLabels, TheAdaLabelsParseOneRowPerFrameInFileNameOrder) {
  const std::vector<TipLabel> labels = AdaLabels();
  ASSERT_EQ(labels.size(), static_cast<size_t>(kAdaFiles));
  const Result<std::vector<std::string>> frames = ListFrames(kAdaDir);
  ASSERT_TRUE(frames.ok()) << frames.status().message();
  ASSERT_EQ(frames->size(), static_cast<size_t>(kAdaFiles));
  for (size_t i = 0; i < labels.size(); ++i) {
    EXPECT_EQ(labels[i].file, frames.value()[i]) << "row " << i + 2;
    EXPECT_TRUE(labels[i].in_view) << labels[i].file;
    // The fork is at the bottom centre of a 640x480 frame, its tines in the middle rows.
    EXPECT_GT(labels[i].tip_x, 300) << labels[i].file;
    EXPECT_LT(labels[i].tip_x, 420) << labels[i].file;
    EXPECT_GT(labels[i].tip_y, 220) << labels[i].file;
    EXPECT_LT(labels[i].tip_y, 360) << labels[i].file;
  }
  EXPECT_EQ(labels.front().file, "above_plate_1_rgb.jpg");
  EXPECT_DOUBLE_EQ(labels.front().tip_x, 379.5);
  EXPECT_DOUBLE_EQ(labels.front().tip_y, 258.0);
  EXPECT_EQ(labels.back().file, "teleoped_above_plate_9_rgb.jpg");
}

TEST(RealClipLabels, ColumnsInAnyOrderExtraColumnsCrlfAndOutOfView) {
  std::vector<TipLabel> labels;
  const Status ok = ReadLabelsText(
      "in_view,note,file,tip_y,tip_x\r\n1,tines,a.jpg,20.5,10.25\r\n0,,b.png,-1,-1\r\n\r\n",
      "l.csv", labels);
  ASSERT_TRUE(ok.ok()) << ok.message();
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels[0].file, "a.jpg");
  EXPECT_DOUBLE_EQ(labels[0].tip_x, 10.25);
  EXPECT_DOUBLE_EQ(labels[0].tip_y, 20.5);
  EXPECT_TRUE(labels[0].in_view);
  EXPECT_EQ(labels[1].file, "b.png");
  EXPECT_FALSE(labels[1].in_view);
}

TEST(RealClipLabels, ABadLabelsFileSaysWhereAndHowToFixIt) {
  const std::string header = "file,tip_x,tip_y,in_view\n";
  EXPECT_EQ(LabelError(""), "l.csv:1: empty file (expected a header: file,tip_x,tip_y,in_view)");
  EXPECT_NE(LabelError("file,tip_x,tip_y\na.jpg,1,2\n").find("l.csv:1: header lacks"),
            std::string::npos);
  EXPECT_NE(LabelError(header).find("no label rows"), std::string::npos);
  EXPECT_NE(LabelError(header + "a.jpg,1,2\n").find("l.csv:2: 3 cells, header has 4"),
            std::string::npos);
  EXPECT_NE(LabelError(header + "a.jpg,1,2,1\nb.jpg,x,2,1\n").find("l.csv:3: tip_x or tip_y"),
            std::string::npos);
  EXPECT_NE(LabelError(header + "a.jpg,1,2,yes\n").find("in_view must be 1"), std::string::npos);
  EXPECT_NE(LabelError(header + "a.jpg,-1,-1,1\n").find("a tip in view needs"), std::string::npos);
  EXPECT_NE(LabelError(header + "a.jpg,3,4,0\n").find("out of view has tip -1,-1"),
            std::string::npos);
  EXPECT_NE(
      LabelError(header + "a.jpg,1,2,1\na.jpg,3,4,1\n").find("l.csv:3: a.jpg is labelled twice"),
      std::string::npos);
  EXPECT_NE(LabelError(header + "sub/a.jpg,1,2,1\n").find("not a bare file name"),
            std::string::npos);

  std::vector<TipLabel> labels;
  EXPECT_EQ(ReadLabels("/nonexistent/tips.csv", labels).code(), StatusCode::kNotFound);
}

TEST(RealClipLabels, EveryFrameNeedsALabelAndEveryLabelAFrame) {
  const std::vector<std::string> frames = {"a.jpg", "b.jpg"};
  const std::vector<TipLabel> both = {{"b.jpg", 3, 4, true}, {"a.jpg", 1, 2, true}};
  const Result<std::vector<TipLabel>> ordered = MatchLabels(frames, both, "l.csv");
  ASSERT_TRUE(ordered.ok()) << ordered.status().message();
  EXPECT_EQ(ordered.value()[0].file, "a.jpg");
  EXPECT_EQ(ordered.value()[1].file, "b.jpg");

  const Result<std::vector<TipLabel>> missing =
      MatchLabels(frames, {{"a.jpg", 1, 2, true}}, "l.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(),
            "l.csv: no label for frame b.jpg (add a row: b.jpg,TIP_X,TIP_Y,1 or b.jpg,-1,-1,0)");

  const Result<std::vector<TipLabel>> extra = MatchLabels(
      frames, {{"a.jpg", 1, 2, true}, {"b.jpg", 1, 2, true}, {"c.jpg", 1, 2, true}}, "l.csv");
  ASSERT_FALSE(extra.ok());
  EXPECT_NE(extra.status().message().find("c.jpg is labelled but is not a frame"),
            std::string::npos);
}

TEST(RealClipTruth, ARowCarriesTheTipAndSaysNothingItDoesNotKnow) {
  const bench::TruthRow in = TruthRowFor(20, {"a.jpg", 379.5, 258.0, true});
  EXPECT_EQ(bench::FormatTruthRow(in), "20,379.5,258.0,-1.0,-1.0,0,none,none,-1.00");
  const bench::TruthRow out = TruthRowFor(3, {"b.jpg", -1, -1, false});
  EXPECT_EQ(bench::FormatTruthRow(out), "3,-1.0,-1.0,-1.0,-1.0,0,none,none,-1.00");
}

// The ADA clip: 6 loops of the 17 frames.
class AdaClip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("ada");
    RealClipSpec spec;
    spec.frames_dir = kAdaDir;
    spec.labels_path = kAdaLabels;
    spec.loops = 6;
    spec.fps = 30;
    report_ = new Result<WriteReport>(WriteRealClip(spec, *dir_ / "ada.avi", *dir_ / "ada.csv"));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete dir_;
  }
  static ScratchDir* dir_;
  static Result<WriteReport>* report_;
};
ScratchDir* AdaClip::dir_ = nullptr;
Result<WriteReport>* AdaClip::report_ = nullptr;

TEST_F(AdaClip, WritesLoopsTimesFilesFrames) {
  ASSERT_TRUE(report_->ok()) << report_->status().message();
  EXPECT_EQ((*report_)->frames, 6 * kAdaFiles);
  EXPECT_EQ((*report_)->files, kAdaFiles);
  EXPECT_EQ((*report_)->width, 640);
  EXPECT_EQ((*report_)->height, 480);
  EXPECT_EQ((*report_)->tool_in_view, kAdaFiles);
}

TEST_F(AdaClip, TheVideoPlays102FramesEachTheFileOfItsIndexModulo17) {
  ASSERT_TRUE(report_->ok()) << report_->status().message();
  const Result<std::vector<std::string>> files = ListFrames(kAdaDir);
  ASSERT_TRUE(files.ok());
  std::vector<cv::Mat> originals;
  for (const std::string& f : files.value()) originals.push_back(cv::imread(kAdaDir + "/" + f));

  cv::VideoCapture video(*dir_ / "ada.avi", cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(video.isOpened());
  EXPECT_DOUBLE_EQ(video.get(cv::CAP_PROP_FPS), 30);
  cv::Mat frame;
  int count = 0;
  while (video.read(frame)) {
    ASSERT_EQ(frame.size(), cv::Size(640, 480)) << "frame " << count;
    // Closest to its own file (a second JPEG generation differs by a grey level or two), far
    // from the next one.
    const cv::Mat& own = originals[static_cast<size_t>(count % kAdaFiles)];
    const cv::Mat& next = originals[static_cast<size_t>((count + 1) % kAdaFiles)];
    const double own_diff = cv::norm(frame, own, cv::NORM_L1) / static_cast<double>(own.total());
    const double next_diff = cv::norm(frame, next, cv::NORM_L1) / static_cast<double>(own.total());
    EXPECT_LT(own_diff, 3 * 3.0) << "frame " << count;  // 3 channels, < 3 levels each
    EXPECT_GT(next_diff, 4 * own_diff) << "frame " << count;
    ++count;
  }
  EXPECT_EQ(count, 6 * kAdaFiles);
}

TEST_F(AdaClip, TheTruthRowsAreTheLabelsAndReadBackWithReadTruth) {
  ASSERT_TRUE(report_->ok()) << report_->status().message();
  const std::vector<TipLabel> labels = AdaLabels();
  ASSERT_EQ(labels.size(), static_cast<size_t>(kAdaFiles));
  const std::string text = ReadText(*dir_ / "ada.csv");
  EXPECT_EQ(text.substr(0, bench::kTruthCsvHeader.size()), bench::kTruthCsvHeader);

  std::vector<bench::TruthRow> truth;
  const Status read = bench::ReadTruth(*dir_ / "ada.csv", truth);
  ASSERT_TRUE(read.ok()) << read.message();
  ASSERT_EQ(truth.size(), static_cast<size_t>(6 * kAdaFiles));
  for (size_t i = 0; i < truth.size(); ++i) {
    const TipLabel& label = labels[i % kAdaFiles];
    EXPECT_EQ(truth[i].frame, static_cast<int>(i));
    EXPECT_NEAR(truth[i].tip_x, label.tip_x, 0.05) << "frame " << i << " " << label.file;
    EXPECT_NEAR(truth[i].tip_y, label.tip_y, 0.05) << "frame " << i << " " << label.file;
    EXPECT_EQ(truth[i].target_x, -1);
    EXPECT_EQ(truth[i].target_y, -1);
    EXPECT_EQ(truth[i].target_area, 0);
    EXPECT_EQ(truth[i].phase, "none");
    EXPECT_EQ(truth[i].event, "none");
    EXPECT_EQ(truth[i].motion_px, kUnmeasuredMotionPx);
  }
}

// The real fork through the bench: with the defaults the ring does not find it (the tip lands on
// the gripper); with the settings for a steel tool entering from the bottom centre it does, on
// most frames. These settings were designed while looking at these frames (docs/eval), so this
// guards the figures, it does not score the method blind.
struct AdaScore {
  int frames = 0;  // after the mean window fills
  int within_30 = 0;
  int over_50 = 0;
};

AdaScore ReplayAda(const ScratchDir& dir, const std::vector<std::string>& sets) {
  firmware::Config config;
  for (const std::string& s : sets) EXPECT_TRUE(firmware::ApplyAssignment(config, s).ok()) << s;
  AdaScore score;
  auto made = bench::Bench::Open({.video = dir / "ada.avi", .preload = true}, config);
  EXPECT_TRUE(made.ok()) << made.status().message();
  if (!made.ok()) return score;
  std::unique_ptr<bench::Bench> run = std::move(made).value();
  EXPECT_TRUE(run->Preload().ok());
  run->RunPreloaded(1);
  std::vector<bench::TruthRow> truth;
  EXPECT_TRUE(bench::ReadTruth(dir / "ada.csv", truth).ok());
  const int warmup = config.vision.tool.n - 1;
  const std::vector<double> errors = bench::TipErrors(run->records(), truth, warmup);
  for (size_t i = static_cast<size_t>(warmup); i < errors.size(); ++i) {
    ++score.frames;
    score.within_30 += errors[i] >= 0 && errors[i] <= 30;
    score.over_50 += errors[i] > 50;
  }
  return score;
}

TEST_F(AdaClip, WithTheSteelToolMountTheForkIsFoundOnMostFramesAndRarelyFarOff) {
  ASSERT_TRUE(report_->ok()) << report_->status().message();
  const AdaScore defaults = ReplayAda(*dir_, {});
  const AdaScore steel = ReplayAda(
      *dir_, {"tool.entry=bottom", "tool.edge_persist=true", "tool.min_tip_support=0.75",
               "tool.keep_surer=true", "tool.confirm_frames=1"});
  ASSERT_EQ(steel.frames, 93);
  // Measured 70 of 93 within 30 px and 2 over 50 px (the fork sits 42 px higher on the first
  // two files, 12 of the 102 frames: a held tip stays ~50 px off there).
  EXPECT_GE(steel.within_30, 65);
  EXPECT_LE(steel.over_50, 4);
  EXPECT_EQ(defaults.within_30, 0) << "the defaults were not expected to find this fork";
}

// Two ADA frames in a scratch folder with the given labels.
struct SmallFolder {
  explicit SmallFolder(const std::string& name, const std::string& labels) : dir(name) {
    stdfs::copy_file(kAdaDir + "/above_plate_1_rgb.jpg", dir / "a.jpg");
    stdfs::copy_file(kAdaDir + "/above_plate_2_rgb.jpg", dir / "b.jpg");
    WriteText(dir / "tips.csv", labels);
  }
  Result<WriteReport> Write(int loops = 2) const {
    RealClipSpec spec;
    spec.frames_dir = dir.str();
    spec.labels_path = dir / "tips.csv";
    spec.loops = loops;
    return WriteRealClip(spec, dir / "out.avi", dir / "out.csv");
  }
  ScratchDir dir;
};

TEST(RealClipWrite, ABadLabelsFileIsAClearErrorAndWritesNothing) {
  const SmallFolder folder("bad_labels", "file,tip_x,tip_y,in_view\na.jpg,10,20,1\nb.jpg,1,x,1\n");
  const Result<WriteReport> r = folder.Write();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message(),
            folder.dir / "tips.csv" + ":3: tip_x or tip_y is not a number (got '1', 'x')");
  EXPECT_FALSE(stdfs::exists(folder.dir / "out.avi"));
  EXPECT_FALSE(stdfs::exists(folder.dir / "out.csv"));
}

TEST(RealClipWrite, AFrameWithoutALabelOrATipOutsideItsFrameIsRefused) {
  const SmallFolder unlabelled("unlabelled", "file,tip_x,tip_y,in_view\na.jpg,10,20,1\n");
  const Result<WriteReport> r = unlabelled.Write();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no label for frame b.jpg"), std::string::npos);

  const SmallFolder outside("outside", "file,tip_x,tip_y,in_view\na.jpg,10,20,1\nb.jpg,640,20,1\n");
  const Result<WriteReport> o = outside.Write();
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.status().message().find("the tip of b.jpg is outside its 640x480 frame"),
            std::string::npos);
}

TEST(RealClipWrite, FramesOfAnotherSizeOrUndecodableAreRefused) {
  const SmallFolder sized("sized",
                          "file,tip_x,tip_y,in_view\na.jpg,10,20,1\nb.jpg,-1,-1,0\n"
                          "c.png,1,1,1\n");
  cv::imwrite(sized.dir / "c.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar(1, 2, 3)));
  const Result<WriteReport> r = sized.Write();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("c.png is 320x240, the first frame 640x480"),
            std::string::npos);

  const SmallFolder broken("broken", "file,tip_x,tip_y,in_view\na.jpg,10,20,1\nb.jpg,-1,-1,0\n");
  WriteText(broken.dir / "b.jpg", "not a jpeg");
  const Result<WriteReport> b = broken.Write();
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("cannot decode " + broken.dir / "b.jpg"), std::string::npos);
}

TEST(RealClipWrite, AToolOutOfViewGivesMinusOneTips) {
  const SmallFolder folder("out_of_view",
                           "file,tip_x,tip_y,in_view\na.jpg,10,20,1\nb.jpg,-1,-1,0\n");
  const Result<WriteReport> r = folder.Write(3);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->frames, 6);
  EXPECT_EQ(r->tool_in_view, 1);
  std::vector<bench::TruthRow> truth;
  ASSERT_TRUE(bench::ReadTruth(folder.dir / "out.csv", truth).ok());
  ASSERT_EQ(truth.size(), 6u);
  EXPECT_EQ(truth[4].tip_x, 10);
  EXPECT_EQ(truth[5].tip_x, -1);
  EXPECT_EQ(truth[5].tip_y, -1);
}

TEST(RealClipWrite, TheSpecIsChecked) {
  RealClipSpec spec{kAdaDir, kAdaLabels, 0, 30};
  EXPECT_EQ(ValidateSpec(spec).code(), StatusCode::kInvalidArgument);
  spec.loops = 6;
  spec.fps = 0;
  EXPECT_EQ(ValidateSpec(spec).code(), StatusCode::kInvalidArgument);
  spec.fps = 30;
  EXPECT_TRUE(ValidateSpec(spec).ok());
  EXPECT_EQ(ListFrames("/nonexistent").status().code(), StatusCode::kNotFound);
}

// The program: exit status and the one line on stderr.
struct Ran {
  int status = -1;
  std::string err;
};

Ran RunTool(const ScratchDir& dir, const std::string& args) {
  const std::string err = dir / "stderr.txt";
  const std::string command = std::string(FS_REALCLIP_TOOL) + " " + args + " >/dev/null 2>" + err;
  const int raw = std::system(command.c_str());
  Ran ran;
  ran.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  ran.err = ReadText(err);
  return ran;
}

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

TEST(RealClipTool, BadArgumentsExit2UnreadableFilesExit1WithOneLine) {
  const ScratchDir dir("tool");
  const std::string out = " --out " + dir / "c.avi";

  Ran r = RunTool(dir, "--frames " + kAdaDir + " --loops 0" + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "fs_realclip: --loops needs a number from 1 to 10000 (got '0', e.g. --loops 6)\n");
  r = RunTool(dir, "--frames " + kAdaDir + " --list" + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "fs_realclip: unknown argument '--list' (see fs_realclip --help)\n");
  r = RunTool(dir, "--frames " + kAdaDir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos);
  r = RunTool(dir, "--fps=abc --frames " + kAdaDir + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--fps needs a number"), std::string::npos);

  r = RunTool(dir, "--frames " + kAdaDir + " --labels " + dir / "none.csv" + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "fs_realclip: cannot open labels " + dir / "none.csv" +
                       ": no such file (check the --labels path)\n");
  WriteText(dir / "bad.csv", "file,tip_x\n");
  r = RunTool(dir, "--frames " + kAdaDir + " --labels " + dir / "bad.csv" + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(dir / "bad.csv" + ":1: header lacks"), std::string::npos);
  r = RunTool(dir, "--frames " + dir / "missing" + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(Lines(r.err), 1) << r.err;

  r = RunTool(dir, "--frames " + kAdaDir + " --loops 1" + out);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(stdfs::exists(dir / "c.csv"));  // --truth defaults to --out with .csv
  std::vector<bench::TruthRow> truth;
  ASSERT_TRUE(bench::ReadTruth(dir / "c.csv", truth).ok());
  EXPECT_EQ(truth.size(), static_cast<size_t>(kAdaFiles));
}

}  // namespace
}  // namespace fs::realclip
