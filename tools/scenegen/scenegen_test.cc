// fs_scenegen: determinism, the tip and target truth against the exact masks, the command line.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "fs/bench/truth_file.h"
#include "fs/scenegen/scenegen.h"

namespace fs::scenegen {
namespace {

constexpr ContactEvent kEvents[] = {ContactEvent::kMiss, ContactEvent::kBump,
                                    ContactEvent::kRollLeft, ContactEvent::kRollRight};
constexpr uint64_t kContactSeeds[] = {7001, 7002, 7003};

Options Short(ToolKind tool, uint64_t seed) {
  Options o;
  o.seed = seed;
  o.frames = 40;
  o.tool = tool;
  o.target = true;
  o.distractors = 2;
  o.fingers = true;
  return o;
}

std::unique_ptr<Scene> MakeScene(const Options& o) {
  auto scene = Scene::Make(o);
  EXPECT_TRUE(scene.ok()) << scene.status().message();
  if (!scene.ok()) return nullptr;
  return std::move(scene).value();
}

bool SameRow(const bench::TruthRow& a, const bench::TruthRow& b) {
  return bench::FormatTruthRow(a) == bench::FormatTruthRow(b);
}

TEST(Scenegen, SameSeedSameFramesAndTruth) {
  const Options o = Short(ToolKind::kSteel, 77);
  auto a = MakeScene(o);
  auto b = MakeScene(o);
  ASSERT_TRUE(a && b);
  Frame fa, fb;
  for (int i : {0, 1, 13, 39}) {
    a->Render(i, fa);
    b->Render(i, fb);
    EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0) << "frame " << i;
    EXPECT_TRUE(SameRow(fa.truth, fb.truth)) << "frame " << i;
  }
  // The tool moves with the camera: a grip wobble under 2 px about its rest, so two frames' tips
  // differ by under 4 px, plus a pixel of rasterisation.
  Frame f0;
  a->Render(0, f0);
  for (int i = 1; i < o.frames; i += 4) {
    a->Render(i, fa);
    EXPECT_LE(std::hypot(fa.truth.tip_x - f0.truth.tip_x, fa.truth.tip_y - f0.truth.tip_y), 5.0) << i;
  }
  // Render order does not matter (each frame is a function of the options and its index).
  b->Render(13, fb);
  a->Render(13, fa);
  EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0);
  // Another seed gives another clip.
  auto c = MakeScene(Short(ToolKind::kSteel, 78));
  ASSERT_TRUE(c);
  Frame fc;
  c->Render(13, fc);
  EXPECT_GT(cv::norm(fa.bgr, fc.bgr, cv::NORM_L1), 0);
}

TEST(Scenegen, TipIsTheFarthestToolPixelFromTheEntry) {
  const std::pair<ToolKind, Entry> cases[] = {{ToolKind::kSpoon, Entry::kCorner},
                                               {ToolKind::kFork, Entry::kCentre},
                                               {ToolKind::kSteel, Entry::kCentre},
                                               {ToolKind::kDark, Entry::kCorner},
                                               {ToolKind::kFork, Entry::kCorner}};
  {
    for (const auto& [tool, entry] : cases) {
      Options o = Short(tool, 5);
      o.entry = entry;
      o.frames = 6;
      auto scene = MakeScene(o);
      ASSERT_TRUE(scene);
      Frame f;
      const cv::Point2d e = EntryPoint(entry);
      for (int i = 0; i < o.frames; i += 5) {
        scene->Render(i, f);
        ASSERT_GE(f.truth.tip_x, 0);
        const int tx = static_cast<int>(f.truth.tip_x), ty = static_cast<int>(f.truth.tip_y);
        EXPECT_EQ(f.tool_mask.at<uchar>(ty, tx), 255);
        EXPECT_EQ(f.finger_mask.at<uchar>(ty, tx), 0);
        const double tip_d = std::hypot(tx - e.x, ty - e.y);
        double far = 0;
        for (int y = 0; y < f.tool_mask.rows; ++y) {
          for (int x = 0; x < f.tool_mask.cols; ++x) {
            if (f.tool_mask.at<uchar>(y, x)) far = std::max(far, std::hypot(x - e.x, y - e.y));
          }
        }
        EXPECT_DOUBLE_EQ(tip_d, far);
        // The tool is in the image and reaches well into it.
        EXPECT_GT(tip_d, 200);
        EXPECT_GT(cv::countNonZero(f.tool_mask), 800);
      }
    }
  }
}

