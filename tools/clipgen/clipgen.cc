#include "fs/clipgen/clipgen.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <utility>

namespace fs::clipgen {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// Geometry is designed at 640x480 and scales with the frame width.
constexpr double kRefWidth = 640;
// Focal length for a 60-degree horizontal field of view, as a fraction of the width.
constexpr double kFocalPerWidth = 0.866;
// Image pixels per desk pixel at the image centre for the base pose (a 65 px checker square
// shows as ~52 px).
constexpr double kCentreScale = 0.8;
// The camera looks along the finger, tilted from straight down toward the far side of the desk.
constexpr double kBasePitch = 30 * kDeg;
// RMS background speed at the image centre from translation alone (image px per second at
// 640x480); rotations add to it. About 13 px/frame at 30 fps, so most frames fall in the
// 5-25 px/frame range the detector needs.
constexpr double kWaveSpeed = 400;
// Shutter open for this fraction of the frame interval; the sub-frames spread over it.
constexpr double kExposureFraction = 0.4;
constexpr int kSubFrames = 3;
// Grid step of the exactly projected points of a render map.
constexpr int kMapStep = 8;
// Renders are the main cost, so the sub-frames adapt to the spread between the first and the
// last: below kOneRenderPx the blur is invisible (one render); below kTwoRendersPx two renders
// at most 2 px apart look smooth; above, three (see Next()).
constexpr double kOneRenderPx = 0.25;
constexpr double kTwoRendersPx = 4;

constexpr int kWorldWidth = 2400;
constexpr int kWorldHeight = 1800;

// Contact timeline in seconds (16, 54 and 75 frames at 30 fps); waving fills the rest.
constexpr double kContactSeconds = 0.53;
constexpr double kAfterSeconds = 1.8;
constexpr double kApproachSeconds = 2.5;
constexpr int kMinContactFrames = 20;

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
double Smoothstep(double x) {
  const double s = Clamp01(x);
  return s * s * (3 - 2 * s);
}
double Lerp(double a, double b, double w) { return a + (b - a) * w; }
cv::Point2d Lerp(cv::Point2d a, cv::Point2d b, double w) { return a + (b - a) * w; }
double Norm(cv::Point2d p) { return std::hypot(p.x, p.y); }

// Independent random streams, so that for example a different tool does not change the path.
enum class Stream : uint64_t {
  kCamera = 1,
  kWorld,
  kTool,
  kTarget,
  kNoise,
  kNoiseOffsets,
  kExposure
};

cv::RNG MakeRng(uint32_t seed, Stream stream) {
  const uint64_t state =
      (uint64_t{seed} << 24) ^ (static_cast<uint64_t>(stream) * 0x9E3779B97F4A7C15ull);
  return cv::RNG(state);
}

double Uniform(cv::RNG& rng, double lo, double hi) { return rng.uniform(lo, hi); }

// ---------------------------------------------------------------------------------------------
// Smooth motion: sums of a few sinusoids with seeded frequencies and phases.

struct Wave {
  double amp = 0;
  double freq = 0;  // Hz
  double phase = 0;
};
using Waves = std::array<Wave, 3>;

double Eval(const Waves& waves, double t) {
  double sum = 0;
  for (const Wave& w : waves) sum += w.amp * std::sin(2 * kPi * w.freq * t + w.phase);
  return sum;
}

// Mean square of the derivative of a sum of sinusoids with distinct frequencies.
double MeanSquareRate(const Waves& waves) {
  double sum = 0;
  for (const Wave& w : waves) sum += 0.5 * std::pow(2 * kPi * w.freq * w.amp, 2);
  return sum;
}

Waves MakeWaves(cv::RNG& rng, double amp, std::array<double, 3> weights, double f_lo, double f_hi) {
  Waves waves;
  for (int i = 0; i < 3; ++i) {
    // Octave-spaced bands so the terms do not beat into long pauses.
    const double lo = f_lo * std::pow(2.0, i);
    const double hi = f_hi * std::pow(2.0, i);
    waves[i] = {amp * weights[i], Uniform(rng, lo, hi), Uniform(rng, 0, 2 * kPi)};
  }
  return waves;
}

// ---------------------------------------------------------------------------------------------
// Camera over the desk. World: x right, y toward the wearer, z down into the desk (the desk is
// z = 0, the camera at z = -height). Angles in radians.

struct Pose {
  double cx = 0;
  double cy = 0;
  double height = 0;
  double heading = 0;  // about the vertical
  double pitch = 0;    // from straight down toward -y (the far side of the desk)
  double roll = 0;     // about the optical axis
};

template <class F>
Pose Combine(const Pose& a, const Pose& b, F f) {
  return {f(a.cx, b.cx),           f(a.cy, b.cy),       f(a.height, b.height),
          f(a.heading, b.heading), f(a.pitch, b.pitch), f(a.roll, b.roll)};
}

class Camera {
 public:
  Camera(int width, int height)
      : f_(kFocalPerWidth * width), ppx_((width - 1) * 0.5), ppy_((height - 1) * 0.5) {}

  double focal() const { return f_; }

  cv::Matx33d Rotation(const Pose& p) const {
    const double ch = std::cos(p.heading), sh = std::sin(p.heading);
    const double cp = std::cos(p.pitch), sp = std::sin(p.pitch);
    const double cr = std::cos(p.roll), sr = std::sin(p.roll);
    const cv::Matx33d heading(ch, sh, 0, -sh, ch, 0, 0, 0, 1);
    const cv::Matx33d pitch(1, 0, 0, 0, cp, sp, 0, -sp, cp);
    const cv::Matx33d roll(cr, sr, 0, -sr, cr, 0, 0, 0, 1);
    return roll * pitch * heading;
  }

  // Desk plane (z = 0) to image.
  cv::Matx33d Homography(const Pose& p) const {
    const cv::Matx33d k(f_, 0, ppx_, 0, f_, ppy_, 0, 0, 1);
    const cv::Matx33d m(1, 0, -p.cx, 0, 1, -p.cy, 0, 0, p.height);
    return k * Rotation(p) * m;
  }

  // Image position of a world point; *depth <= 0 means behind the camera.
  cv::Point2d Project(const Pose& p, const cv::Vec3d& world, double* depth) const {
    const cv::Vec3d c = Rotation(p) * (world - cv::Vec3d(p.cx, p.cy, -p.height));
    *depth = c[2];
    if (c[2] <= 1e-9) return {-1e9, -1e9};
    return {f_ * c[0] / c[2] + ppx_, f_ * c[1] / c[2] + ppy_};
  }

  // Where the ray through an image point meets the plane z = plane_z.
  cv::Vec3d BackProject(const Pose& p, cv::Point2d image, double plane_z) const {
    const cv::Vec3d ray =
        Rotation(p).t() * cv::Vec3d((image.x - ppx_) / f_, (image.y - ppy_) / f_, 1);
    const double lambda = (plane_z + p.height) / ray[2];
    return cv::Vec3d(p.cx, p.cy, -p.height) + lambda * ray;
  }

  // Slides the camera over the desk (height and angles kept) until world lands on image.
  Pose Aim(Pose p, const cv::Vec3d& world, cv::Point2d image) const {
    const cv::Vec3d ray =
        Rotation(p).t() * cv::Vec3d((image.x - ppx_) / f_, (image.y - ppy_) / f_, 1);
    const double lambda = (world[2] + p.height) / ray[2];
    p.cx = world[0] - lambda * ray[0];
    p.cy = world[1] - lambda * ray[1];
    return p;
  }

