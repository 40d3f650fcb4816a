// Aim calibration (seed 004, design §6) on clips made here: a real photo with a red disc at a known
// offset from the image centre, the whole view trembling a little from frame to frame. The
// offset comes back within 2 px, scaled to 640x480; short offsets are zeroed, long ones clamped
// along their direction; too few target frames is an error; the profile keeps the study's keys
// and loads as a runtime config.
#include "fs/calibrate/calibrate.h"
#include "fs/firmware/aim.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fs/firmware/config.h"
#include "fs/vision/target.h"
#include "support/test_images.h"

namespace fs::calibrate {
namespace {

namespace stdfs = std::filesystem;

constexpr double kTolerancePx = 2;
constexpr int kFrames = 40;
const cv::Scalar kRed(40, 40, 200);  // BGR: V ~ 208, U ~ 101, inside the default target range

// Per process: ctest may run these tests in parallel, and other build trees may run them too.
std::string TempPath(const std::string& name) {
  return (stdfs::temp_directory_path() /
          ("fs_calibrate_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

struct CalibrationClip {
  cv::Size size{640, 480};
  cv::Point2d offset;  // disc centre - image centre, frame pixels
  int radius = 25;
  int frames = kFrames;
  int target_frames = -1;   // the disc is in the first this many frames (-1: all)
  int outliers = 0;         // frames (spread out) with the disc in a far corner instead
  double tremor_px = 2;     // the view shakes by up to this much, disc and background together
  cv::Point2d drift{0, 0};  // the disc moves this far over the clip, steadily (a rolling target)
};

std::string WriteClip(const std::string& name, const CalibrationClip& spec) {
  const std::string path = TempPath(name + ".avi");
  cv::VideoWriter writer(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         30, spec.size);
  EXPECT_TRUE(writer.isOpened()) << path;
  const cv::Mat photo = testing::LoadRealBgr(testing::RealPhotoPaths().at(0), spec.size);
  cv::RNG rng(7);
  const cv::Point2d centre(spec.size.width / 2, spec.size.height / 2);
  for (int i = 0; i < spec.frames; ++i) {
    const cv::Point2d tremor(rng.uniform(-spec.tremor_px, spec.tremor_px),
                             rng.uniform(-spec.tremor_px, spec.tremor_px));
    cv::Mat frame;
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, tremor.x, 0, 1, tremor.y);
    cv::warpAffine(photo, frame, shift, spec.size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    const bool outlier = spec.outliers > 0 && i % (spec.frames / spec.outliers) == 1;
    if (spec.target_frames < 0 || i < spec.target_frames) {
      // Clear of the edge, where the finder would not take it as a new target at all.
      const cv::Point2d at = outlier ? cv::Point2d(spec.radius + 20, spec.radius + 20)
                                     : centre + spec.offset + tremor +
                                           spec.drift * (static_cast<double>(i) / spec.frames);
      constexpr int kShift = 4;  // sub-pixel centre: 1/16 px
      cv::circle(frame, cv::Point(cvRound(at.x * 16), cvRound(at.y * 16)), spec.radius * 16, kRed,
                 cv::FILLED, cv::LINE_AA, kShift);
    }
    writer.write(frame);
  }
  return path;
}

CalibrateOptions Options(const std::string& video) {
  CalibrateOptions o;
  o.video = video;
  return o;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Calibrate, FindsTheTargetsOffsetFromTheCentreWithinTwoPixels) {
  const std::string clip = WriteClip("offset", {.offset = {52, -31}});
  CalibrateResult r;
  const Status s = RunCalibrate(Options(clip), nullptr, r);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(r.frames, kFrames);
  EXPECT_EQ(r.used, kFrames);
  EXPECT_NEAR(r.dx, 52, kTolerancePx);
  EXPECT_NEAR(r.dy, -31, kTolerancePx);
  EXPECT_NEAR(r.aim_dx, 52, kTolerancePx);
  EXPECT_NEAR(r.aim_dy, -31, kTolerancePx);
  EXPECT_FALSE(r.zeroed);
  EXPECT_FALSE(r.clamped);
  stdfs::remove(clip);
}

TEST(Calibrate, AFewFramesWithTheTargetElsewhereDoNotPullTheOffset) {
  const std::string clip = WriteClip("outliers", {.offset = {-60, 40}, .outliers = 5});
  CalibrateResult r;
  ASSERT_TRUE(RunCalibrate(Options(clip), nullptr, r).ok());
  // The finder waits for the target it follows (target.lost_wait_frames): a red thing that
  // appears elsewhere for a frame is no target, so those 5 frames are not used at all.
  EXPECT_EQ(r.used, kFrames - 5);
  EXPECT_NEAR(r.dx, -60, kTolerancePx);
  EXPECT_NEAR(r.dy, 40, kTolerancePx);
  // Without the wait they are used, and the interquartile mean leaves them out.
  CalibrateOptions taken = Options(clip);
  taken.config.vision.target.lost_wait_frames = 0;
  CalibrateResult all;
  ASSERT_TRUE(RunCalibrate(taken, nullptr, all).ok());
  EXPECT_EQ(all.used, kFrames);
  EXPECT_NEAR(all.dx, -60, kTolerancePx);
  EXPECT_NEAR(all.dy, 40, kTolerancePx);
  stdfs::remove(clip);
}

TEST(Calibrate, OffsetsAreInPixelsAt640x480WhateverTheFrameSize) {
  // 320x240: the same pointing error shows as half as many pixels.
  const std::string clip =
      WriteClip("small", {.size = {320, 240}, .offset = {30, 20}, .radius = 12, .tremor_px = 1});
  CalibrateResult r;
  ASSERT_TRUE(RunCalibrate(Options(clip), nullptr, r).ok());
  EXPECT_EQ(r.width, 320);
  EXPECT_NEAR(r.dx, 60, kTolerancePx);
  EXPECT_NEAR(r.dy, 40, kTolerancePx);
  stdfs::remove(clip);
}

TEST(Calibrate, AnOffsetInsideTheDeadbandIsZeroed) {
  const std::string clip = WriteClip("deadband", {.offset = {4, -3}});
  CalibrateResult r;
  ASSERT_TRUE(RunCalibrate(Options(clip), nullptr, r).ok());
  EXPECT_NEAR(r.dx, 4, kTolerancePx);  // measured, then zeroed
  EXPECT_NEAR(r.dy, -3, kTolerancePx);
  EXPECT_TRUE(r.zeroed);
  EXPECT_EQ(r.aim_dx, 0);
  EXPECT_EQ(r.aim_dy, 0);
  // A smaller deadband keeps it.
  CalibrateOptions o = Options(clip);
  o.deadband_px = 2;
  ASSERT_TRUE(RunCalibrate(o, nullptr, r).ok());
  EXPECT_FALSE(r.zeroed);
  EXPECT_NEAR(r.aim_dx, 4, kTolerancePx);
  stdfs::remove(clip);
}

TEST(Calibrate, ALongOffsetIsClampedAlongItsDirection) {
  // (180, 135) is 225 px long; at 120 px along the same direction it is (96, 72).
  const std::string clip = WriteClip("clamp", {.offset = {180, 135}});
  CalibrateResult r;
  ASSERT_TRUE(RunCalibrate(Options(clip), nullptr, r).ok());
  EXPECT_NEAR(r.dx, 180, kTolerancePx);
  EXPECT_NEAR(r.dy, 135, kTolerancePx);
  EXPECT_TRUE(r.clamped);
  EXPECT_NEAR(std::hypot(r.aim_dx, r.aim_dy), 120, 1);
  EXPECT_NEAR(r.aim_dx, 96, kTolerancePx);
  EXPECT_NEAR(r.aim_dy, 72, kTolerancePx);
  stdfs::remove(clip);
}

TEST(Calibrate, ATargetThatMovedIsRefusedWithHowFarItSpread) {
  // Rolling 150 px to the right over the clip: the middle half of the offsets spans ~75 px.
  const std::string clip = WriteClip("rolling", {.offset = {-75, 0}, .drift = {150, 0}});
  CalibrateOptions o = Options(clip);
  o.profile_out = TempPath("rolling.toml");
  CalibrateResult r;
  const Status s = RunCalibrate(o, nullptr, r);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  const std::string head = "the target moved during the measurement: its offset spread over ";
  ASSERT_EQ(s.message().rfind(head, 0), 0u) << s.message();
  EXPECT_NEAR(std::stoi(s.message().substr(head.size())), 75, 8) << s.message();
  EXPECT_NE(s.message().find("(or raise --max-spread-px)"), std::string::npos) << s.message();
  EXPECT_FALSE(stdfs::exists(o.profile_out)) << "a refused measurement wrote the profile";
  // The same clip held still: the tremor alone spreads it by a few pixels, well inside the bound.
  const std::string still = WriteClip("still", {.offset = {-75, 0}});
  ASSERT_TRUE(RunCalibrate(Options(still), nullptr, r).ok());
  EXPECT_LT(r.spread_px, 5);
  stdfs::remove(clip);
  stdfs::remove(still);
}

TEST(Calibrate, TooFewFramesWithTheTargetIsAnErrorSayingSo) {
  const std::string clip = WriteClip("few", {.offset = {20, 20}, .target_frames = 10});
  CalibrateResult r;
  const Status s = RunCalibrate(Options(clip), nullptr, r);
  EXPECT_NE(s.message().find("the target was found in only 10 of 40 frames"), std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("(need 15)"), std::string::npos) << s.message();
  CalibrateOptions o = Options(clip);
  o.min_frames = 10;
  EXPECT_TRUE(RunCalibrate(o, nullptr, r).ok());
  stdfs::remove(clip);
}

TEST(Calibrate, DeadbandAndClampFollowTheLengthNotEachAxis) {
  firmware::AimMeasure r;
  r.dx = 6;
  r.dy = 6;  // 8.49 px: each axis is under 8, the length is not
  firmware::FinishAim(8, 120, r);
  EXPECT_FALSE(r.zeroed);
  EXPECT_EQ(r.aim_dx, 6);
  r.dx = 300;
  r.dy = -400;  // 500 px -> 120 px: (72, -96) exactly
  firmware::FinishAim(8, 120, r);
  EXPECT_TRUE(r.clamped);
  EXPECT_EQ(r.aim_dx, 72);
  EXPECT_EQ(r.aim_dy, -96);
}

TEST(Calibrate, InterquartileMeanDropsTheOuterQuarters) {
  EXPECT_DOUBLE_EQ(firmware::InterquartileMean({}), 0);
  EXPECT_DOUBLE_EQ(firmware::InterquartileMean({5, 7}), 6);
  EXPECT_DOUBLE_EQ(firmware::InterquartileMean({-500, 10, 11, 12, 13, 14, 15, 900}), 12.5);
}

TEST(Calibrate, TheProfileKeepsTheStudysKeysAndLoadsAsARuntimeConfig) {
  const std::string clip = WriteClip("profile", {.offset = {52, -31}});
  const std::string profile = TempPath("wearer.toml");
  {
    std::ofstream f(profile);
    f << "# FingerSight wearer profile, from fingersight study, seed 1 (10 signals per "
         "direction).\n# Error rate per pulse duration:\n#   90 ms: 2 of 40 wrong (5.0 %)\n"
         "[guidance]\npulse_ms = 90\n";
  }
  CalibrateOptions o = Options(clip);
  o.profile_out = profile;
  CalibrateResult r;
  ASSERT_TRUE(RunCalibrate(o, nullptr, r).ok());
  ASSERT_TRUE(RunCalibrate(o, nullptr, r).ok());  // a second run replaces, does not add

  firmware::Config config;
  ASSERT_TRUE(firmware::LoadConfigFile(config, profile).ok());
  EXPECT_EQ(config.guidance.pulse_ms, 90);
  EXPECT_EQ(config.guidance.aim_dx, r.aim_dx);
  EXPECT_EQ(config.guidance.aim_dy, r.aim_dy);
  EXPECT_NEAR(config.guidance.aim_dx, 52, kTolerancePx);

  const std::string text = Slurp(profile);
  EXPECT_EQ(text.rfind("# FingerSight wearer profile, from fingersight study", 0), 0u) << text;
  EXPECT_NE(text.find("#   90 ms: 2 of 40 wrong"), std::string::npos) << text;
  const size_t marker = text.find("# fingersight calibrate:");
  ASSERT_NE(marker, std::string::npos) << text;
  EXPECT_EQ(text.find("# fingersight calibrate:", marker + 1), std::string::npos) << text;
  stdfs::remove(profile);
  stdfs::remove(clip);
}

TEST(Calibrate, ANewProfileIsCreatedAndABrokenOneIsLeftAlone) {
  const std::string profile = TempPath("new.toml");
  stdfs::remove(profile);
  ASSERT_TRUE(firmware::WriteAimProfile(profile, -12, 7).ok());
  firmware::Config config;
  ASSERT_TRUE(firmware::LoadConfigFile(config, profile).ok());
  EXPECT_EQ(config.guidance.aim_dx, -12);
  EXPECT_EQ(config.guidance.aim_dy, 7);

  {
    std::ofstream f(profile);
    f << "[guidance\npulse_ms = 90\n";
  }
  const Status s = firmware::WriteAimProfile(profile, 1, 1);
  EXPECT_EQ(s.message().rfind("cannot update wearer profile " + profile + ":1: ", 0), 0u)
      << s.message();
  EXPECT_EQ(Slurp(profile), "[guidance\npulse_ms = 90\n");
  stdfs::remove(profile);
}

// A camera that never ends: the same frame (the disc at a known offset) over and over.
class EndlessCamera final : public drivers::FrameSource {
 public:
  explicit EndlessCamera(const cv::Mat& bgr) : frame_(testing::ToI420(bgr)) {
    info_.name = "test camera";
    info_.width = bgr.cols;
    info_.height = bgr.rows;
    info_.fps = 30;
  }
  const drivers::SourceInfo& info() const override { return info_; }
  drivers::ReadResult Read(drivers::Frame& f) override {
    const vision::YuvView& v = frame_.view;
    f.y = v.y.data;
    f.u = v.u;
    f.v = v.v;
    f.y_stride = v.y.stride;
    f.chroma_stride = v.chroma_stride;
    f.width = info_.width;
    f.height = info_.height;
    f.format = drivers::PixelFormat::kI420;
    f.sequence = reads_++;
    return drivers::ReadResult::kFrame;
  }
  const std::string& last_error() const override { return error_; }
  uint64_t reads() const { return reads_; }

 private:
  testing::I420Frame frame_;
  drivers::SourceInfo info_;
  std::string error_;
  uint64_t reads_ = 0;
};

TEST(Calibrate, ALiveCameraIsReadForTheFramesAskedFor) {
  cv::Mat bgr = testing::LoadRealBgr(testing::RealPhotoPaths().at(0), {640, 480});
  cv::circle(bgr, {320 - 40, 240 + 30}, 25, kRed, cv::FILLED);
  EndlessCamera camera(bgr);
  CalibrateOptions o;
  o.frames = 20;
  CalibrateResult r;
  const Status s = RunCalibrate(o, camera, nullptr, r);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(camera.reads(), 20u);
  EXPECT_EQ(r.used, 20);
  EXPECT_NEAR(r.dx, -40, 1);
  EXPECT_NEAR(r.dy, 30, 1);
}

TEST(Calibrate, BadOptionsNameTheFlagAndTheFix) {
  CalibrateResult r;
  CalibrateOptions o = Options("/nonexistent/clip.avi");
  o.deadband_px = 50;
  o.max_px = 20;
  EXPECT_EQ(RunCalibrate(o, nullptr, r).message(),
            "--deadband-px 50 is above --max-px 20 (every offset would be zeroed; lower the "
            "deadband)");
  o = Options("/nonexistent/clip.avi");
  EXPECT_NE(RunCalibrate(o, nullptr, r).message().find("no such file"), std::string::npos);
  // A bad --set is firmware::LoadConfig's to refuse, before calibrate runs (config_test and the
  // bad-input table).
}

// A clip for the colour: a dark cherry (it fails the default broad red) at the centre and a
// brighter red lid in a corner (it passes it), over a real photo, trembling a little.
std::string WriteColourClip(const std::string& name, int frames) {
  const std::string path = TempPath(name + ".avi");
  cv::VideoWriter writer(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         30, {640, 480});
  EXPECT_TRUE(writer.isOpened()) << path;
  const cv::Mat photo = testing::LoadRealBgr(testing::RealPhotoPaths().at(0), {640, 480});
  cv::RNG rng(3);
  for (int i = 0; i < frames; ++i) {
    cv::Mat frame = photo.clone();
    const cv::Point tremor(rng.uniform(-2, 3), rng.uniform(-2, 3));
    cv::circle(frame, cv::Point(320, 240) + tremor, 26, cv::Scalar(30, 20, 90), cv::FILLED);
    cv::circle(frame, cv::Point(520, 110) + tremor, 30, cv::Scalar(40, 70, 230), cv::FILLED);
    cv::rectangle(frame, {40, 340}, {120, 420}, cv::Scalar(150, 150, 150), cv::FILLED);  // a mug
    writer.write(frame);
  }
  return path;
}

vision::TargetEstimate FindOnFirstFrame(const std::string& clip, const firmware::Config& config) {
  cv::VideoCapture cap(clip);
  cv::Mat bgr;
  EXPECT_TRUE(cap.read(bgr));
  const testing::I420Frame f = testing::ToI420(bgr);
  std::vector<std::byte> memory(vision::TargetFinder::BytesNeeded(640, 480));
  vision::Arena arena(memory);
  vision::TargetFinder finder;
  EXPECT_EQ(finder.Init(640, 480, config.vision.target, arena), vision::InitError::kNone);
  return finder.Process(f.view);
}

TEST(CalibrateColour, TheLearntColourGoesIntoTheProfileAndTheRingThenFindsThatFoodOnly) {
  const std::string clip = WriteColourClip("colour", 20);
  // The default broad red takes the lid: the cherry fails it.
  const firmware::Config defaults;
  const vision::TargetEstimate before = FindOnFirstFrame(clip, defaults);
  ASSERT_TRUE(before.found);
  EXPECT_LT(std::hypot(before.x - 520, before.y - 110), 4);

  const std::string profile = TempPath("colour.toml");
  {
    std::ofstream f(profile);
    f << "[guidance]\naim_dx = 5\n";
  }
  ColourOptions o;
  o.video = clip;
  o.profile_out = profile;
  ColourResult r;
  ASSERT_TRUE(RunColourCalibrate(o, nullptr, r).ok());
  EXPECT_EQ(r.frames, 20);
  EXPECT_EQ(r.used, 20);
  EXPECT_NEAR(r.colour.area, 3.14159 * 26 * 26, 0.25 * 3.14159 * 26 * 26);

  firmware::Config config;
  ASSERT_TRUE(firmware::LoadConfigFile(config, profile).ok());
  EXPECT_EQ(config.guidance.aim_dx, 5);  // the aim calibration's key is kept
  EXPECT_EQ(config.vision.target.v_min, r.colour.v_min);
  EXPECT_EQ(config.vision.target.u_max, r.colour.u_max);
  const vision::TargetEstimate after = FindOnFirstFrame(clip, config);
  ASSERT_TRUE(after.found);
  EXPECT_LT(std::hypot(after.x - 320, after.y - 240), 4);
  EXPECT_EQ(after.groups, 1);  // the lid no longer passes
  EXPECT_NE(Slurp(profile).find("# fingersight calibrate --colour:"), std::string::npos);
  stdfs::remove(profile);
  stdfs::remove(clip);
}

TEST(CalibrateColour, OneFrameAtAPointAndTheRefusalsNameTheFix) {
  const std::string clip = WriteColourClip("colour_at", 6);
  ColourOptions o;
  o.video = clip;
  o.frame = 3;
  o.at_x = 520;  // the lid this time
  o.at_y = 110;
  ColourResult r;
  ASSERT_TRUE(RunColourCalibrate(o, nullptr, r).ok());
  EXPECT_EQ(r.used, 1);
  EXPECT_EQ(r.frames, 4);  // read up to the frame asked for, no further
  // On a grey mug there is no food: refused, with what to do.
  o.at_x = 80;
  o.at_y = 380;
  o.frame = -1;
  const Status s = RunColourCalibrate(o, nullptr, r);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(r.last_refusal, vision::ColourLearnError::kGrey);
  EXPECT_NE(s.message().find("grey"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("hold the food where the ring looks"), std::string::npos)
      << s.message();
  o.at_x = 700;
  EXPECT_NE(RunColourCalibrate(o, nullptr, r).message().find("outside the 640x480"),
            std::string::npos);
  o.at_x = 10;
  o.frame = 50;
  EXPECT_NE(RunColourCalibrate(o, nullptr, r).message().find("has only 6 frames"),
            std::string::npos);
  o.frame = -1;
  o.at_y = -1;
  EXPECT_NE(RunColourCalibrate(o, nullptr, r).message().find("--at needs both"), std::string::npos);
  stdfs::remove(clip);
}

}  // namespace
}  // namespace fs::calibrate