TEST(Scenegen, TargetTruthIsTheVisibleRedTarget) {
  Options o = Short(ToolKind::kSpoon, 5001);
  o.frames = 120;
  auto scene = MakeScene(o);
  ASSERT_TRUE(scene);
  Frame f;
  int seen = 0;
  for (int i = 0; i < o.frames; i += 6) {
    scene->Render(i, f);
    const int area = cv::countNonZero(f.target_mask);
    EXPECT_EQ(f.truth.target_area, area) << "frame " << i;
    // Nothing the tool or fingers cover counts.
    cv::Mat both;
    cv::bitwise_and(f.target_mask, f.tool_mask | f.finger_mask, both);
    EXPECT_EQ(cv::countNonZero(both), 0);
    if (area == 0) {
      EXPECT_EQ(f.truth.target_x, -1);
      continue;
    }
    ++seen;
    const cv::Moments m = cv::moments(f.target_mask, true);
    EXPECT_NEAR(f.truth.target_x, m.m10 / m.m00, 1e-9);
    EXPECT_NEAR(f.truth.target_y, m.m01 / m.m00, 1e-9);
    if (area > 400 && f.truth.motion_px < 3) {
      // The pixels are red in the written frame (blur aside): red well above green and blue.
      const cv::Scalar mean = cv::mean(f.bgr, f.target_mask);
      EXPECT_GT(mean[2], mean[1] + 40) << "frame " << i;
      EXPECT_GT(mean[2], mean[0] + 40) << "frame " << i;
    }
  }
  EXPECT_GT(seen, 0) << "the target should come into view in a 120-frame clip";
}

// The longest run of frames without background motion, and the fastest frame.
std::pair<int, double> StillAndFast(const Scene& scene) {
  int run = 0, longest = 0;
  double fastest = 0;
  for (int i = 1; i < scene.frames(); ++i) {
    const double m = scene.MotionPx(i);
    run = m == 0 ? run + 1 : 0;
    longest = std::max(longest, run);
    fastest = std::max(fastest, m);
  }
  return {longest, fastest};
}

TEST(Scenegen, MotionMixes) {
  Options o;
  o.seed = 5001;
  o.frames = 300;
  o.motion = MotionMix::kMixed;
  auto mixed = MakeScene(o);
  o.motion = MotionMix::kSlow;
  auto slow = MakeScene(o);
  ASSERT_TRUE(mixed && slow);
  const auto [mixed_still, mixed_fast] = StillAndFast(*mixed);
  EXPECT_GE(mixed_still, 9);   // a pause of 0.3 s or more
  EXPECT_GT(mixed_fast, 8.0);  // and fast waving
  const auto [slow_still, slow_fast] = StillAndFast(*slow);
  EXPECT_GE(slow_still, 9);
  EXPECT_LE(slow_fast, 3.5);  // drifts of 1-3 px/frame
  EXPECT_EQ(mixed->MotionPx(0), 0);
}

TEST(Scenegen, WritesAClipTheBenchCanRead) {
  const auto dir = std::filesystem::temp_directory_path() / "scenegen_test";
  std::filesystem::create_directories(dir);
  const std::string avi = (dir / "c.avi").string();
  std::ostringstream out, err;
  ASSERT_EQ(Main({"fs_scenegen", "--class", "photo_fork", "--seed", "3", "--frames", "8", "--out", avi},
                 out, err),
            0)
      << err.str();
  std::vector<bench::TruthRow> rows;
  ASSERT_TRUE(bench::ReadTruth((dir / "c.csv").string(), rows).ok());
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0].motion_px, 0);
  EXPECT_GT(std::filesystem::file_size(avi), 10000u);
}