 private:
  double f_;
  double ppx_;
  double ppy_;
};

cv::Point2d Apply(const cv::Matx33d& h, cv::Point2d p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

// "Spontaneous, smooth" waving (seed 001 §2.2.1): translation, heading, pitch, roll and height
// each follow a sum of sinusoids.
class WavingPath {
 public:
  WavingPath() = default;
  WavingPath(cv::RNG& rng, const Camera& camera, cv::Point2d look_at, cv::Point2d image_centre) {
    // Distance along the optical axis to the desk at the image centre.
    const double axis_depth = kFocalPerWidth * kRefWidth / kCentreScale;
    base_.pitch = kBasePitch + Uniform(rng, -3, 3) * kDeg;
    base_.heading = Uniform(rng, -10, 10) * kDeg;
    base_.height = axis_depth * std::cos(base_.pitch);
    base_ = camera.Aim(base_, cv::Vec3d(look_at.x, look_at.y, 0), image_centre);

    x_ = MakeWaves(rng, 1, {1.0, 0.5, 0.25}, 0.30, 0.55);
    y_ = MakeWaves(rng, 1, {0.8, 0.45, 0.2}, 0.28, 0.50);
    // Scale translation so its RMS image speed at the centre is kWaveSpeed.
    const double world_speed = kWaveSpeed * axis_depth / (kFocalPerWidth * kRefWidth);
    const double gain = world_speed / std::sqrt(MeanSquareRate(x_) + MeanSquareRate(y_));
    for (Wave& w : x_) w.amp *= gain;
    for (Wave& w : y_) w.amp *= gain;
    heading_ = MakeWaves(rng, 5 * kDeg, {1.0, 0.4, 0.2}, 0.20, 0.40);
    pitch_ = MakeWaves(rng, 3 * kDeg, {1.0, 0.4, 0.2}, 0.25, 0.45);
    roll_ = MakeWaves(rng, 5 * kDeg, {1.0, 0.4, 0.2}, 0.20, 0.40);
    height_ = MakeWaves(rng, 0.05 * base_.height, {1.0, 0.4, 0.2}, 0.15, 0.35);
  }

  Pose At(double t) const {
    Pose p = base_;
    p.cx += Eval(x_, t);
    p.cy += Eval(y_, t);
    p.height += Eval(height_, t);
    p.heading += Eval(heading_, t);
    p.pitch += Eval(pitch_, t);
    p.roll += Eval(roll_, t);
    return p;
  }
  const Pose& base() const { return base_; }

 private:
  Pose base_;
  Waves x_, y_, heading_, pitch_, roll_, height_;
};

// ---------------------------------------------------------------------------------------------
// World textures: desk pixels, BGRA (CV_8UC4), which remaps faster than BGR.

// Band-limited noise in [-1, 1]: random values on a grid of cell-sized steps, interpolated
// bicubically to at most 16 samples per cell and bilinearly from there (the same look as
// bicubic all the way, at a fraction of the cost for large cells).
cv::Mat SmoothNoise(cv::RNG& rng, cv::Size size, cv::Size cell) {
  constexpr int kMargin = 2;  // cells on each side, so bicubic sees no border
  cv::Mat coarse(size.height / cell.height + 2 * kMargin + 1,
                 size.width / cell.width + 2 * kMargin + 1, CV_32F);
  rng.fill(coarse, cv::RNG::UNIFORM, -1.0, 1.0);
  const cv::Size step(std::min(cell.width, 16), std::min(cell.height, 16));
  cv::Mat mid;
  cv::resize(coarse, mid, cv::Size(coarse.cols * step.width, coarse.rows * step.height), 0, 0,
             cv::INTER_CUBIC);
  const cv::Rect inner(kMargin * step.width, kMargin * step.height,
                       size.width * step.width / cell.width,
                       size.height * step.height / cell.height);
  cv::Mat fine;
  cv::resize(mid(inner), fine, size, 0, 0, cv::INTER_LINEAR);
  return fine;
}

// Drawn at half resolution: the desk shows only around the sheet, and the grain survives.
cv::Mat WoodDesk(cv::RNG& rng) {
  const cv::Size size(kWorldWidth / 2, kWorldHeight / 2);
  // Wood tones kept low in red-minus-green so a bright, over-exposed desk still fails a red
  // target threshold.
  static const std::array<cv::Vec3f, 3> kWood = {cv::Vec3f(82, 118, 152), cv::Vec3f(58, 80, 106),
                                                 cv::Vec3f(118, 150, 172)};
  const cv::Vec3f base = kWood[rng.uniform(0, static_cast<int>(kWood.size()))];
  const cv::Mat tone = SmoothNoise(rng, size, {150, 150});
  const cv::Mat warp = SmoothNoise(rng, size, {80, 45});
  // Streaks: coarse along x, fine across, as in sawn grain.
  const cv::Mat grain = SmoothNoise(rng, size, {45, 1});
  const double period = Uniform(rng, 8, 14);
  cv::Mat out(size, CV_8UC4, cv::Scalar::all(255));
  for (int y = 0; y < size.height; ++y) {
    const float* t = tone.ptr<float>(y);
    const float* w = warp.ptr<float>(y);
    const float* g = grain.ptr<float>(y);
    cv::Vec4b* o = out.ptr<cv::Vec4b>(y);
    for (int x = 0; x < size.width; ++x) {
      const double ring = std::sin((y + 35.0 * w[x]) * 2 * kPi / period);
      const double shade = 1 + 0.10 * t[x] + 0.07 * g[x] + 0.05 * ring;
      for (int c = 0; c < 3; ++c) o[x][c] = cv::saturate_cast<uchar>(base[c] * shade);
    }
  }
  cv::Mat full;
  cv::resize(out, full, cv::Size(kWorldWidth, kWorldHeight), 0, 0, cv::INTER_LINEAR);
  return full;
}

// A printed checkerboard sheet lying slightly rotated on the desk. Pixels whose four corners
// see the same material are filled directly; the rest (edges) are 3x3 supersampled.
void DrawCheckerSheet(cv::RNG& rng, cv::Mat& world, cv::Point2d centre) {
  const double square = Uniform(rng, 55, 75);
  const int cols = static_cast<int>(std::lround(1320 / square));
  const int rows = static_cast<int>(std::lround(940 / square));
  const double margin = 0.6 * square;
  const double half_w = cols * square / 2 + margin;
  const double half_h = rows * square / 2 + margin;
  const double angle = (rng.uniform(0, 2) == 0 ? -1 : 1) * Uniform(rng, 2, 8) * kDeg;
  const double ca = std::cos(angle), sa = std::sin(angle);
  const cv::Vec3f paper(Uniform(rng, 218, 226), Uniform(rng, 228, 234), Uniform(rng, 232, 238));
  const cv::Vec3f ink(38, 36, 42);
  // Paper fibre: white noise at half resolution, blurred and stretched to the desk.
  cv::Mat fibre(world.rows / 2, world.cols / 2, CV_32F);
  rng.fill(fibre, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::GaussianBlur(fibre, fibre, cv::Size(0, 0), 0.7);
  cv::resize(fibre, fibre, world.size(), 0, 0, cv::INTER_LINEAR);
  const cv::Mat tint = SmoothNoise(rng, world.size(), {400, 400});

  // 0 desk, 1 paper, 2 ink at a desk point.
  auto material = [&](double x, double y) {
    const double dx = x - centre.x, dy = y - centre.y;
    const double a = ca * dx + sa * dy;  // sheet coordinates
    const double b = -sa * dx + ca * dy;
    if (std::abs(a) > half_w || std::abs(b) > half_h) return 0;
    const double ga = a + cols * square / 2;
    const double gb = b + rows * square / 2;
    if (ga < 0 || gb < 0 || ga >= cols * square || gb >= rows * square) return 1;
    const int ia = static_cast<int>(ga / square);
    const int ib = static_cast<int>(gb / square);
    return (ia + ib) % 2 == 0 ? 2 : 1;
  };

  const double reach = std::hypot(half_w, half_h) + 2;
  const int x0 = std::max(0, static_cast<int>(centre.x - reach));
  const int x1 = std::min(world.cols, static_cast<int>(centre.x + reach));
  const int y0 = std::max(0, static_cast<int>(centre.y - reach));
  const int y1 = std::min(world.rows, static_cast<int>(centre.y + reach));
  constexpr int kSs = 3;
  // Materials at pixel corners, (x - 0.5, y - 0.5) for the row above and the row below.
  std::vector<int> above(x1 - x0 + 1), below(x1 - x0 + 1);
  for (int x = x0; x <= x1; ++x) above[x - x0] = material(x - 0.5, y0 - 0.5);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x <= x1; ++x) below[x - x0] = material(x - 0.5, y + 0.5);
    cv::Vec4b* o = world.ptr<cv::Vec4b>(y);
    const float* fb = fibre.ptr<float>(y);
    const float* tn = tint.ptr<float>(y);
    for (int x = x0; x < x1; ++x) {
      const int i = x - x0;
      const int m = above[i];
      int on_paper = 0;
      int on_ink = 0;
      if (m == above[i + 1] && m == below[i] && m == below[i + 1]) {
        on_paper = m == 0 ? 0 : kSs * kSs;
        on_ink = m == 2 ? kSs * kSs : 0;
      } else {
        for (int sy = 0; sy < kSs; ++sy) {
          for (int sx = 0; sx < kSs; ++sx) {
            const int k = material(x + (sx + 0.5) / kSs - 0.5, y + (sy + 0.5) / kSs - 0.5);
            on_paper += k != 0;
            on_ink += k == 2;
          }
        }
      }
      if (on_paper == 0) continue;
      const double wp = static_cast<double>(on_paper - on_ink) / (kSs * kSs);
      const double wi = static_cast<double>(on_ink) / (kSs * kSs);
      const double wd = 1 - wp - wi;
      const double paper_shade = 1 + 0.012 * fb[x] + 0.015 * tn[x];
      for (int c = 0; c < 3; ++c) {
        const double v = wd * o[x][c] + wp * paper[c] * paper_shade + wi * ink[c] * paper_shade;
        o[x][c] = cv::saturate_cast<uchar>(v);
      }
    }
    std::swap(above, below);
  }
}

cv::Mat CheckerDesk(cv::RNG& rng) {
  cv::Mat world = WoodDesk(rng);
  const cv::Point2d centre(kWorldWidth / 2.0 + Uniform(rng, -40, 40),
                           kWorldHeight / 2.0 + Uniform(rng, -40, 40));
  DrawCheckerSheet(rng, world, centre);
  return world;
}

// Pictures shipped by opencv-doc: real checkerboard photos first, then varied scenes.
constexpr std::array<std::string_view, 24> kPhotoFiles = {
    "left01.jpg",  "left02.jpg", "left03.jpg",   "left04.jpg", "left05.jpg", "left06.jpg",
    "left07.jpg",  "left08.jpg", "left09.jpg",   "left11.jpg", "left12.jpg", "left13.jpg",
    "left14.jpg",  "fruits.jpg", "building.jpg", "home.jpg",   "baboon.jpg", "graf1.png",
    "leuvenA.jpg", "aero1.jpg",  "stuff.jpg",    "blox.jpg",   "orange.jpg", "starry_night.jpg"};

// Tiles the desk with photos, each scaled to cover its tile. Returns false when none load.
bool PhotoDesk(cv::RNG& rng, const std::string& dir, cv::Mat& world) {
  std::vector<cv::Mat> photos;
  for (std::string_view name : kPhotoFiles) {
    const std::string path = dir + "/" + std::string(name);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) continue;  // imread would log a warning
    const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
    if (img.empty() || img.cols < 64 || img.rows < 64) continue;
    photos.emplace_back();
    cv::cvtColor(img, photos.back(), cv::COLOR_BGR2BGRA);
  }
  if (photos.empty()) return false;
  // Seeded shuffle (Fisher-Yates on cv::RNG, so it does not depend on the standard library).
  for (int i = static_cast<int>(photos.size()) - 1; i > 0; --i) {
    std::swap(photos[i], photos[rng.uniform(0, i + 1)]);
  }
  constexpr int kCols = 4, kRows = 4;
  const cv::Size tile(kWorldWidth / kCols, kWorldHeight / kRows);
  world.create(kWorldHeight, kWorldWidth, CV_8UC4);
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      const cv::Mat& src = photos[(r * kCols + c) % photos.size()];
      const double scale = std::max(static_cast<double>(tile.width) / src.cols,
                                    static_cast<double>(tile.height) / src.rows);
      cv::Mat scaled;
      cv::resize(src, scaled, cv::Size(), scale, scale, cv::INTER_AREA);
      const cv::Rect crop((scaled.cols - tile.width) / 2, (scaled.rows - tile.height) / 2,
                          tile.width, tile.height);
      cv::Mat dst = world(cv::Rect(c * tile.width, r * tile.height, tile.width, tile.height));
      if (rng.uniform(0, 2) == 1) {
        cv::flip(scaled(crop), dst, 1);
      } else {
        scaled(crop).copyTo(dst);
      }
    }
  }
  return true;
}