TEST(Scenegen, BadArgumentsSayWhichAndHow) {
  struct Case {
    std::vector<std::string> args;
    std::string names;
  };
  const std::vector<Case> cases = {
      {{"--seed", "1", "--out", "a.avi", "--tool", "knife"}, "--tool"},
      {{"--seed", "x", "--out", "a.avi"}, "--seed"},
      {{"--out", "a.avi"}, "--seed"},
      {{"--seed", "1"}, "--out"},
      {{"--seed", "1", "--out", "a.mp4"}, "--out"},
      {{"--seed", "1", "--out", "a.avi", "--frames", "0"}, "--frames"},
      {{"--seed", "1", "--out", "a.avi", "--class", "photo_knife"}, "--class"},
      {{"--seed", "1", "--out", "a.avi", "--bogus"}, "--bogus"},
      {{"--seed", "1", "--out", "a.avi", "--distractors"}, "--distractors"},
      {{"--seed", "1", "--out", "a.avi", "--event", "kick"}, "--event"},
      {{"--seed", "1", "--out", "a.avi", "--event", "bump", "--range", "mid"}, "--range"},
      {{"--seed", "1", "--out", "a.avi", "--range", "near"}, "--range"},
      {{"--seed", "1", "--out", "a.avi", "--class", "contact_kick"}, "--class"},
      {{"--seed", "1", "--out", "a.avi", "--camera-exposure", "manual"}, "--camera-exposure"},
      {{"--seed", "1", "--out", "a.avi", "--camera-wb", "daylight"}, "--camera-wb"},
      {{"--seed", "1", "--out", "a.avi", "--camera-focus", "far"}, "--camera-focus"},
      {{"--seed", "1", "--out", "a.avi", "--steps"}, "--steps"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"fs_scenegen"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    std::ostringstream out, err;
    EXPECT_EQ(Main(args, out, err), 2) << c.names;
    const std::string e = err.str();
    EXPECT_NE(e.find(c.names), std::string::npos) << e;
    EXPECT_NE(e.find('('), std::string::npos) << "no fix in: " << e;
    EXPECT_EQ(e.find('\n'), e.size() - 1) << "not one line: " << e;
  }
  std::ostringstream out, err;
  EXPECT_EQ(Main({"fs_scenegen", "--seed", "1", "--frames", "2", "--out", "/nonexistent/dir/a.avi"}, out, err), 1);
  EXPECT_NE(err.str().find("/nonexistent/dir/a"), std::string::npos) << err.str();
}

// --- contact events ----------------------------------------------------------------------------

Options Contact(ContactEvent event, uint64_t seed) {
  Options o;
  o.seed = seed;
  o.frames = 240;
  o.event = event;
  o.target = true;
  o.fingers = true;
  return o;
}

// How the target moved on the table from just before the event to frame `to`, as the camera of
// the frame before the event sees it (the target's own motion, without the camera's).
cv::Point2d WorldMotionInImage(const Scene& s, int to) {
  const ContactInfo& c = s.contact();
  const int before = c.event_frame - 1;
  return s.WorldToImage(before, c.target_world[to]) -
         s.WorldToImage(before, c.target_world[before]);
}

// Where the target is seen relative to the tool tip in frame i.
cv::Point2d FromTip(const Scene& s, int i) {
  const ContactInfo& c = s.contact();
  return s.WorldToImage(i, c.target_world[i]) - s.WorldToImage(i, c.tip_world[i]);
}

TEST(ScenegenContact, ABumpPushesTheTargetAheadAlongTheTool) {
  for (uint64_t seed : kContactSeeds) {
    auto scene = MakeScene(Contact(ContactEvent::kBump, seed));
    ASSERT_TRUE(scene);
    const ContactInfo& c = scene->contact();
    // Over the first 10 frames of the event: ahead along the tool by 0.3 radii or more, and more
    // ahead than to either side.
    const cv::Point2d moved = c.target_world[c.event_frame + 9] - c.target_world[c.event_frame - 1];
    const cv::Point2d axis = c.axis_world[c.event_frame];
    const double ahead = moved.dot(axis), side = moved.x * axis.y - moved.y * axis.x;
    const double r = c.radius_mm * kWorldPxPerMm;
    EXPECT_GE(ahead, 0.3 * r) << "seed " << seed;
    EXPECT_LE(std::abs(side), ahead) << "seed " << seed;
    // Seen from where the camera was: away from the tip (up the image, beyond it).
    EXPECT_LE(WorldMotionInImage(*scene, c.event_frame + 9).y, -5.0) << "seed " << seed;
  }
}

TEST(ScenegenContact, APathNearTheTablesHorizonIsRefusedNotRendered) {
  // contact_roll_right, seed 11 (the whole clip): the planned path runs where the map from image
  // to table diverges; it used to render 5968 px of motion in a frame and abort in a 25 GB blur.
  Options o = Contact(ContactEvent::kRollRight, 11);
  const auto scene = Scene::Make(o);
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("seed 11"), std::string::npos);
  EXPECT_NE(scene.status().message().find("choose another --seed"), std::string::npos);
  // Every planned frame of a made scene moves the view at most kMaxMotionPx.
  o.seed = 12;
  const auto fine = MakeScene(o);
  ASSERT_TRUE(fine);
  for (int i = 0; i < fine->frames(); ++i) EXPECT_LE(fine->MotionPx(i), kMaxMotionPx) << i;
}

TEST(ScenegenContact, ARollSendsTheTargetToItsSide) {
  for (ContactEvent event : {ContactEvent::kRollLeft, ContactEvent::kRollRight}) {
    const double sign = event == ContactEvent::kRollLeft ? -1.0 : 1.0;
    for (uint64_t seed : kContactSeeds) {
      auto scene = MakeScene(Contact(event, seed));
      ASSERT_TRUE(scene);
      const ContactInfo& c = scene->contact();
      const int last = c.end_frame - 1;
      // The target's own motion over the contact phase goes to that side of the image, and a
      // third of a second after the contact it is on that side of the tip (later a hand that
      // goes on may carry the tool past it).
      EXPECT_GE(sign * WorldMotionInImage(*scene, last).x, 2.0) << EventName(event) << seed;
      EXPECT_GE(sign * FromTip(*scene, c.event_frame + 9).x, 10.0) << EventName(event) << seed;
    }
  }
}

TEST(ScenegenContact, AMissLeavesTheTargetWhereItLayBehindTheTip) {
  for (uint64_t seed : kContactSeeds) {
    auto scene = MakeScene(Contact(ContactEvent::kMiss, seed));
    ASSERT_TRUE(scene);
    const ContactInfo& c = scene->contact();
    for (int i = 0; i < scene->frames(); ++i) {
      ASSERT_EQ(c.target_world[i], c.target_world[0]) << "seed " << seed << " frame " << i;
    }
    // The tool went past it: by the end of the contact phase it is below the tip in the image.
    EXPECT_GE(FromTip(*scene, c.end_frame - 1).y, 10.0) << "seed " << seed;
  }
}

TEST(ScenegenContact, TheEventIsOneRunFromWhereTheTargetStartsMoving) {
  for (ContactEvent event : kEvents) {
    for (uint64_t seed : kContactSeeds) {
      auto scene = MakeScene(Contact(event, seed));
      ASSERT_TRUE(scene);
      const ContactInfo& c = scene->contact();
      const int n = scene->frames();
      int runs = 0, first = -1, length = 0;
      for (int i = 0; i < n; ++i) {
        const bool on = std::string(scene->EventAt(i)) == EventName(event);
        if (!on) {
          EXPECT_EQ(std::string(scene->EventAt(i)), "none");
          continue;
        }
        if (i == 0 || std::string(scene->EventAt(i - 1)) == "none") {
          ++runs;
          first = i;
        }
        ++length;
        EXPECT_EQ(std::string(scene->PhaseAt(i)), "contact") << i;
      }
      const std::string what = std::string(EventName(event)) + " seed " + std::to_string(seed);
      ASSERT_EQ(runs, 1) << what;
      EXPECT_EQ(first, c.event_frame) << what;
      EXPECT_GE(length, 10) << what;
      EXPECT_EQ(std::string(scene->PhaseAt(first - 1)), "approach") << what;
      EXPECT_EQ(std::string(scene->PhaseAt(n - 1)), "after") << what;
      if (event != ContactEvent::kMiss) {
        // The first frame the target has moved is the first of the run.
        EXPECT_EQ(c.target_world[first - 1], c.target_world[0]) << what;
        EXPECT_NE(c.target_world[first], c.target_world[0]) << what;
        EXPECT_GE(first, 0.35 * n - 1) << what;
        EXPECT_LE(first, 0.65 * n + 1) << what;
      }
    }
  }
  // The rendered truth carries the same labels.
  auto scene = MakeScene(Contact(ContactEvent::kRollLeft, 7001));
  ASSERT_TRUE(scene);
  Frame f;
  for (int i : {scene->contact().event_frame - 1, scene->contact().event_frame}) {
    scene->Render(i, f);
    EXPECT_EQ(f.truth.phase, scene->PhaseAt(i));
    EXPECT_EQ(f.truth.event, scene->EventAt(i));
    EXPECT_EQ(f.truth.target_area, cv::countNonZero(f.target_mask));
    EXPECT_GT(f.truth.target_area, 300) << "the target is at the tip, in view";
  }
}