// A tablecloth: one colour, a gentle gradient and faint weave noise far below the h = 13
// threshold, so a mean-frame detector sees no motion anywhere.
cv::Mat PlainDesk(cv::RNG& rng) {
  static const std::array<cv::Vec3f, 4> kCloth = {
      cv::Vec3f(168, 188, 204), cv::Vec3f(204, 186, 160), cv::Vec3f(178, 180, 178),
      cv::Vec3f(168, 194, 176)};
  const cv::Vec3f base = kCloth[rng.uniform(0, static_cast<int>(kCloth.size()))];
  const cv::Size size(kWorldWidth, kWorldHeight);
  const cv::Mat broad = SmoothNoise(rng, size, {500, 500});
  cv::Mat weave(size, CV_32F);
  rng.fill(weave, cv::RNG::NORMAL, 0.0, 1.3);
  cv::GaussianBlur(weave, weave, cv::Size(0, 0), 0.7);
  const double gx = Uniform(rng, -0.05, 0.05) / kWorldWidth;
  const double gy = Uniform(rng, -0.05, 0.05) / kWorldHeight;
  cv::Mat out(size, CV_8UC4, cv::Scalar::all(255));
  for (int y = 0; y < size.height; ++y) {
    const float* b = broad.ptr<float>(y);
    const float* w = weave.ptr<float>(y);
    cv::Vec4b* o = out.ptr<cv::Vec4b>(y);
    for (int x = 0; x < size.width; ++x) {
      const double shade = 1 + gx * (x - size.width / 2) + gy * (y - size.height / 2) + 0.02 * b[x];
      for (int c = 0; c < 3; ++c) o[x][c] = cv::saturate_cast<uchar>(base[c] * shade + w[x]);
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Tool: a plastic utensil in camera coordinates. Local frame: u along the tool from the handle
// end (outside the image) to the tip, v across it.

struct ToolShape {
  ToolKind kind = ToolKind::kSpoon;
  double length = 0;                      // u of the tip
  double handle_hw0 = 0, handle_hw1 = 0;  // half-widths at the handle end and at the neck
  double neck_start = 0, neck_len = 0, neck_hw = 0;
  double bowl_len = 0, bowl_hw = 0;  // spoons
  double head_len = 0, head_hw = 0;  // forks
  double tine_len = 0, tine_hw = 0;
  int tines = 0;

  double MaxHalfWidth() const { return std::max({handle_hw0, bowl_hw * 1.15, head_hw}); }

  double ShaftHalfWidth(double u) const {
    if (u <= neck_start) return Lerp(handle_hw0, handle_hw1, u / neck_start);
    const double s = (u - neck_start) / neck_len;
    double w = neck_hw + (handle_hw1 - neck_hw) * (1 - Smoothstep(s / 0.6));
    if (kind == ToolKind::kFork && s > 1) {
      w = std::max(w, neck_hw + (head_hw - neck_hw) * Smoothstep((s - 1) * neck_len / head_len));
    }
    return w;
  }

  // Inside test with the surface normal (across, along, toward the camera) for shading.
  bool Sample(double u, double v, cv::Vec3d* normal) const {
    if (u < 0 || u > length) return false;
    if (kind == ToolKind::kFork) {
      const double tines_start = length - tine_len;
      if (u >= tines_start) {
        for (int i = 0; i < tines; ++i) {
          const double vc = -head_hw + tine_hw + i * 2 * (head_hw - tine_hw) / (tines - 1);
          const double dv = v - vc;
          if (std::abs(dv) > tine_hw) continue;
          const double du = u - (length - tine_hw);  // rounded tine ends
          if (du > 0 && du * du + dv * dv > tine_hw * tine_hw) continue;
          const double n = dv / tine_hw;
          *normal = cv::Vec3d(n, 0, std::sqrt(std::max(0.0, 1 - n * n)));
          return true;
        }
        if (u > tines_start + 0.5) return false;
      }
    } else {
      const double centre = length - bowl_len / 2;
      const double a = (u - centre) / (bowl_len / 2);
      if (std::abs(a) <= 1) {
        const double hw = bowl_hw * (1 + 0.15 * a);  // egg-shaped, wider toward the tip
        const double b = v / hw;
        if (a * a + b * b <= 1) {
          *normal = cv::normalize(
              cv::Vec3d(0.75 * b, 0.75 * a, std::sqrt(std::max(0.0, 1 - a * a - b * b)) + 0.25));
          return true;
        }
      }
      if (u > centre - 0.3 * bowl_len / 2) return false;
    }
    const double w = ShaftHalfWidth(u);
    if (std::abs(v) > w) return false;
    const double n = v / w;
    *normal = cv::Vec3d(n, 0, std::sqrt(std::max(0.0, 1 - n * n)));
    return true;
  }
};

ToolShape MakeToolShape(cv::RNG& rng, ToolKind kind, Distance distance, double tip_u,
                        double scale) {
  const bool near = distance == Distance::kNear;
  // A plastic spoon 7 cm from a finger camera is 30-60 px wide at 640x480 (the handle nearer the
  // lens is wider still); at 10.5 cm about two thirds of that.
  const double wf = (near ? 1.9 : 1.25) * scale;  // widths
  const double lf = (near ? 1.5 : 1.05) * scale;  // lengths of the head parts
  ToolShape s;
  s.kind = kind;
  s.length = tip_u;
  s.handle_hw0 = Uniform(rng, 10, 11) * wf;
  s.handle_hw1 = Uniform(rng, 7, 8) * wf;
  s.neck_len = Uniform(rng, 30, 38) * lf;
  switch (kind) {
    case ToolKind::kSpoon:
    case ToolKind::kThinSpoon: {
      const bool thin = kind == ToolKind::kThinSpoon;
      // A plain spoon's neck (19 px near, 12 px far) survives the paper's k = 11 opening near;
      // a thin one (5-10 px) does not.
      s.neck_hw = (thin ? 2.5 : 5.0) * wf;
      s.bowl_len = Uniform(rng, 48, 56) * lf * (thin ? 0.9 : 1.0);
      s.bowl_hw = Uniform(rng, 15, 17) * wf * (thin ? 0.85 : 1.0);
      s.neck_start = s.length - s.bowl_len - s.neck_len;
      break;
    }
    case ToolKind::kFork:
      s.tines = rng.uniform(0, 2) == 0 ? 3 : 4;
      s.neck_hw = 4.0 * wf;
      s.head_len = 20 * lf;
      s.head_hw = (s.tines == 4 ? 12.0 : 10.0) * wf;
      // Tines 3-4 px wide near, no thinner than 2.5 px far.
      s.tine_hw = std::max(1.25 * scale, 1.75 * wf);
      s.tine_len = Uniform(rng, 26, 30) * lf;
      s.neck_start = s.length - s.tine_len - s.head_len - s.neck_len;
      break;
  }
  return s;
}

// Premultiplied colour and coverage (CV_32FC4: B, G, R, alpha) in sprite pixels, where sprite
// pixel (i, j) is local (u, v) = (i + 0.5 - pad, j + 0.5 - half_v).
struct Sprite {
  cv::Mat bgra;
  double pad = 0;
  double half_v = 0;
};

cv::Vec3d Shade(const cv::Vec3d& base, const cv::Vec3d& n, double ambient, double shininess,
                double specular) {
  static const cv::Vec3d kLight = cv::normalize(cv::Vec3d(-0.35, -0.2, 0.9));
  static const cv::Vec3d kHalf = cv::normalize(kLight + cv::Vec3d(0, 0, 1));
  const double diffuse = std::max(0.0, n.dot(kLight));
  const double spec = specular * std::pow(std::max(0.0, n.dot(kHalf)), shininess);
  cv::Vec3d c = base * (ambient + (1.05 - ambient) * diffuse) + cv::Vec3d::all(255 * spec);
  for (int i = 0; i < 3; ++i) c[i] = std::min(255.0, c[i]);
  return c;
}

Sprite RenderToolSprite(const ToolShape& shape, const cv::Vec3d& colour) {
  Sprite sprite;
  sprite.pad = 2;
  sprite.half_v = std::ceil(shape.MaxHalfWidth() + 2);
  const int w = static_cast<int>(std::ceil(shape.length + 2 * sprite.pad));
  const int h = static_cast<int>(2 * sprite.half_v);
  sprite.bgra = cv::Mat(h, w, CV_32FC4, cv::Scalar::all(0));
  constexpr int kSs = 4;
  for (int j = 0; j < h; ++j) {
    cv::Vec4f* row = sprite.bgra.ptr<cv::Vec4f>(j);
    for (int i = 0; i < w; ++i) {
      cv::Vec3d sum(0, 0, 0);
      int hits = 0;
      for (int sj = 0; sj < kSs; ++sj) {
        for (int si = 0; si < kSs; ++si) {
          const double u = i + (si + 0.5) / kSs - sprite.pad;
          const double v = j + (sj + 0.5) / kSs - sprite.half_v;
          cv::Vec3d n;
          if (!shape.Sample(u, v, &n)) continue;
          sum += Shade(colour, n, 0.45, 28, 0.35);
          ++hits;
        }
      }
      const double total = kSs * kSs;
      row[i] = cv::Vec4f(static_cast<float>(sum[0] / total), static_cast<float>(sum[1] / total),
                         static_cast<float>(sum[2] / total), static_cast<float>(hits / total));
    }
  }
  return sprite;
}

// Over-composites a premultiplied BGRA patch onto an 8-bit BGR image region.
void CompositeOver(const cv::Mat& bgra, cv::Mat& bgr_roi) {
  for (int y = 0; y < bgra.rows; ++y) {
    const cv::Vec4f* s = bgra.ptr<cv::Vec4f>(y);
    cv::Vec3b* d = bgr_roi.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgra.cols; ++x) {
      const float a = s[x][3];
      if (a <= 0) continue;
      for (int c = 0; c < 3; ++c) d[x][c] = cv::saturate_cast<uchar>(d[x][c] * (1 - a) + s[x][c]);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Target: a red cherry-like sphere resting on the desk.

struct TargetDraw {
  cv::Point2d centre;
  double radius = 0;  // image px
};

// Projects the sphere; radius 0 when it is behind the camera.
TargetDraw ProjectTarget(const Camera& camera, const Pose& pose, const cv::Vec3d& centre,
                         double world_radius) {
  double depth = 0;
  const cv::Point2d p = camera.Project(pose, centre, &depth);
  if (depth <= world_radius) return {};
  return {p, camera.focal() * world_radius / depth};
}

// Soft contact shadow on the desk, slightly away from the light, then the shaded sphere, on a
// BGRA desk render made at `scale` times the camera's resolution.
void DrawTarget(const Camera& camera, const Pose& pose, const cv::Vec3d& centre,
                double world_radius, double scale, cv::Mat& img) {
  // Pixel centres are at integers at both resolutions.
  auto to_img = [scale](cv::Point2d p) {
    return (p + cv::Point2d(0.5, 0.5)) * scale - cv::Point2d(0.5, 0.5);
  };
  TargetDraw t = ProjectTarget(camera, pose, centre, world_radius);
  t.centre = to_img(t.centre);
  t.radius *= scale;
  // Far outside the frame (where pixel coordinates could overflow an int) there is no
  // sphere and no shadow to draw.
  const cv::Rect frame(0, 0, img.cols, img.rows);
  const double reach = 3 * t.radius;
  if (t.radius <= 0.5 || t.centre.x < -reach || t.centre.y < -reach ||
      t.centre.x > img.cols + reach || t.centre.y > img.rows + reach) {
    return;
  }

  std::array<cv::Point2d, 16> ring;
  for (size_t i = 0; i < ring.size(); ++i) {
    const double a = 2 * kPi * static_cast<double>(i) / ring.size();
    const cv::Vec3d g(centre[0] + world_radius * (0.25 + 0.95 * std::cos(a)),
                      centre[1] + world_radius * (0.2 + 0.95 * std::sin(a)), 0);
    double depth = 0;
    ring[i] = to_img(camera.Project(pose, g, &depth));
    if (depth <= 0) return;
  }
  cv::Rect2d box(ring[0], ring[0]);
  for (const cv::Point2d& p : ring) box |= cv::Rect2d(p, cv::Size2d(1, 1));
  const double blur = std::max(1.0, 0.3 * t.radius);
  const cv::Rect shadow_roi =
      cv::Rect(static_cast<int>(box.x - 3 * blur), static_cast<int>(box.y - 3 * blur),
               static_cast<int>(box.width + 6 * blur), static_cast<int>(box.height + 6 * blur)) &
      frame;
  if (shadow_roi.area() > 0) {
    cv::Mat mask(shadow_roi.size(), CV_32F, cv::Scalar(0));
    std::array<cv::Point, 16> pts;
    for (size_t i = 0; i < ring.size(); ++i) {
      pts[i] = cv::Point(static_cast<int>(std::lround((ring[i].x - shadow_roi.x) * 16)),
                         static_cast<int>(std::lround((ring[i].y - shadow_roi.y) * 16)));
    }
    cv::fillConvexPoly(mask, pts.data(), static_cast<int>(pts.size()), cv::Scalar(1), cv::LINE_AA,
                       4);
    cv::GaussianBlur(mask, mask, cv::Size(0, 0), blur);
    cv::Mat roi = img(shadow_roi);
    for (int y = 0; y < roi.rows; ++y) {
      const float* m = mask.ptr<float>(y);
      cv::Vec4b* d = roi.ptr<cv::Vec4b>(y);
      for (int x = 0; x < roi.cols; ++x) {
        const float k = 1 - 0.45f * m[x];
        for (int c = 0; c < 3; ++c) d[x][c] = cv::saturate_cast<uchar>(d[x][c] * k);
      }
    }
  }

  // Brightest diffuse colour ~ BGR (42, 35, 225); the rim falls to dark red.
  static const cv::Vec3d kRed(38, 32, 205);
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::floor(t.centre.x - t.radius - 2)),
               static_cast<int>(std::floor(t.centre.y - t.radius - 2)),
               static_cast<int>(2 * t.radius + 5), static_cast<int>(2 * t.radius + 5)) &
      frame;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    cv::Vec4b* d = img.ptr<cv::Vec4b>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double dx = (x - t.centre.x) / t.radius;
      const double dy = (y - t.centre.y) / t.radius;
      const double dist = std::hypot(dx, dy);
      const double cover = Clamp01((1 - dist) * t.radius + 0.5);  // analytic edge coverage
      if (cover <= 0) continue;
      const double nz = std::sqrt(std::max(0.0, 1 - dist * dist));
      const cv::Vec3d c = Shade(kRed, cv::Vec3d(dx, dy, nz), 0.25, 40, 0.45);
      for (int ch = 0; ch < 3; ++ch) {
        d[x][ch] = cv::saturate_cast<uchar>(Lerp(d[x][ch], c[ch], cover));
      }
    }
  }
}

// Pixels whose centre lies inside the projected sphere; returns their bounding region.
cv::Rect TargetDisc(const TargetDraw& t, cv::Mat& mask) {
  mask.setTo(0);
  if (t.radius <= 0.5 || t.centre.x < -t.radius || t.centre.y < -t.radius ||
      t.centre.x > mask.cols + t.radius || t.centre.y > mask.rows + t.radius) {
    return {};
  }
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::floor(t.centre.x - t.radius - 1)),
               static_cast<int>(std::floor(t.centre.y - t.radius - 1)),
               static_cast<int>(2 * t.radius + 3), static_cast<int>(2 * t.radius + 3)) &
      cv::Rect(0, 0, mask.cols, mask.rows);
  const double r2 = t.radius * t.radius;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    uchar* m = mask.ptr<uchar>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double dx = x - t.centre.x, dy = y - t.centre.y;
      if (dx * dx + dy * dy <= r2) m[x] = 255;
    }
  }
  return roi;
}