TEST(ScenegenContact, ANearTargetLooksLargerThanAFarOne) {
  Options o = Contact(ContactEvent::kBump, 7002);
  o.range = ContactRange::kNear;
  auto near = MakeScene(o);
  o.range = ContactRange::kFar;
  auto far = MakeScene(o);
  ASSERT_TRUE(near && far);
  EXPECT_LE(near->contact().range_mm, 78);
  EXPECT_GE(far->contact().range_mm, 100);
  Frame fn, ff;
  near->Render(near->contact().event_frame - 1, fn);
  far->Render(far->contact().event_frame - 1, ff);
  EXPECT_GT(fn.truth.target_area, 1.5 * ff.truth.target_area);
}

TEST(ScenegenContact, EventNoneWritesTheSameClipAsBefore) {
  const auto dir = std::filesystem::temp_directory_path() / "scenegen_test";
  std::filesystem::create_directories(dir);
  const std::string a = (dir / "none_a.avi").string(), b = (dir / "none_b.avi").string();
  std::ostringstream out, err;
  const std::vector<std::string> args = {"fs_scenegen", "--class", "photo_spoon", "--seed", "9",
                                         "--frames", "3"};
  std::vector<std::string> with = args, without = args;
  with.insert(with.end(), {"--event", "none", "--out", a});
  without.insert(without.end(), {"--out", b});
  ASSERT_EQ(Main(with, out, err), 0) << err.str();
  ASSERT_EQ(Main(without, out, err), 0) << err.str();
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    return all.str();
  };
  EXPECT_EQ(bytes(a), bytes(b));
  EXPECT_EQ(bytes((dir / "none_a.csv").string()), bytes((dir / "none_b.csv").string()));
  EXPECT_NE(bytes((dir / "none_a.csv").string()).find(",none,none,"), std::string::npos);
}


// --- camera settings ---------------------------------------------------------------------------

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

TEST(ScenegenCamera, DefaultSettingsWriteTheSameClipAsBefore) {
  const auto dir = std::filesystem::temp_directory_path() / "scenegen_test";
  std::filesystem::create_directories(dir);
  const std::string a = (dir / "cam_a.avi").string(), b = (dir / "cam_b.avi").string();
  const std::vector<std::string> args = {"fs_scenegen", "--class", "photo_fork", "--seed", "9",
                                         "--frames", "3"};
  std::vector<std::string> with = args, without = args;
  // The defaults spelt out, and a steps file: neither changes the clip or its truth.
  with.insert(with.end(), {"--camera-exposure", "auto", "--camera-wb", "lock", "--camera-focus",
                           "mid", "--steps", (dir / "cam_a.steps.csv").string(), "--out", a});
  without.insert(without.end(), {"--out", b});
  std::ostringstream out, err;
  ASSERT_EQ(Main(with, out, err), 0) << err.str();
  ASSERT_EQ(Main(without, out, err), 0) << err.str();
  EXPECT_EQ(FileBytes(a), FileBytes(b));
  EXPECT_EQ(FileBytes((dir / "cam_a.csv").string()), FileBytes((dir / "cam_b.csv").string()));
}

// Mean B, G, R over the pixels neither frame has clipped (so the ratio of two is a gain's).
cv::Scalar UnclippedMean(const cv::Mat& bgr, const cv::Mat& other) {
  cv::Mat ok;
  cv::inRange(bgr, cv::Scalar(8, 8, 8), cv::Scalar(245, 245, 245), ok);
  cv::Mat ok2;
  cv::inRange(other, cv::Scalar(8, 8, 8), cv::Scalar(245, 245, 245), ok2);
  return cv::mean(bgr, ok & ok2);
}

const CameraStep* FirstStep(const Scene& scene, CameraStep::Kind kind) {
  for (const CameraStep& s : scene.steps()) {
    if (s.kind == kind) return &s;
  }
  return nullptr;
}

TEST(ScenegenCamera, ExposureLockHoldsTheGainWhereAutoSteps) {
  Options o = Short(ToolKind::kSpoon, 5001);
  o.frames = 150;
  auto automatic = MakeScene(o);
  o.exposure = ExposureMode::kLock;
  auto locked = MakeScene(o);
  ASSERT_TRUE(automatic && locked);
  EXPECT_EQ(FirstStep(*locked, CameraStep::Kind::kExposure), nullptr);
  const CameraStep* step = FirstStep(*automatic, CameraStep::Kind::kExposure);
  ASSERT_NE(step, nullptr);
  ASSERT_LT(step->frame + step->frames, o.frames);
  Frame a, l;
  // Up to the step the two are the same clip: the world, motion and noise are paired.
  automatic->Render(step->frame - 1, a);
  locked->Render(step->frame - 1, l);
  EXPECT_EQ(cv::norm(a.bgr, l.bgr, cv::NORM_INF), 0);
  // After it, auto's frame is its gain change brighter or darker than lock's, in every channel.
  automatic->Render(step->frame + step->frames, a);
  locked->Render(step->frame + step->frames, l);
  EXPECT_TRUE(SameRow(a.truth, l.truth));
  const cv::Scalar ma = UnclippedMean(a.bgr, l.bgr), ml = UnclippedMean(l.bgr, a.bgr);
  EXPECT_GE(std::abs(step->g - 1), 0.09);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ma[c] / ml[c], step->g, 0.03) << "channel " << c;
}

TEST(ScenegenCamera, AutoWhiteBalanceTurnsTheColourAfterAStep) {
  Options o = Short(ToolKind::kSpoon, 5004);
  o.frames = 200;
  o.distractors = 1;
  o.exposure = ExposureMode::kLock;  // the colour alone
  auto locked = MakeScene(o);
  o.white_balance = WhiteBalanceMode::kAuto;
  auto automatic = MakeScene(o);
  ASSERT_TRUE(automatic && locked);
  EXPECT_TRUE(locked->steps().empty());
  const CameraStep* step = FirstStep(*automatic, CameraStep::Kind::kWhiteBalance);
  ASSERT_NE(step, nullptr) << "a 200-frame clip over wood, photos and a plate should turn the AWB";
  ASSERT_LT(step->frame + step->frames, o.frames);
  EXPECT_EQ(step->g, 1.0);
  EXPECT_GE(std::max(std::abs(step->r - 1), std::abs(step->b - 1)), 0.025);
  Frame a, l;
  automatic->Render(step->frame - 1, a);
  locked->Render(step->frame - 1, l);
  EXPECT_EQ(cv::norm(a.bgr, l.bgr, cv::NORM_INF), 0);
  // After the step the R/G and B/G of the whole view have turned by the step's factors.
  automatic->Render(step->frame + step->frames, a);
  locked->Render(step->frame + step->frames, l);
  const cv::Scalar ma = UnclippedMean(a.bgr, l.bgr), ml = UnclippedMean(l.bgr, a.bgr);
  const double rg = (ma[2] / ma[1]) / (ml[2] / ml[1]), bg = (ma[0] / ma[1]) / (ml[0] / ml[1]);
  EXPECT_NEAR(rg, step->r, 0.01);
  EXPECT_NEAR(bg, step->b, 0.01);
}

// Mean squared Sobel gradient of the grey image over `where`.
double GradientEnergy(const cv::Mat& bgr, const cv::Mat& where) {
  cv::Mat grey, dx, dy;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, dx, CV_32F, 1, 0);
  cv::Sobel(grey, dy, CV_32F, 0, 1);
  return cv::mean(dx.mul(dx) + dy.mul(dy), where)[0];
}

// A band 1-4 px inside the tool's outline (the Sobel there sees the tool's edge fall off, not
// the world's texture beside it), and the world well away from the tool and fingers.
std::pair<cv::Mat, cv::Mat> ToolEdgeAndWorld(const Frame& f) {
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7));
  cv::Mat inside, deep, hand, far;
  cv::erode(f.tool_mask, inside, cv::Mat());
  cv::erode(inside, deep, k);
  cv::dilate(f.tool_mask | f.finger_mask, hand, k, {-1, -1}, 5);
  cv::bitwise_not(hand, far);
  return {inside & ~deep, far};
}

int StillFrame(const Scene& scene) {
  for (int i = 11; i < scene.frames(); ++i) {
    if (scene.MotionPx(i) == 0) return i;
  }
  return 11;
}