// ---------------------------------------------------------------------------------------------
// The script: camera pose, target position and labels over time.

bool IsContact(ClipType type) {
  return type == ClipType::kContactMiss || type == ClipType::kContactBump ||
         type == ClipType::kContactRollLeft || type == ClipType::kContactRollRight ||
         type == ClipType::kDemo;
}

enum class Event { kMiss, kBump, kRollLeft, kRollRight };

std::string_view EventName(Event e) {
  switch (e) {
    case Event::kMiss:
      return "miss";
    case Event::kBump:
      return "bump";
    case Event::kRollLeft:
      return "roll_left";
    case Event::kRollRight:
      return "roll_right";
  }
  return "none";
}

class Script {
 public:
  struct Setup {
    const ClipSpec* spec = nullptr;
    Camera camera{640, 480};
    cv::Point2d tip;       // nominal tool tip (no wobble)
    cv::Point2d tool_dir;  // unit, from the hand corner toward the tip
    double scale = 1;      // frame width / 640
  };

  Script(const Setup& setup, cv::RNG& camera_rng, cv::RNG& rng, cv::Point2d look_at)
      : type_(setup.spec->type), camera_(setup.camera), fps_(setup.spec->fps) {
    const ClipSpec& spec = *setup.spec;
    const cv::Point2d centre((spec.width - 1) * 0.5, (spec.height - 1) * 0.5);
    waving_ = WavingPath(camera_rng, camera_, look_at, centre);
    duration_ = spec.frames / fps_;
    has_target_ = spec.target || IsContact(type_);
    // A cherry a little smaller than a checker square: ~16 px radius at mid-frame, growing to
    // ~25 px as the camera descends onto it.
    target_radius_ = Uniform(rng, 18, 22);
    if (IsContact(type_)) {
      SetUpContact(setup, rng);
    } else if (has_target_) {
      // Somewhere in the upper part of the first frame, away from the tool.
      const cv::Point2d p(Uniform(rng, 0.25, 0.75) * spec.width,
                          Uniform(rng, 0.2, 0.5) * spec.height);
      target_base_ = camera_.BackProject(PoseAt(0), p, -target_radius_);
    }
  }

  bool has_target() const { return has_target_; }
  double target_radius() const { return target_radius_; }

  Pose PoseAt(double t) const {
    switch (type_) {
      case ClipType::kStatic:
        return waving_.At(0);
      case ClipType::kSlowing:
        return waving_.At(SlowedTime(t));
      case ClipType::kChecker:
      case ClipType::kPhoto:
      case ClipType::kPlain:
        return waving_.At(t);
      default:
        break;
    }
    if (t < t_a_) return waving_.At(t);
    if (t < t_c_) return ApproachPose(t);
    if (event_ == Event::kMiss) return t < t_e_ ? MissPose(t) : Coast(t, t_e_, true);
    Pose p = Coast(t, t_c_, false);
    // A bump startles: the hand stops and lifts a little, which helps the target shrink.
    if (event_ == Event::kBump) p.height *= 1 + kBumpLift * Smoothstep((t - t_c_) / (t_e_ - t_c_));
    return p;
  }

  cv::Vec3d TargetAt(double t) const {
    if (!IsContact(type_) || event_ == Event::kMiss || t <= t_c_) return target_base_;
    const double se = Clamp01((t - t_c_) / (t_e_ - t_c_));
    const double d = roll_len_ * (1 - (1 - se) * (1 - se));  // a push, then rolling friction
    return target_base_ + cv::Vec3d(roll_dir_.x * d, roll_dir_.y * d, 0);
  }

  std::string_view Phase(int frame) const {
    if (!IsContact(type_)) return "none";
    if (frame < f_c_) return "approach";
    return frame < f_e_ ? "contact" : "after";
  }
  std::string_view EventAt(int frame) const {
    if (!IsContact(type_) || frame < f_c_ || frame >= f_e_) return "none";
    return EventName(event_);
  }

 private:
  // The hand waves for the first 40 %, then slows smoothly to rest at 70 % of the clip.
  double SlowedTime(double t) const {
    const double t1 = 0.4 * duration_, t2 = 0.7 * duration_;
    if (t <= t1) return t;
    const double u = Clamp01((t - t1) / (t2 - t1));
    return t1 + (t2 - t1) / 2 * (u + std::sin(kPi * u) / kPi);
  }

  // Approach progress: fast at first, slowing near the target but not stopping (the wearer
  // keeps moving in the last cued direction), continued linearly past 1.
  double Ease(double s) const {
    if (s >= 1) return 1 + kResidual * (s - 1);
    return (1 - kResidual) * (1 - (1 - s) * (1 - s)) + kResidual * s;
  }