TEST(ScenegenCamera, NearFocusBlursTheWorldAndWorldFocusTheTool) {
  for (uint64_t seed : {5001, 5002, 5003, 5004, 5005}) {
    Options o = Short(ToolKind::kSpoon, seed);
    o.frames = 120;
    o.focus = FocusMode::kNear;
    auto near = MakeScene(o);
    o.focus = FocusMode::kWorld;
    auto world = MakeScene(o);
    ASSERT_TRUE(near && world);
    // In a pause (no motion blur), the world's texture away from the hand has more gradient
    // energy focused on it than focused on the tool.
    const int i = StillFrame(*near);
    Frame n, w;
    near->Render(i, n);
    world->Render(i, w);
    const cv::Mat far = ToolEdgeAndWorld(n).second;
    EXPECT_GT(GradientEnergy(w.bgr, far), 1.05 * GradientEnergy(n.bgr, far)) << "seed " << seed;
    // The tool the other way round. Its blur differs by 0.05-0.45 px only (a small lens's deep
    // field, camera.cc), under what the edge's gradient energy resolves beside the world's
    // texture, so this is the plan's; AutoFocusHunts renders the larger swings.
    for (int f : {0, i, o.frames - 1}) {
      EXPECT_LT(near->CameraAt(f).tool_blur, world->CameraAt(f).tool_blur) << seed << " " << f;
      EXPECT_GT(near->CameraAt(f).world_blur, world->CameraAt(f).world_blur) << seed << " " << f;
    }
  }
}

TEST(ScenegenCamera, AutoFocusHuntsBetweenTheToolAndTheWorld) {
  Options o = Short(ToolKind::kFork, 5002);
  o.frames = 300;
  o.focus = FocusMode::kNear;
  auto near = MakeScene(o);
  o.focus = FocusMode::kAuto;
  auto hunting = MakeScene(o);
  ASSERT_TRUE(near && hunting);
  // Paired frame by frame with the fixed near focus (the same motion blur), the world's texture
  // is as sharp while the AF is on the tool and sharper while it is on the world.
  int on_tool = 0, on_world = 0;
  double moved = 0, blur_lo = 1e9, blur_hi = 0;
  Frame n, h;
  for (int i = 5; i < o.frames; i += 5) {
    near->Render(i, n);
    hunting->Render(i, h);
    const cv::Mat far = ToolEdgeAndWorld(n).second;
    const double ratio = GradientEnergy(h.bgr, far) / GradientEnergy(n.bgr, far);
    on_tool += ratio > 0.98 && ratio < 1.02;
    on_world += ratio > 1.04;
    moved = std::max(moved,
                     std::hypot(h.truth.tip_x - n.truth.tip_x, h.truth.tip_y - n.truth.tip_y));
    blur_lo = std::min(blur_lo, hunting->CameraAt(i).tool_blur);
    blur_hi = std::max(blur_hi, hunting->CameraAt(i).tool_blur);
  }
  EXPECT_GE(on_tool, 5);
  EXPECT_GE(on_world, 5);
  // The tool's blur swings with it, and the image breathes: the tip moves.
  EXPECT_GE(blur_hi - blur_lo, 0.1);
  EXPECT_GE(moved, 1.0);
}

TEST(ScenegenCamera, StepsFileListsTheClipsSteps) {
  const auto dir = std::filesystem::temp_directory_path() / "scenegen_test";
  std::filesystem::create_directories(dir);
  const std::string avi = (dir / "steps.avi").string(), steps = (dir / "steps.csv.steps").string();
  std::ostringstream out, err;
  ASSERT_EQ(Main({"fs_scenegen", "--seed", "5001", "--frames", "120", "--camera-wb", "auto",
                  "--steps", steps, "--out", avi},
                 out, err),
            0)
      << err.str();
  Options o;
  o.seed = 5001;
  o.frames = 120;
  o.white_balance = WhiteBalanceMode::kAuto;
  auto scene = MakeScene(o);
  ASSERT_TRUE(scene);
  std::istringstream lines(FileBytes(steps));
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  EXPECT_EQ(line, kStepsCsvHeader);
  size_t rows = 0, exposure = 0;
  while (std::getline(lines, line)) {
    ASSERT_LT(rows, scene->steps().size());
    const CameraStep& s = scene->steps()[rows++];
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(s.frame));
    exposure += line.find(",exposure,") != std::string::npos;
  }
  EXPECT_EQ(rows, scene->steps().size());
  EXPECT_GE(exposure, 1u);
}

}  // namespace
}  // namespace fs::scenegen