  // The hand steadies (waving angles damped), descends, and the target's image position glides
  // from where waving left it to just beyond the tool tip, hunting from side to side less and
  // less as it closes in.
  Pose ApproachPose(double t) const {
    const Pose w = waving_.At(t);
    const double b = Smoothstep((t - t_a_) / blend_);
    const double s = (t - t_a_) / (t_c_ - t_a_);
    Pose p = Steadied(w, b * (0.4 + 0.4 * std::min(s, 1.0)));
    p.height = Lerp(w.height, height_a_ * (1 - kDescent * Ease(s)), b);
    double depth = 0;
    const cv::Point2d seen = camera_.Project(w, target_base_, &depth);
    const cv::Point2d along = (goal_ - p_a_) / Norm(goal_ - p_a_);
    const cv::Point2d across(-along.y, along.x);
    const double hunt = hunt_amp_ * std::max(0.0, 1 - s) * std::sin(2 * kPi * kHuntHz * (t - t_a_));
    const cv::Point2d glide = goal_ + (p_a_ - goal_) * (1 - Ease(s)) + across * hunt;
    return camera_.Aim(p, target_base_, Lerp(seen, glide, b));
  }

  // Waving angles kept at (1 - damping) of their swing around the base pose.
  Pose Steadied(const Pose& w, double damping) const {
    const Pose& base = waving_.base();
    const double keep = 1 - damping;
    Pose p = w;
    p.heading = base.heading + (w.heading - base.heading) * keep;
    p.pitch = base.pitch + (w.pitch - base.pitch) * keep;
    p.roll = base.roll + (w.roll - base.roll) * keep;
    return p;
  }

  // Miss: the hand keeps going and speeds up; the target slides past the tip, beside the tool,
  // and out of the frame behind it.
  Pose MissPose(double t) const {
    const double s = (t - t_a_) / (t_c_ - t_a_);
    const double se = (t - t_c_) / (t_e_ - t_c_);
    Pose p = Steadied(waving_.At(t), 0.8);
    p.height = height_a_ * (1 - kDescent * Ease(s));
    const cv::Point2d end_velocity = (goal_ - p_a_) * (kResidual / (t_c_ - t_a_));
    const cv::Point2d at = goal_ + end_velocity * (t - t_c_) + miss_dir_ * (miss_len_ * se * se);
    return camera_.Aim(p, target_base_, at);
  }

  // After contact (or the miss) the hand stops: velocity decays exponentially, and only the
  // steadied angular sway goes on.
  Pose Coast(double t, double t0, bool from_miss) const {
    constexpr double kDt = 1e-3;
    const Pose p0 = from_miss ? MissPose(t0) : ApproachPose(t0);
    const Pose p1 = from_miss ? MissPose(t0 - kDt) : ApproachPose(t0 - kDt);
    const double tau = from_miss ? 0.15 : 0.1;
    const double k = tau * (1 - std::exp(-(t - t0) / tau)) / kDt;
    Pose p = Combine(p0, p1, [k](double a, double b) { return a + (a - b) * k; });
    const Pose sway = Combine(Steadied(waving_.At(t), 0.8), Steadied(waving_.At(t0), 0.8),
                              [](double a, double b) { return a - b; });
    p.heading += sway.heading;
    p.pitch += sway.pitch;
    p.roll += sway.roll;
    return p;
  }

  void SetUpContact(const Setup& setup, cv::RNG& rng) {
    const ClipSpec& spec = *setup.spec;
    event_ = type_ == ClipType::kContactMiss        ? Event::kMiss
             : type_ == ClipType::kContactBump      ? Event::kBump
             : type_ == ClipType::kContactRollRight ? Event::kRollRight
                                                    : Event::kRollLeft;  // and the demo
    int contact_n = std::max(1, static_cast<int>(std::lround(kContactSeconds * fps_)));
    int after_n = static_cast<int>(std::lround(kAfterSeconds * fps_));
    int approach_n = static_cast<int>(std::lround(kApproachSeconds * fps_));
    const int needed = contact_n + after_n + approach_n;
    if (spec.frames < needed) {  // short clips keep the proportions, without waving
      const double shrink = static_cast<double>(spec.frames) / needed;
      approach_n = std::max(2, static_cast<int>(std::lround(approach_n * shrink)));
      contact_n = std::max(1, static_cast<int>(std::lround(contact_n * shrink)));
      after_n = spec.frames - approach_n - contact_n;
    }
    f_a_ = spec.frames - approach_n - contact_n - after_n;
    f_c_ = f_a_ + approach_n;
    f_e_ = f_c_ + contact_n;
    t_a_ = f_a_ / fps_;
    t_c_ = f_c_ / fps_;
    t_e_ = f_e_ / fps_;
    blend_ = std::min(0.4, 0.3 * (t_c_ - t_a_));

    // Where waving leaves the target when the approach starts: 230-300 px from the tip, on the
    // far side of it, inside the frame.
    const double k = setup.scale;
    const cv::Point2d dir = setup.tool_dir;
    goal_ = setup.tip + dir * (0.8 * 30 * k);
    p_a_ = goal_ + dir * (150 * k);
    const double margin = 60 * k;
    for (int attempt = 0; attempt < 64; ++attempt) {
      const double a = std::atan2(dir.y, dir.x) + Uniform(rng, -75, 75) * kDeg;
      const cv::Point2d p =
          goal_ + cv::Point2d(std::cos(a), std::sin(a)) * (Uniform(rng, 230, 300) * k);
      if (p.x > margin && p.y > margin && p.x < spec.width - margin && p.y < spec.height - margin) {
        p_a_ = p;
        break;
      }
    }
    hunt_amp_ = Uniform(rng, 20, 35) * k;
    const Pose at_a = waving_.At(t_a_);
    height_a_ = at_a.height;
    target_base_ = camera_.BackProject(at_a, p_a_, -target_radius_);

    // The tip touches the near side of the target: aim its centre 0.8 radii beyond the tip.
    for (int i = 0; i < 3; ++i) {
      const TargetDraw td =
          ProjectTarget(camera_, ApproachPose(t_c_), target_base_, target_radius_);
      goal_ = setup.tip + dir * (0.8 * td.radius);
    }
    const TargetDraw at_contact =
        ProjectTarget(camera_, ApproachPose(t_c_), target_base_, target_radius_);

    // Miss: out past the tool on a seeded side, far enough to leave the frame.
    const double side = rng.uniform(0, 2) == 0 ? -1 : 1;
    const double turn = side * 35 * kDeg;
    miss_dir_ = cv::Point2d(-dir.x * std::cos(turn) + dir.y * std::sin(turn),
                            -dir.x * std::sin(turn) - dir.y * std::cos(turn));
    miss_len_ = DistanceToLeave(goal_, miss_dir_, spec.width, spec.height) + 3 * at_contact.radius;

    // Bump and roll: the desk direction that shows as the tool direction (bump) or as image
    // left / right (rolls) at the contact point.
    cv::Point2d image_dir = dir;
    if (event_ == Event::kRollLeft) image_dir = {-1, 0};
    if (event_ == Event::kRollRight) image_dir = {1, 0};
    const Pose at_c = ApproachPose(t_c_);
    const cv::Vec3d w0 = camera_.BackProject(at_c, goal_, -target_radius_);
    const cv::Vec3d w1 = camera_.BackProject(at_c, goal_ + image_dir * 10.0, -target_radius_);
    const cv::Point2d d(w1[0] - w0[0], w1[1] - w0[1]);
    roll_dir_ = d / Norm(d);
    roll_len_ = (event_ == Event::kBump ? 7.0 : 3.5) * target_radius_;
  }

  // Image distance along dir from p to the frame border.
  static double DistanceToLeave(cv::Point2d p, cv::Point2d dir, int w, int h) {
    double best = 1e9;
    if (dir.x > 1e-9) best = std::min(best, (w - 1 - p.x) / dir.x);
    if (dir.x < -1e-9) best = std::min(best, -p.x / dir.x);
    if (dir.y > 1e-9) best = std::min(best, (h - 1 - p.y) / dir.y);
    if (dir.y < -1e-9) best = std::min(best, -p.y / dir.y);
    return best;
  }

  static constexpr double kResidual = 0.3;  // approach speed at contact / mean approach speed
  static constexpr double kDescent = 0.3;   // the camera ends 30 % lower (the target grows)
  static constexpr double kHuntHz = 0.7;    // side-to-side corrections while approaching
  static constexpr double kBumpLift = 0.08;

  ClipType type_;
  Camera camera_;
  double fps_;
  WavingPath waving_;
  double duration_ = 0;
  bool has_target_ = false;
  double target_radius_ = 0;
  cv::Vec3d target_base_{0, 0, 0};
  Event event_ = Event::kRollLeft;
  int f_a_ = 0, f_c_ = 0, f_e_ = 0;
  double t_a_ = 0, t_c_ = 0, t_e_ = 0, blend_ = 0.4;
  double height_a_ = 0;
  double hunt_amp_ = 0;
  cv::Point2d goal_, p_a_;
  cv::Point2d miss_dir_;
  double miss_len_ = 0;
  cv::Point2d roll_dir_;
  double roll_len_ = 0;
};

constexpr std::array<std::pair<ClipType, std::string_view>, 10> kClipTypeNames = {{
    {ClipType::kChecker, "checker"},
    {ClipType::kPhoto, "photo"},
    {ClipType::kPlain, "plain"},
    {ClipType::kSlowing, "slowing"},
    {ClipType::kStatic, "static"},
    {ClipType::kContactMiss, "contact_miss"},
    {ClipType::kContactBump, "contact_bump"},
    {ClipType::kContactRollLeft, "contact_roll_left"},
    {ClipType::kContactRollRight, "contact_roll_right"},
    {ClipType::kDemo, "demo"},
}};
constexpr std::array<std::pair<ToolKind, std::string_view>, 3> kToolNames = {
    {{ToolKind::kSpoon, "spoon"}, {ToolKind::kThinSpoon, "thin_spoon"}, {ToolKind::kFork, "fork"}}};
constexpr std::array<std::pair<Distance, std::string_view>, 2> kDistanceNames = {
    {{Distance::kNear, "near"}, {Distance::kFar, "far"}}};
constexpr std::array<std::pair<Light, std::string_view>, 3> kLightNames = {
    {{Light::kNormal, "normal"}, {Light::kDim, "dim"}, {Light::kBright, "bright"}}};
constexpr std::array<std::pair<Hand, std::string_view>, 2> kHandNames = {
    {{Hand::kRight, "right"}, {Hand::kLeft, "left"}}};

template <class E, size_t N>
std::string_view NameOf(const std::array<std::pair<E, std::string_view>, N>& table, E value) {
  for (const auto& [e, name] : table) {
    if (e == value) return name;
  }
  return "?";
}

template <class E, size_t N>
std::optional<E> ValueOf(const std::array<std::pair<E, std::string_view>, N>& table,
                         std::string_view text) {
  for (const auto& [e, name] : table) {
    if (name == text) return e;
  }
  return std::nullopt;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct ClipGenerator::Impl {
  explicit Impl(const ClipSpec& s) : spec(s), camera(s.width, s.height) {
    valid = !ValidateSpec(spec).has_value();
    if (!valid) return;
    const cv::Size size(spec.width, spec.height);
    scale = spec.width / kRefWidth;

    cv::RNG world_rng = MakeRng(spec.seed, Stream::kWorld);
    switch (spec.type) {
      case ClipType::kPlain:
        world = PlainDesk(world_rng);
        break;
      case ClipType::kPhoto:
        photo_fallback = !PhotoDesk(world_rng, spec.photo_dir, world);
        if (photo_fallback) world = CheckerDesk(world_rng);
        break;
      default:
        world = CheckerDesk(world_rng);
        break;
    }

    cv::resize(world, world_half, cv::Size(world.cols / 2, world.rows / 2), 0, 0, cv::INTER_AREA);
    SetUpTool();
    SetUpFinger();

    cv::RNG camera_rng = MakeRng(spec.seed, Stream::kCamera);
    const cv::Point2d look_at(kWorldWidth / 2.0 + Uniform(camera_rng, -60, 60),
                              kWorldHeight / 2.0 + Uniform(camera_rng, -40, 40));
    Script::Setup setup;
    setup.spec = &spec;
    setup.camera = camera;
    setup.tip = tool_corner + tool_dir * tool_tip_distance;
    setup.tool_dir = tool_dir;
    setup.scale = scale;
    cv::RNG target_rng = MakeRng(spec.seed, Stream::kTarget);
    script.emplace(setup, camera_rng, target_rng, look_at);

    // Vignetting: a cheap lens loses ~22 % toward the corners.
    vignette.create(size, CV_32F);
    const double half_diag2 = (size.width * size.width + size.height * size.height) / 4.0;
    for (int y = 0; y < size.height; ++y) {
      float* v = vignette.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        const double dx = x - (size.width - 1) * 0.5, dy = y - (size.height - 1) * 0.5;
        const double r2 = (dx * dx + dy * dy) / half_diag2;
        v[x] = static_cast<float>(1 - 0.18 * r2 - 0.04 * r2 * r2);
      }
    }

    cv::RNG exposure_rng = MakeRng(spec.seed, Stream::kExposure);
    light_gain = spec.light == Light::kDim ? 0.55 : spec.light == Light::kBright ? 1.3 : 1.0;
    noise_sigma = spec.light == Light::kDim ? 3.5 : spec.light == Light::kBright ? 2.5 : 3.0;
    lens_sigma = Uniform(exposure_rng, 0.8, 1.2);
    // Auto-exposure hunting: 0.93..1.07 over seconds (two terms; the third is unused).
    exposure[0] = {0.045, 1 / Uniform(exposure_rng, 6, 9), Uniform(exposure_rng, 0, 2 * kPi)};
    exposure[1] = {0.02, 1 / Uniform(exposure_rng, 2.5, 4), Uniform(exposure_rng, 0, 2 * kPi)};

    // Sensor noise: a bank of seeded Gaussian samples, two frames long, read from a random
    // offset each frame: fresh noise every frame at no per-frame cost.
    cv::RNG noise_seed = MakeRng(spec.seed, Stream::kNoise);
    noise_bank.create(1, 2 * size.area() * 3, CV_8S);
    noise_seed.fill(noise_bank, cv::RNG::NORMAL, 0.0, noise_sigma);  // rounded, saturated
    noise_rng = MakeRng(spec.seed, Stream::kNoiseOffsets);

    tool_mask = cv::Mat::zeros(size, CV_8U);
    attached_mask = cv::Mat::zeros(size, CV_8U);
    target_mask = cv::Mat::zeros(size, CV_8U);
    disc = cv::Mat::zeros(size, CV_8U);
  }

  void SetUpTool() {
    cv::RNG rng = MakeRng(spec.seed, Stream::kTool);
    const bool right = spec.hand == Hand::kRight;
    tool_corner = cv::Point2d(right ? spec.width - 1 : 0, spec.height - 1);
    const cv::Point2d centre((spec.width - 1) * 0.5, (spec.height - 1) * 0.5);
    const cv::Point2d to_centre = centre - tool_corner;
    const double turn = Uniform(rng, -7, 7) * kDeg;
    const cv::Point2d d = to_centre / Norm(to_centre);
    tool_dir = cv::Point2d(d.x * std::cos(turn) - d.y * std::sin(turn),
                           d.x * std::sin(turn) + d.y * std::cos(turn));
    tool_perp = cv::Point2d(-tool_dir.y, tool_dir.x);
    const bool near = spec.distance == Distance::kNear;
    tool_tip_distance =
        (near ? Uniform(rng, 0.45, 0.55) : Uniform(rng, 0.36, 0.42)) * Norm(to_centre);
    // The handle runs 40 px past the corner, off the frame, and crosses the border near it.
    const double outside = 40 * scale;
    const double lateral = Uniform(rng, -10, 10) * scale;
    tool_origin = tool_corner - tool_dir * outside + tool_perp * lateral;
    const ToolShape shape =
        MakeToolShape(rng, spec.tool, spec.distance, tool_tip_distance + outside, scale);
    // Plastic: white, grey, pale blue, green or black (never red: that is the target's colour).
    static const std::array<cv::Vec3d, 5> kPlastic = {
        cv::Vec3d(232, 234, 230), cv::Vec3d(196, 198, 194), cv::Vec3d(210, 165, 100),
        cv::Vec3d(120, 185, 110), cv::Vec3d(56, 54, 52)};
    const cv::Vec3d colour = kPlastic[rng.uniform(0, static_cast<int>(kPlastic.size()))];
    sprite = RenderToolSprite(shape, colour);
    // Grip wobble: the tool shifts ~0.5 px and turns ~0.2 degrees in the hand.
    wobble_x = MakeWaves(rng, 0.4 * scale, {1.0, 0.5, 0.3}, 0.2, 0.45);
    wobble_y = MakeWaves(rng, 0.4 * scale, {1.0, 0.5, 0.3}, 0.2, 0.45);
    wobble_angle = MakeWaves(rng, 0.15 * kDeg, {1.0, 0.5, 0.3}, 0.15, 0.35);
  }

  // The thumb tip pressing the handle, at the very corner of the view; it moves with the
  // camera like the tool does.
  void SetUpFinger() {
    const cv::Point2d centre = tool_corner + tool_dir * (6 * scale) + tool_perp * (32 * scale);
    const double along = 50 * scale, across = 25 * scale;
    const double reach = along + 2;
    finger_roi = cv::Rect(static_cast<int>(centre.x - reach), static_cast<int>(centre.y - reach),
                          static_cast<int>(2 * reach), static_cast<int>(2 * reach)) &
                 cv::Rect(0, 0, spec.width, spec.height);
    finger = cv::Mat(finger_roi.size(), CV_32FC4, cv::Scalar::all(0));
    static const cv::Vec3d kSkin(132, 156, 198);
    constexpr int kSs = 4;
    for (int y = 0; y < finger.rows; ++y) {
      cv::Vec4f* row = finger.ptr<cv::Vec4f>(y);
      for (int x = 0; x < finger.cols; ++x) {
        cv::Vec3d sum(0, 0, 0);
        int hits = 0;
        for (int sy = 0; sy < kSs; ++sy) {
          for (int sx = 0; sx < kSs; ++sx) {
            const cv::Point2d p(finger_roi.x + x + (sx + 0.5) / kSs - 0.5,
                                finger_roi.y + y + (sy + 0.5) / kSs - 0.5);
            const cv::Point2d q = p - centre;
            const double a = q.dot(tool_dir) / along, b = q.dot(tool_perp) / across;
            const double r2 = a * a + b * b;
            if (r2 > 1) continue;
            sum += Shade(kSkin, cv::normalize(cv::Vec3d(b, a, std::sqrt(1 - r2) + 0.3)), 0.5, 12,
                         0.12);
            ++hits;
          }
        }
        const double total = kSs * kSs;
        row[x] = cv::Vec4f(static_cast<float>(sum[0] / total), static_cast<float>(sum[1] / total),
                           static_cast<float>(sum[2] / total), static_cast<float>(hits / total));
      }
    }
  }

  // Image-to-desk coordinates (CV_32FC2): exact on a kMapStep grid, bilinear in between. That
  // stays within 0.1 px of the projection and costs far less than warpPerspective's per-pixel
  // divide, which dominated the render.
  void BuildMap(const cv::Matx33d& image_to_desk, int w, int h, cv::Mat& map) {
    const int cols = (w + kMapStep - 1) / kMapStep + 1, rows = (h + kMapStep - 1) / kMapStep + 1;
    map_grid.resize(static_cast<size_t>(cols) * rows);
    for (int j = 0; j < rows; ++j) {
      for (int i = 0; i < cols; ++i) {
        const cv::Point2d p = Apply(image_to_desk, cv::Point2d(i * kMapStep, j * kMapStep));
        map_grid[j * cols + i] = cv::Vec2f(static_cast<float>(p.x), static_cast<float>(p.y));
      }
    }
    map.create(h, w, CV_32FC2);
    map_row.resize(cols);
    for (int y = 0; y < h; ++y) {
      const int j = y / kMapStep;
      const float fy = static_cast<float>(y - j * kMapStep) / kMapStep;
      const cv::Vec2f* top = &map_grid[j * cols];
      const cv::Vec2f* bottom = &map_grid[(j + 1) * cols];
      for (int i = 0; i < cols; ++i) map_row[i] = top[i] + (bottom[i] - top[i]) * fy;
      cv::Vec2f* m = map.ptr<cv::Vec2f>(y);
      for (int i = 0; i * kMapStep < w; ++i) {
        const cv::Vec2f start = map_row[i];
        const cv::Vec2f step = (map_row[i + 1] - start) * (1.0f / kMapStep);
        const int x0 = i * kMapStep, x1 = std::min(w, x0 + kMapStep);
        for (int x = x0; x < x1; ++x) m[x] = start + step * static_cast<float>(x - x0);
      }
    }
  }

  // Desk rendered through one pose (BGRA), with the target drawn on it; at half resolution
  // from the half-resolution desk when `half`.
  void RenderDesk(const Pose& pose, const cv::Vec3d& target_centre, bool half, cv::Mat& out) {
    const cv::Matx33d image_to_desk = camera.Homography(pose).inv();
    if (half) {
      // Half-resolution pixel i is full-resolution pixel 2i + 0.5, on the image and the desk.
      const cv::Matx33d up(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1);
      const cv::Matx33d down(0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1);
      BuildMap(down * image_to_desk * up, spec.width / 2, spec.height / 2, desk_map);
      cv::remap(world_half, out, desk_map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    } else {
      BuildMap(image_to_desk, spec.width, spec.height, desk_map);
      cv::remap(world, out, desk_map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    }
    if (script->has_target()) {
      DrawTarget(camera, pose, target_centre, script->target_radius(), half ? 0.5 : 1.0, out);
    }
  }

  // Places the tool sprite for time t, composites it and fills tool_mask.
  void DrawTool(double t, cv::Mat& img) {
    const double angle = Eval(wobble_angle, t);
    const cv::Point2d shift(Eval(wobble_x, t), Eval(wobble_y, t));
    const double ca = std::cos(angle), sa = std::sin(angle);
    auto turn = [&](cv::Point2d v) {
      return cv::Point2d(ca * v.x - sa * v.y, sa * v.x + ca * v.y);
    };
    const cv::Point2d du = turn(tool_dir), dv = turn(tool_perp);
    const cv::Point2d origin = tool_corner + shift +
                               turn(tool_origin + tool_dir * (0.5 - sprite.pad) +
                                    tool_perp * (0.5 - sprite.half_v) - tool_corner);
    cv::Rect2d box(origin, origin);
    for (const cv::Point2d c : {cv::Point2d(sprite.bgra.cols, 0), cv::Point2d(0, sprite.bgra.rows),
                                cv::Point2d(sprite.bgra.cols, sprite.bgra.rows)}) {
      box |= cv::Rect2d(origin + du * c.x + dv * c.y, cv::Size2d(1, 1));
    }
    const cv::Rect roi =
        cv::Rect(static_cast<int>(std::floor(box.x)) - 2, static_cast<int>(std::floor(box.y)) - 2,
                 static_cast<int>(box.width) + 5, static_cast<int>(box.height) + 5) &
        cv::Rect(0, 0, img.cols, img.rows);
    tool_mask.setTo(0);
    tool_roi = roi;
    if (roi.area() == 0) return;
    const cv::Matx23d m(du.x, dv.x, origin.x - roi.x, du.y, dv.y, origin.y - roi.y);
    cv::warpAffine(sprite.bgra, tool_patch, m, roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar::all(0));
    cv::Mat img_roi = img(roi);
    CompositeOver(tool_patch, img_roi);
    cv::Mat mask_roi = tool_mask(roi);
    for (int y = 0; y < roi.height; ++y) {
      const cv::Vec4f* s = tool_patch.ptr<cv::Vec4f>(y);
      uchar* d = mask_roi.ptr<uchar>(y);
      for (int x = 0; x < roi.width; ++x) d[x] = s[x][3] >= 0.5f ? 255 : 0;
    }
  }

  // Farthest tool pixel from the hand corner; the first one in raster order on ties.
  cv::Point2d Tip() const {
    double best = -1;
    cv::Point2d tip(-1, -1);
    for (int y = tool_roi.y; y < tool_roi.y + tool_roi.height; ++y) {
      const uchar* m = tool_mask.ptr<uchar>(y);
      for (int x = tool_roi.x; x < tool_roi.x + tool_roi.width; ++x) {
        if (!m[x]) continue;
        const double d = std::pow(x - tool_corner.x, 2) + std::pow(y - tool_corner.y, 2);
        if (d > best) {
          best = d;
          tip = cv::Point2d(x, y);
        }
      }
    }
    return tip;
  }

  // Sensor: vignetting, exposure and light gain, Gaussian noise, 8-bit clipping.
  void Expose(double t, const cv::Mat& src, cv::Mat& dst) {
    const float gain = static_cast<float>(light_gain * (1 + Eval(exposure, t)));
    const int frame_len = static_cast<int>(src.total() * 3);
    const int8_t* noise =
        noise_bank.ptr<int8_t>() + noise_rng.uniform(0, noise_bank.cols - frame_len);
    dst.create(src.size(), CV_8UC3);
    for (int y = 0; y < src.rows; ++y) {
      const uchar* s = src.ptr<uchar>(y);
      const float* v = vignette.ptr<float>(y);
      const int8_t* n = noise + y * src.cols * 3;
      uchar* d = dst.ptr<uchar>(y);
      for (int x = 0; x < src.cols; ++x) {
        const float g = gain * v[x];
        for (int c = 0; c < 3; ++c) {
          d[3 * x + c] = cv::saturate_cast<uchar>(s[3 * x + c] * g + n[3 * x + c]);
        }
      }
    }
  }

  bool Next(cv::Mat& bgr, TruthRow& truth) {
    if (!valid || frame >= spec.frames) return false;
    const double t = frame / spec.fps;

    // Motion blur: average sub-frames spread over the exposure; skip when they would coincide,
    // and reuse the last desk when nothing on it moved.
    std::array<double, kSubFrames> times;
    std::array<cv::Matx33d, kSubFrames> hs;
    std::array<cv::Vec3d, kSubFrames> targets;
    for (int k = 0; k < kSubFrames; ++k) {
      times[k] =
          t + (static_cast<double>(k) / (kSubFrames - 1) - 0.5) * kExposureFraction / spec.fps;
      hs[k] = camera.Homography(script->PoseAt(times[k]));
      targets[k] = script->TargetAt(times[k]);
    }
    constexpr int kMid = kSubFrames / 2;
    const bool same_as_last = have_last && hs == last_hs && targets == last_targets;
    if (!same_as_last) {
      const double spread =
          std::max(Spread(hs), Norm(TargetImageShift(times.front(), times.back(), targets)));
      if (spread < kOneRenderPx) {
        RenderDesk(script->PoseAt(times[kMid]), targets[kMid], false, render);
      } else if (spread < kTwoRendersPx) {
        // Two renders a quarter of the exposure either side of the middle.
        for (int k = 0; k < 2; ++k) {
          const double tk = (times[kMid] + times[k == 0 ? 0 : kSubFrames - 1]) / 2;
          RenderDesk(script->PoseAt(tk), script->TargetAt(tk), false, k == 0 ? render : other);
        }
        cv::addWeighted(render, 0.5, other, 0.5, 0, render);
      } else {
        // Fast motion: the middle sub-frame at full resolution, the two ends at half. The ends
        // are smeared by the motion anyway, and this costs well under three full renders.
        RenderDesk(script->PoseAt(times[kMid]), targets[kMid], false, render);
        RenderDesk(script->PoseAt(times[0]), targets[0], true, half_a);
        RenderDesk(script->PoseAt(times[kSubFrames - 1]), targets[kSubFrames - 1], true, half_b);
        cv::addWeighted(half_a, 0.5, half_b, 0.5, 0, half_a);
        cv::resize(half_a, other, render.size(), 0, 0, cv::INTER_LINEAR);
        cv::addWeighted(render, 1.0 / 3, other, 2.0 / 3, 0, render);
      }
      cv::cvtColor(render, desk, cv::COLOR_BGRA2BGR);
      disc_roi =
          TargetDisc(script->has_target() ? ProjectTarget(camera, script->PoseAt(times[kMid]),
                                                          targets[kMid], script->target_radius())
                                          : TargetDraw{},
                     disc);
      last_hs = hs;
      last_targets = targets;
      have_last = true;
    }

    desk.copyTo(scene);
    DrawTool(t, scene);
    cv::Mat scene_finger = scene(finger_roi);
    CompositeOver(finger, scene_finger);

    attached_mask.setTo(0);
    cv::Mat attached_roi = attached_mask(finger_roi);
    for (int y = 0; y < finger.rows; ++y) {
      const cv::Vec4f* f = finger.ptr<cv::Vec4f>(y);
      uchar* a = attached_roi.ptr<uchar>(y);
      for (int x = 0; x < finger.cols; ++x) a[x] = f[x][3] >= 0.5f ? 255 : 0;
    }
    // The finger is in front of the tool.
    cv::Mat tool_under_finger = tool_mask(finger_roi);
    tool_under_finger.setTo(0, attached_roi);
    cv::bitwise_or(attached_mask, tool_mask, attached_mask);
    // The visible target: its disc minus whatever the tool and finger cover.
    target_mask.setTo(0);
    int64_t m00 = 0, m10 = 0, m01 = 0;
    for (int y = disc_roi.y; y < disc_roi.y + disc_roi.height; ++y) {
      const uchar* d = disc.ptr<uchar>(y);
      const uchar* a = attached_mask.ptr<uchar>(y);
      uchar* m = target_mask.ptr<uchar>(y);
      for (int x = disc_roi.x; x < disc_roi.x + disc_roi.width; ++x) {
        if (!d[x] || a[x]) continue;
        m[x] = 255;
        ++m00;
        m10 += x;
        m01 += y;
      }
    }

    // A 5x5 kernel holds the 0.8-1.2 px lens blur and is cheaper than the automatic size.
    cv::GaussianBlur(scene, blurred, cv::Size(5, 5), lens_sigma);
    Expose(t, blurred, bgr);

    truth = TruthRow{};
    truth.frame = frame;
    const cv::Point2d tip = Tip();
    truth.tip_x = tip.x;
    truth.tip_y = tip.y;
    if (m00 > 0) {
      truth.target_x = static_cast<double>(m10) / m00;
      truth.target_y = static_cast<double>(m01) / m00;
      truth.target_area = static_cast<double>(m00);
    }
    truth.phase = std::string(script->Phase(frame));
    truth.event = std::string(script->EventAt(frame));
    if (frame > 0) {
      const cv::Point2d centre((spec.width - 1) * 0.5, (spec.height - 1) * 0.5);
      const cv::Matx33d now = camera.Homography(script->PoseAt(t));
      const cv::Matx33d before = camera.Homography(script->PoseAt(t - 1 / spec.fps));
      // Exactly 0 for a still camera, not the rounding left by before * now^-1.
      truth.motion_px = now == before ? 0 : Norm(Apply(before * now.inv(), centre) - centre);
    }
    ++frame;
    return true;
  }

  // How far the target moves in the image between two times (0 without a target).
  cv::Point2d TargetImageShift(double t0, double t1,
                               const std::array<cv::Vec3d, kSubFrames>& targets) const {
    if (!script->has_target() || targets.front() == targets.back()) return {0, 0};
    const double r = script->target_radius();
    const TargetDraw a = ProjectTarget(camera, script->PoseAt(t0), targets.front(), r);
    const TargetDraw b = ProjectTarget(camera, script->PoseAt(t1), targets.back(), r);
    return b.centre - a.centre;
  }

  // Largest corner displacement between the first and the last sub-frame.
  double Spread(const std::array<cv::Matx33d, kSubFrames>& hs) const {
    const cv::Matx33d between = hs.back() * hs.front().inv();
    double worst = 0;
    for (const cv::Point2d c :
         {cv::Point2d(0, 0), cv::Point2d(spec.width - 1, 0), cv::Point2d(0, spec.height - 1),
          cv::Point2d(spec.width - 1, spec.height - 1)}) {
      worst = std::max(worst, Norm(Apply(between, c) - c));
    }
    return worst;
  }

  ClipSpec spec;
  Camera camera;
  bool valid = false;
  bool photo_fallback = false;
  double scale = 1;
  cv::Mat world;       // BGRA desk
  cv::Mat world_half;  // the same at half resolution, for the fast-motion end sub-frames
  std::optional<Script> script;

  cv::Point2d tool_corner, tool_dir, tool_perp, tool_origin;
  double tool_tip_distance = 0;
  Sprite sprite;
  Waves wobble_x, wobble_y, wobble_angle;
  cv::Mat finger;  // CV_32FC4 premultiplied, over finger_roi
  cv::Rect finger_roi;

  cv::Mat vignette;
  Waves exposure;
  double light_gain = 1, noise_sigma = 3, lens_sigma = 1;
  cv::Mat noise_bank;  // CV_8S, one row
  cv::RNG noise_rng;

  int frame = 0;
  cv::Mat render, other;  // full-resolution BGRA sub-frames
  cv::Mat desk, scene, blurred, tool_patch, disc, desk_map, half_a, half_b;
  cv::Rect tool_roi, disc_roi;
  std::vector<cv::Vec2f> map_grid, map_row;
  bool have_last = false;
  std::array<cv::Matx33d, kSubFrames> last_hs;
  std::array<cv::Vec3d, kSubFrames> last_targets;
  cv::Mat tool_mask, attached_mask, target_mask;
};

ClipGenerator::ClipGenerator(const ClipSpec& spec) : impl_(std::make_unique<Impl>(spec)) {}
ClipGenerator::~ClipGenerator() = default;
ClipGenerator::ClipGenerator(ClipGenerator&&) noexcept = default;
ClipGenerator& ClipGenerator::operator=(ClipGenerator&&) noexcept = default;

bool ClipGenerator::Next(cv::Mat& bgr, TruthRow& truth) { return impl_->Next(bgr, truth); }
const cv::Mat& ClipGenerator::tool_mask() const { return impl_->tool_mask; }
const cv::Mat& ClipGenerator::attached_mask() const { return impl_->attached_mask; }
const cv::Mat& ClipGenerator::target_mask() const { return impl_->target_mask; }
bool ClipGenerator::photo_fallback() const { return impl_->photo_fallback; }
const ClipSpec& ClipGenerator::spec() const { return impl_->spec; }

std::string FormatTruthRow(const TruthRow& row) {
  char numbers[128];
  std::snprintf(numbers, sizeof(numbers), "%d,%.1f,%.1f,%.1f,%.1f,%.0f,", row.frame, row.tip_x,
                row.tip_y, row.target_x, row.target_y, row.target_area);
  char motion[32];
  std::snprintf(motion, sizeof(motion), "%.2f", row.motion_px);
  return std::string(numbers) + row.phase + "," + row.event + "," + motion;
}

std::optional<std::string> ValidateSpec(const ClipSpec& spec) {
  const int min_frames = IsContact(spec.type) ? kMinContactFrames : 1;
  if (spec.frames < min_frames || spec.frames > 100000) {
    return "frames must be " + std::to_string(min_frames) + "..100000 for a " +
           std::string(ToString(spec.type)) + " clip (got " + std::to_string(spec.frames) + ")";
  }
  if (!(spec.fps >= 1 && spec.fps <= 240)) return "fps must be 1..240";
  if (spec.width < 64 || spec.width > 4096 || spec.height < 64 || spec.height > 4096 ||
      spec.width % 2 || spec.height % 2) {
    return "size must be even, 64..4096 on each side (got " + std::to_string(spec.width) + "x" +
           std::to_string(spec.height) + ")";
  }
  return std::nullopt;
}

std::vector<ClipSpec> StandardSuite() {
  auto clip = [](std::string name, ClipType type, uint32_t seed, std::string description) {
    ClipSpec s;
    s.name = std::move(name);
    s.type = type;
    s.seed = seed;
    s.description = std::move(description);
    if (IsContact(type) && type != ClipType::kDemo) s.frames = 240;
    s.target = IsContact(type);
    return s;
  };
  std::vector<ClipSpec> suite;
  suite.push_back(clip("checker_spoon_near", ClipType::kChecker, 101,
                       "spoon, near posture (7 cm), waving over a checkerboard"));
  suite.push_back(clip("checker_spoon_far", ClipType::kChecker, 102,
                       "spoon, far posture (10.5 cm): shorter and thinner in the image"));
  suite.back().distance = Distance::kFar;
  suite.push_back(clip("checker_thin_spoon_near", ClipType::kChecker, 103,
                       "thin-necked spoon (neck ~5 px), near"));
  suite.back().tool = ToolKind::kThinSpoon;
  suite.push_back(
      clip("checker_fork_near", ClipType::kChecker, 104, "fork with 3-4 thin tines, near"));
  suite.back().tool = ToolKind::kFork;
  suite.push_back(clip("checker_fork_far", ClipType::kChecker, 105, "fork, far posture"));
  suite.back().tool = ToolKind::kFork;
  suite.back().distance = Distance::kFar;
  suite.push_back(clip("checker_spoon_left_hand", ClipType::kChecker, 106,
                       "left-handed wearer: the tool enters from the bottom-left corner"));
  suite.back().hand = Hand::kLeft;
  suite.push_back(clip("checker_spoon_dim", ClipType::kChecker, 107,
                       "dim room (gain 0.55): lower contrast, relatively more noise"));
  suite.back().light = Light::kDim;
  suite.push_back(clip("photo_spoon_near", ClipType::kPhoto, 108,
                       "waving over real photos instead of a checkerboard"));
  suite.push_back(clip("plain_spoon_near", ClipType::kPlain, 109,
                       "plain tablecloth: no visible motion, the detector must report no tool"));
  suite.push_back(clip("slowing_spoon_near", ClipType::kSlowing, 110,
                       "waving for 4 s, then the hand slows to rest"));
  suite.push_back(clip("static_spoon_near", ClipType::kStatic, 111,
                       "the camera never moves: nothing distinguishes the tool"));
  suite.push_back(clip("contact_miss", ClipType::kContactMiss, 112,
                       "approach a cherry, then the tool passes it without contact"));
  suite.push_back(clip("contact_bump", ClipType::kContactBump, 113,
                       "approach, then the cherry is bumped forward along the tool"));
  suite.push_back(clip("contact_roll_left", ClipType::kContactRollLeft, 114,
                       "approach, then the cherry rolls off to the left of the tip"));
  suite.push_back(clip("contact_roll_right", ClipType::kContactRollRight, 115,
                       "approach, then the cherry rolls off to the right of the tip"));
  suite.push_back(clip("demo", ClipType::kDemo, 116,
                       "sample clip: waving with a cherry in view, approach, roll off left"));
  return suite;
}

std::optional<ClipSpec> FindInSuite(std::string_view name) {
  for (ClipSpec& s : StandardSuite()) {
    if (s.name == name) return std::move(s);
  }
  return std::nullopt;
}

bool WriteClip(const ClipSpec& spec, const std::string& video_path,
               const std::string& truth_csv_path, std::string* error, WriteReport* report) {
  auto fail = [error](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (auto bad = ValidateSpec(spec)) return fail("bad clip spec: " + *bad);
  try {
    cv::VideoWriter writer;
    // One stripe: the built-in encoder's bytes then do not depend on the thread count.
    const std::vector<int> params = {cv::VIDEOWRITER_PROP_QUALITY, 90,
                                     cv::VIDEOWRITER_PROP_NSTRIPES, 1};
    if (!writer.open(video_path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                     spec.fps, cv::Size(spec.width, spec.height), params)) {
      return fail("cannot open " + video_path +
                  " for writing (check that the folder exists and is writable)");
    }
    std::ofstream csv(truth_csv_path, std::ios::binary | std::ios::trunc);
    if (!csv) {
      return fail("cannot open " + truth_csv_path +
                  " for writing (check that the folder exists and is writable)");
    }
    csv << kTruthCsvHeader << '\n';
    ClipGenerator generator(spec);
    cv::Mat frame;
    TruthRow row;
    int frames = 0;
    while (generator.Next(frame, row)) {
      writer.write(frame);
      csv << FormatTruthRow(row) << '\n';
      ++frames;
    }
    writer.release();
    csv.close();
    if (!csv) return fail("writing " + truth_csv_path + " failed (is the disk full?)");
    if (report) *report = {frames, generator.photo_fallback()};
  } catch (const cv::Exception& e) {
    return fail("OpenCV failed writing " + video_path + ": " + e.err);
  } catch (const std::exception& e) {
    return fail("writing " + video_path + " failed: " + e.what());
  }
  return true;
}

std::string_view ToString(ClipType type) { return NameOf(kClipTypeNames, type); }
std::string_view ToString(ToolKind tool) { return NameOf(kToolNames, tool); }
std::string_view ToString(Distance distance) { return NameOf(kDistanceNames, distance); }
std::string_view ToString(Light light) { return NameOf(kLightNames, light); }
std::string_view ToString(Hand hand) { return NameOf(kHandNames, hand); }
std::optional<ClipType> ParseClipType(std::string_view text) {
  return ValueOf(kClipTypeNames, text);
}
std::optional<ToolKind> ParseToolKind(std::string_view text) { return ValueOf(kToolNames, text); }
std::optional<Distance> ParseDistance(std::string_view text) {
  return ValueOf(kDistanceNames, text);
}
std::optional<Light> ParseLight(std::string_view text) { return ValueOf(kLightNames, text); }
std::optional<Hand> ParseHand(std::string_view text) { return ValueOf(kHandNames, text); }

}  // namespace fs::clipgen
