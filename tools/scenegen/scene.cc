// The scene: table, camera path, tool, fingers, target, camera effects. Written afresh for
// evaluation (README.md); shares nothing with tools/clipgen but the truth format.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "camera.h"
#include "contact.h"
#include "fs/scenegen/scenegen.h"
#include "scene_parts.h"

namespace fs::scenegen {
namespace {

using detail::Apply;
using detail::Ellipse;
using detail::FillPolys;
using detail::kPi;
using detail::kTableH;
using detail::kTableW;
using detail::Poly;
using detail::Pose;
using detail::PoseToWorld;
using detail::Rng;

// Soft alpha (CV_32F, 0..1) of polygons, anti-aliased by 4x supersampling.
cv::Mat SoftAlpha(const std::vector<Poly>& polys, cv::Point2d offset = {0, 0}) {
  cv::Mat big(kHeight * 4, kWidth * 4, CV_8U, cv::Scalar(0));
  FillPolys(big, polys, cv::Scalar(255), offset + cv::Point2d(0.375, 0.375), 4.0);
  cv::Mat small;
  cv::resize(big, small, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_32F, 1.0 / 255.0);
  return small;
}

cv::Mat LowFreqNoise(Rng& rng, cv::Size size, cv::Size grid) {
  cv::Mat small(grid, CV_32F);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) small.at<float>(y, x) = static_cast<float>(rng.U(-1, 1));
  }
  cv::Mat big;
  cv::resize(small, big, size, 0, 0, cv::INTER_CUBIC);
  return big;
}

// Multiplies an 8-bit BGR image region by a float field (1 channel) and adds an offset.
void Shade(cv::Mat& bgr, const cv::Mat& field, double gain, double add) {
  for (int y = 0; y < bgr.rows; ++y) {
    auto* row = bgr.ptr<cv::Vec3b>(y);
    const float* f = field.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const double k = 1.0 + gain * f[x];
      for (int c = 0; c < 3; ++c) row[x][c] = cv::saturate_cast<uchar>(row[x][c] * k + add * f[x]);
    }
  }
}

// Composites `colour` (8UC3) over `dst` (8UC3) with alpha (32F), both the same size.
void Over(cv::Mat& dst, const cv::Mat& colour, const cv::Mat& alpha) {
  for (int y = 0; y < dst.rows; ++y) {
    auto* d = dst.ptr<cv::Vec3b>(y);
    const auto* c = colour.ptr<cv::Vec3b>(y);
    const float* a = alpha.ptr<float>(y);
    for (int x = 0; x < dst.cols; ++x) {
      if (a[x] <= 0.f) continue;
      for (int k = 0; k < 3; ++k) {
        d[x][k] = cv::saturate_cast<uchar>(d[x][k] * (1.f - a[x]) + c[x][k] * a[x]);
      }
    }
  }
}

// Float (32FC3) variant.
void OverF(cv::Mat& dst, const cv::Mat& colour, const cv::Mat& alpha) {
  for (int y = 0; y < dst.rows; ++y) {
    auto* d = dst.ptr<cv::Vec3f>(y);
    const auto* c = colour.ptr<cv::Vec3f>(y);
    const float* a = alpha.ptr<float>(y);
    for (int x = 0; x < dst.cols; ++x) {
      if (a[x] <= 0.f) continue;
      d[x] = d[x] * (1.f - a[x]) + c[x] * a[x];
    }
  }
}

const char* const kPhotoNames[] = {"fruits.jpg",   "building.jpg", "baboon.jpg",  "board.jpg",
                                   "home.jpg",     "aloeL.jpg",    "leuvenA.jpg", "starry_night.jpg",
                                   "messi5.jpg",   "orange.jpg",   "apple.jpg",   "squirrel_cls.jpg",
                                   "aero1.jpg",    "ela_original.jpg", "butterfly.jpg", "lena.jpg"};

// The photos of a folder, decoded once per process (the table copies what it uses).
std::vector<cv::Mat> LoadPhotos(const std::string& dir) {
  static std::mutex mutex;
  static std::map<std::string, std::vector<cv::Mat>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(dir);
  if (it != cache.end()) return it->second;
  std::vector<cv::Mat> photos;
  for (const char* name : kPhotoNames) {
    const std::filesystem::path path = std::filesystem::path(dir) / name;
    if (!std::filesystem::exists(path)) continue;
    cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (!img.empty() && img.cols >= 200 && img.rows >= 200) photos.push_back(img);
  }
  cache[dir] = photos;
  return photos;
}

}  // namespace

struct Scene::Impl {
  Options opt;
  cv::Mat table;         // CV_8UC3 kTableW x kTableH
  cv::Mat target_world;  // CV_8U, the target body on the table
  std::vector<Pose> poses;
  std::vector<double> gain;      // the exposure's, per frame
  std::vector<cv::Vec3f> wb;     // the white balance's channel gains (B, G, R), per frame
  std::vector<CameraStep> steps;  // exposure and white-balance steps, by frame
  detail::Lens lens;              // with a focus other than mid
  detail::FocusPlan focus;        // empty with the mid focus
  std::vector<cv::Point2d> tool_wobble, finger_wobble;
  // The tool and fingers in camera coordinates, at zero wobble.
  std::vector<Poly> tool_polys, finger_polys;
  cv::Mat tool_colour, tool_alpha;      // 32FC3, 32F (defocused)
  cv::Mat tool_highlight;               // 32F, steel: specular highlights
  cv::Mat finger_colour, finger_alpha;  // 32FC3, 32F
  cv::Mat vignette;                     // 32F
  double defocus = 1.0, exposure = 0.5, noise_sigma = 2.0, rolling = 0.5, vignette_k = 0.25;
  int jpeg_quality = 80;
  double tool_defocus = 1.0;
  detail::ToolShape tool_shape;
  std::unique_ptr<detail::ContactPlan> contact;  // null without an event
  ContactInfo no_contact;

  void BuildTable(const std::vector<cv::Mat>& photos);
  void PlanMotion();
  void PlaceObjects();
  void BuildTool();
  void BuildFingers();
  void PlanCamera();
  void PlanExposure(Rng& rng);
  void PlanControls();
  cv::Matx33d WorldMap(int i, cv::Point2d* velocity) const;
  // The focus's part of frame i: the world's blur, the tool's placement (its wobble and the
  // focus breathing), its masks so placed, and the blur the tool and fingers need beyond what
  // BuildTool gave them.
  bool Breathes(int i) const {
    return !focus.magnification.empty() && focus.magnification[i] != 1.0;
  }
  double WorldSigma(int i) const;
  cv::Matx23d Placement(int i, cv::Point2d wobble) const;
  void FillPlaced(cv::Mat& mask, const std::vector<Poly>& polys, cv::Point2d wobble, int i) const;
  void Refocus(int i, double k_colour, double k_alpha, cv::Mat& colour, cv::Mat& alpha) const;
  cv::Vec3f ChannelGains(int i) const;
};

// --- the table --------------------------------------------------------------------------------

void Scene::Impl::BuildTable(const std::vector<cv::Mat>& photos) {
  Rng rng(opt.seed, 1);
  table.create(kTableH, kTableW, CV_8UC3);
  // Wood: streaks along x, a warm base colour.
  const cv::Vec3d wood(rng.U(50, 80), rng.U(95, 125), rng.U(140, 175));
  // Made at half size and scaled up (the grain is soft anyway).
  const cv::Size half(kTableW / 2, kTableH / 2);
  cv::Mat streak = LowFreqNoise(rng, half, cv::Size(30, kTableH / 6));
  cv::Mat grain = LowFreqNoise(rng, half, cv::Size(kTableW / 8, kTableH / 8));
  cv::Mat wood_half(half, CV_8UC3);
  for (int y = 0; y < half.height; ++y) {
    auto* row = wood_half.ptr<cv::Vec3b>(y);
    const float* s = streak.ptr<float>(y);
    const float* g = grain.ptr<float>(y);
    for (int x = 0; x < half.width; ++x) {
      const double k = 1.0 + 0.18 * s[x] + 0.06 * g[x];
      for (int c = 0; c < 3; ++c) row[x][c] = cv::saturate_cast<uchar>(wood[c] * k);
    }
  }
  cv::resize(wood_half, table, table.size(), 0, 0, cv::INTER_LINEAR);
  // A 4 x 3 grid of cells: photos, a plate, a sink, a bag.
  constexpr int kCols = 4, kRows = 3;
  const int cw = kTableW / kCols, ch = kTableH / kRows;
  std::vector<int> kinds(kCols * kRows, 0);  // 0 photo, 1 plate, 2 sink, 3 bag
  kinds[0] = 1;
  kinds[1] = 2;
  kinds[2] = 3;
  for (int i = static_cast<int>(kinds.size()) - 1; i > 0; --i) std::swap(kinds[i], kinds[rng.I(0, i)]);
  std::vector<int> order(photos.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (int i = static_cast<int>(order.size()) - 1; i > 0; --i) std::swap(order[i], order[rng.I(0, i)]);
  int next_photo = 0;
  for (int cell = 0; cell < kCols * kRows; ++cell) {
    const int gx = cell % kCols, gy = cell / kCols;
    const int m = rng.I(20, 60);
    cv::Rect r(gx * cw + m + rng.I(-10, 10), gy * ch + m + rng.I(-10, 10), cw - 2 * m, ch - 2 * m);
    r &= cv::Rect(0, 0, kTableW, kTableH);
    cv::Mat roi = table(r);
    const cv::Point2d c(r.width / 2.0, r.height / 2.0);
    if (kinds[cell] == 0 && !photos.empty()) {
      const cv::Mat& photo = photos[order[next_photo++ % order.size()]];
      // Centre-ish crop to the cell's aspect, resize, maybe flip, a little brightness change.
      const double aspect = static_cast<double>(r.width) / r.height;
      int pw = photo.cols, ph = photo.rows;
      if (pw > ph * aspect) pw = static_cast<int>(ph * aspect); else ph = static_cast<int>(pw / aspect);
      const int px = rng.I(0, photo.cols - pw), py = rng.I(0, photo.rows - ph);
      cv::Mat tile;
      cv::resize(photo(cv::Rect(px, py, pw, ph)), tile, r.size(), 0, 0, cv::INTER_CUBIC);
      if (rng.P(0.5)) cv::flip(tile, tile, rng.I(-1, 1));
      tile.convertTo(roi, -1, rng.U(0.85, 1.1), rng.U(-10, 10));
      // A thin white paper border, as of a print.
      cv::rectangle(roi, cv::Rect(0, 0, r.width, r.height), cv::Scalar(225, 228, 230), rng.I(4, 14));
    } else if (kinds[cell] == 1) {
      // A white plate: shadow, rim, well.
      const double a = r.width * rng.U(0.36, 0.45), b = r.height * rng.U(0.34, 0.44);
      const double ang = rng.U(-0.3, 0.3);
      cv::Mat shadow(roi.size(), CV_8U, cv::Scalar(0));
      FillPolys(shadow, {Ellipse(c + cv::Point2d(12, 14), a, b, ang)}, cv::Scalar(255));
      cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), 10);
      cv::Mat f;
      shadow.convertTo(f, CV_32F, -0.35 / 255.0);
      Shade(roi, f, 1.0, 0.0);
      cv::Mat plate(roi.size(), CV_8U, cv::Scalar(0));
      FillPolys(plate, {Ellipse(c, a, b, ang)}, cv::Scalar(255));
      cv::Mat colour(roi.size(), CV_8UC3, cv::Scalar(238, 240, 242));
      FillPolys(colour, {Ellipse(c, a * 0.72, b * 0.72, ang)}, cv::Scalar(222, 225, 228));
      FillPolys(colour, {Ellipse(c, a * 0.68, b * 0.68, ang)}, cv::Scalar(244, 245, 246));
      cv::GaussianBlur(colour, colour, cv::Size(0, 0), 3);
      cv::Mat alpha;
      plate.convertTo(alpha, CV_32F, 1.0 / 255.0);
      cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), 1.0);
      Over(roi, colour, alpha);
    } else if (kinds[cell] == 2) {
      // A steel sink: vertical gradient, brushed streaks, a drain.
      cv::Mat sink(roi.size(), CV_8UC3);
      cv::Mat brush = LowFreqNoise(rng, roi.size(), cv::Size(roi.cols / 40 + 2, roi.rows / 3 + 2));
      const double top = rng.U(150, 185), bottom = rng.U(100, 130);
      for (int y = 0; y < sink.rows; ++y) {
        auto* row = sink.ptr<cv::Vec3b>(y);
        const float* bn = brush.ptr<float>(y);
        const double v = top + (bottom - top) * y / sink.rows;
        for (int x = 0; x < sink.cols; ++x) {
          const double k = v * (1.0 + 0.05 * bn[x]);
          row[x] = cv::Vec3b(cv::saturate_cast<uchar>(k * 1.03), cv::saturate_cast<uchar>(k),
                             cv::saturate_cast<uchar>(k * 0.97));
        }
      }
      cv::circle(sink, cv::Point(sink.cols / 2 + rng.I(-60, 60), sink.rows / 2 + rng.I(-60, 60)),
                 rng.I(30, 45), cv::Scalar(55, 55, 58), cv::FILLED, cv::LINE_AA);
      cv::rectangle(sink, cv::Rect(0, 0, sink.cols, sink.rows), cv::Scalar(200, 200, 205), 18);
      cv::GaussianBlur(sink, sink, cv::Size(0, 0), 1.2);
      sink.copyTo(roi);
    } else {
      // A dark bag: an irregular dark shape with wrinkles.
      Poly shape;
      const int n = 14;
      for (int i = 0; i < n; ++i) {
        const double t = 2.0 * kPi * i / n;
        const double rr = rng.U(0.75, 1.0);
        shape.emplace_back(c.x + std::cos(t) * r.width * 0.48 * rr, c.y + std::sin(t) * r.height * 0.48 * rr);
      }
      cv::Mat mask(roi.size(), CV_8U, cv::Scalar(0));
      FillPolys(mask, {shape}, cv::Scalar(255));
      cv::Mat wrinkle = LowFreqNoise(rng, roi.size(), cv::Size(12, 12));
      cv::Mat colour(roi.size(), CV_8UC3);
      const cv::Vec3d base(rng.U(25, 40), rng.U(25, 35), rng.U(25, 40));
      for (int y = 0; y < colour.rows; ++y) {
        auto* row = colour.ptr<cv::Vec3b>(y);
        const float* w = wrinkle.ptr<float>(y);
        for (int x = 0; x < colour.cols; ++x) {
          const double k = 1.0 + 0.45 * w[x];
          for (int ch2 = 0; ch2 < 3; ++ch2) row[x][ch2] = cv::saturate_cast<uchar>(base[ch2] * k);
        }
      }
      cv::Mat alpha;
      mask.convertTo(alpha, CV_32F, 1.0 / 255.0);
      cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), 2.0);
      Over(roi, colour, alpha);
    }
  }
  // Room light: a broad brightness gradient.
  const cv::Mat light = LowFreqNoise(rng, cv::Size(kTableW / 4, kTableH / 4), cv::Size(3, 3));
  for (int y = 0; y < kTableH; ++y) {
    auto* row = table.ptr<cv::Vec3b>(y);
    const float* l = light.ptr<float>(y / 4);
    for (int x = 0; x < kTableW; ++x) {
      const float k = 1.f + 0.12f * l[x / 4];
      for (int c = 0; c < 3; ++c) row[x][c] = cv::saturate_cast<uchar>(row[x][c] * k);
    }
  }
}

// --- the motion -------------------------------------------------------------------------------

void Scene::Impl::PlanMotion() {
  Rng rng(opt.seed, 2);
  const int n = opt.frames;
  poses.assign(n, Pose{});
  Pose p;
  p.x = kTableW / 2.0 + rng.U(-300, 300);
  p.y = kTableH / 2.0 + rng.U(-250, 250);
  p.theta = rng.U(-0.3, 0.3);
  p.s = rng.U(1.0, 1.45);
  p.ax = rng.U(-1.5e-4, 1.5e-4);
  p.ay = rng.U(-1.5e-4, 1.5e-4);
  // Velocity in image px/frame (camera frame), roll rad/frame, scale and tilt per frame.
  std::array<double, 6> vel{};
  // Every clip gets each kind of its mix early on (a permutation), then random picks: mixed
  // waves, drifts, pauses and tilts; fast waves and tilts; slow drifts and pauses, alternating.
  std::vector<int> first;
  if (opt.motion == MotionMix::kMixed) first = {0, 1, 2, 3};
  if (opt.motion == MotionMix::kFast) first = {0, 0, 3};
  if (opt.motion == MotionMix::kSlow) first = rng.P(0.5) ? std::vector<int>{1, 2, 1, 2} : std::vector<int>{2, 1, 2, 1};
  if (opt.motion != MotionMix::kSlow) {
    for (int k = static_cast<int>(first.size()) - 1; k > 0; --k) std::swap(first[k], first[rng.I(0, k)]);
  }
  size_t segment = 0;
  int i = 0;
  while (i < n) {
    double w_wave = 0.3, w_drift = 0.3, w_pause = 0.2, w_tilt = 0.2;
    if (opt.motion == MotionMix::kFast) { w_wave = 0.7; w_drift = 0.05; w_pause = 0.05; w_tilt = 0.2; }
    if (opt.motion == MotionMix::kSlow) { w_wave = 0.0; w_drift = 0.65; w_pause = 0.35; w_tilt = 0.0; }
    double pick = rng.U() * (w_wave + w_drift + w_pause + w_tilt);
    int kind = 0;
    for (double w : {w_wave, w_drift, w_pause, w_tilt}) {
      if (pick < w) break;
      pick -= w;
      ++kind;
    }
    kind = std::min(kind, 3);
    if (segment < first.size()) kind = first[segment];
    ++segment;
    const double dir = rng.U(0, 2 * kPi);
    int length = 0;
    // Per-segment parameters.
    double amp = 0, period = 1, speed = 0, curve = 0, roll = 0, ds = 0, tax = 0, tay = 0;
    switch (kind) {
      case 0:  // fast waving: a whole number of sine periods of velocity, zero at both ends
        amp = rng.U(35, 110);
        period = rng.U(14, 36);
        length = static_cast<int>(std::lround(period * rng.I(1, 3)));
        roll = rng.U(-0.004, 0.004);
        break;
      case 1:  // slow drift, 1-3 px/frame, gently curving
        speed = rng.U(1.0, 3.0);
        curve = rng.U(-0.012, 0.012);
        roll = rng.U(-0.0015, 0.0015);
        ds = rng.U(-0.0015, 0.0015);
        length = rng.I(30, 90);
        break;
      case 2:  // pause: nothing moves, 0.3-1 s
        length = rng.I(9, 30);
        break;
      default:  // tilt / rotate with a slow translation
        roll = rng.U(0.5, 2.0) * kPi / 180.0 * (rng.P(0.5) ? 1 : -1);
        speed = rng.U(0.0, 2.0);
        length = rng.I(8, 20);
        tax = (rng.U(-3e-4, 3e-4) - p.ax) / length;
        tay = (rng.U(-3e-4, 3e-4) - p.ay) / length;
        ds = rng.U(-0.004, 0.004);
        break;
    }
    for (int k = 0; k < length && i < n; ++k, ++i) {
      std::array<double, 6> want{};
      if (kind == 0) {
        const double v = amp * (2 * kPi / period) * std::sin(2 * kPi * k / period);
        const double side = 0.3 * amp * (2 * kPi / period) * std::sin(4 * kPi * k / period);
        want = {v * std::cos(dir) - side * std::sin(dir), v * std::sin(dir) + side * std::cos(dir),
                roll * std::sin(2 * kPi * k / period), 0, 0, 0};
      } else if (kind == 1 || kind == 3) {
        const double d = dir + curve * k;
        want = {speed * std::cos(d), speed * std::sin(d), roll, ds, tax, tay};
      }
      if (kind == 2 || kind == 0) {
        vel = want;  // waves start and end at rest; pauses are exactly still
      } else {
        const double w = k < 3 ? (k + 1) / 4.0 : 1.0;
        for (int c = 0; c < 6; ++c) vel[c] = vel[c] * (1 - w) + want[c] * w;
      }
      if (i > 0) {
        // Camera-frame velocity to world: rotate by the roll, scale.
        const double c = std::cos(p.theta) * p.s, s = std::sin(p.theta) * p.s;
        p.x += c * vel[0] - s * vel[1];
        p.y += s * vel[0] + c * vel[1];
        p.theta += vel[2];
        p.s = std::clamp(p.s + vel[3], 0.95, 1.6);
        p.ax = std::clamp(p.ax + vel[4], -4e-4, 4e-4);
        p.ay = std::clamp(p.ay + vel[5], -4e-4, 4e-4);
        // Keep the view on the table: fold the position back at the edges.
        const double mx = 480 * p.s, my = 480 * p.s;  // > the rotated half-diagonal, 400 s
        if (p.x < mx) p.x = 2 * mx - p.x;
        if (p.x > kTableW - mx) p.x = 2 * (kTableW - mx) - p.x;
        if (p.y < my) p.y = 2 * my - p.y;
        if (p.y > kTableH - my) p.y = 2 * (kTableH - my) - p.y;
      }
      poses[i] = p;
    }
  }
}

void Scene::Impl::PlanCamera() {
  Rng rng(opt.seed, 3);
  const int n = opt.frames;
  defocus = rng.U(0.5, 1.5);
  exposure = rng.U(0.3, 0.7);
  noise_sigma = rng.U(1.5, 3.5);
  rolling = rng.U(0.3, 0.7);
  vignette_k = rng.U(0.15, 0.35);
  jpeg_quality = rng.I(70, 90);
  tool_defocus = rng.U(0.6, 1.4);
  PlanExposure(rng);
  if (opt.focus != FocusMode::kMid) {
    // The tool's layers get the lens's own blur; the focus adds the rest frame by frame.
    lens = detail::DrawLens(opt.seed);
    tool_defocus = lens.base_sigma;
  }
  // Grip wobble: smooth, under 2 px.
  tool_wobble.assign(n, {0, 0});
  finger_wobble.assign(n, {0, 0});
  const double f1 = rng.U(0.02, 0.06), f2 = rng.U(0.07, 0.15), ph1 = rng.U(0, 6.3), ph2 = rng.U(0, 6.3);
  const double a1 = rng.U(0.3, 0.8), a2 = rng.U(0.15, 0.4);  // |wobble| < 1.7 px
  for (int i = 0; i < n; ++i) {
    tool_wobble[i] = {a1 * std::sin(2 * kPi * f1 * i + ph1) + a2 * std::sin(2 * kPi * f2 * i + ph2),
                      a1 * std::cos(2 * kPi * f1 * i + ph2) + a2 * std::sin(2 * kPi * f2 * i + ph1)};
    finger_wobble[i] = {0.5 * std::sin(2 * kPi * f1 * 0.7 * i + ph2), 0.5 * std::sin(2 * kPi * f2 * 0.6 * i + ph1)};
  }
  vignette.create(kHeight, kWidth, CV_32F);
  const double cx = (kWidth - 1) / 2.0, cy = (kHeight - 1) / 2.0, rmax2 = cx * cx + cy * cy;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / rmax2;
      vignette.at<float>(y, x) = static_cast<float>(1.0 - vignette_k * r2);
    }
  }
}

// Auto exposure: a few gain steps of 10-25 % over 2-3 frames. Locked, the exposure keeps what it
// settled on before the first frame; the steps' random numbers are drawn all the same, so that
// what comes after them in `rng` (the grip wobble) is the same either way.
void Scene::Impl::PlanExposure(Rng& rng) {
  const int n = opt.frames;
  gain.assign(n, 1.0);
  const int count = std::max(1, n / 100 + rng.I(-1, 1));
  std::vector<int> at;
  for (int k = 0; k < count; ++k) at.push_back(rng.I(5, std::max(5, n - 4)));
  std::sort(at.begin(), at.end());
  double g = 1.0;
  size_t next = 0;
  for (int i = 0; i < n;) {
    if (next < at.size() && i >= at[next]) {
      const double change = rng.U(0.10, 0.25);
      const bool up = g < 0.95 ? true : g > 1.05 ? false : rng.P(0.5);
      const double to = up ? g * (1 + change) : g * (1 - change);
      const int ramp = rng.I(2, 3);
      steps.push_back({CameraStep::Kind::kExposure, i, ramp, to / g, to / g, to / g});
      for (int k = 1; k <= ramp && i < n; ++k, ++i) gain[i] = g + (to - g) * k / ramp;
      g = to;
      ++next;
      continue;
    }
    gain[i++] = g;
  }
  if (opt.exposure == ExposureMode::kLock) {
    gain.assign(n, 1.0);
    steps.clear();
  }
}

// The white balance and the focus, which follow what the camera sees: after the table is drawn
// and the camera path planned.
void Scene::Impl::PlanControls() {
  detail::WhiteBalancePlan w = detail::PlanWhiteBalance(opt, table, poses);
  wb = std::move(w.gains);
  steps.insert(steps.end(), w.steps.begin(), w.steps.end());
  std::stable_sort(steps.begin(), steps.end(),
                   [](const CameraStep& a, const CameraStep& b) { return a.frame < b.frame; });
  if (opt.focus != FocusMode::kMid) focus = detail::PlanFocus(opt, lens, poses);
}

double Scene::Impl::WorldSigma(int i) const {
  // Mid: a little soft, slowly breathing (the model before the focus settings).
  if (focus.world_sigma.empty()) return std::max(0.3, defocus + 0.25 * std::sin(i * 0.05));
  return focus.world_sigma[i];
}

cv::Matx23d Scene::Impl::Placement(int i, cv::Point2d wobble) const {
  if (!Breathes(i)) return {1, 0, wobble.x, 0, 1, wobble.y};
  // Scaled about the image centre, after the wobble.
  const double k = focus.magnification[i];
  const double cx = (kWidth - 1) / 2.0, cy = (kHeight - 1) / 2.0;
  return {k, 0, k * wobble.x + (1 - k) * cx, 0, k, k * wobble.y + (1 - k) * cy};
}

void Scene::Impl::FillPlaced(cv::Mat& mask, const std::vector<Poly>& polys, cv::Point2d wobble,
                             int i) const {
  if (!Breathes(i)) {
    FillPolys(mask, polys, cv::Scalar(255), wobble);
    return;
  }
  const cv::Matx23d a = Placement(i, wobble);
  std::vector<Poly> placed = polys;
  for (Poly& poly : placed) {
    for (cv::Point2d& p : poly) p = {a(0, 0) * p.x + a(0, 2), a(1, 1) * p.y + a(1, 2)};
  }
  FillPolys(mask, placed, cv::Scalar(255));
}

void Scene::Impl::Refocus(int i, double k_colour, double k_alpha, cv::Mat& colour,
                          cv::Mat& alpha) const {
  if (focus.tool_sigma.empty()) return;
  // Gaussians compose in quadrature: what the frame's blur needs beyond the layers' own.
  const double s = focus.tool_sigma[i], base = lens.base_sigma;
  const double extra = std::sqrt(std::max(0.0, s * s - base * base));
  if (extra < 0.05) return;
  cv::GaussianBlur(colour, colour, cv::Size(0, 0), extra * k_colour);
  if (!alpha.empty()) cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), extra * k_alpha);
}

cv::Vec3f Scene::Impl::ChannelGains(int i) const {
  const float g = static_cast<float>(gain[i]);
  return {g * wb[i][0], g * wb[i][1], g * wb[i][2]};
}

// --- red things on the table ------------------------------------------------------------------

namespace {

// Draws a fruit-like body (its mask returned in `body`, table coordinates) onto the table.
// kind 0 strawberry, 1 cherry, 2 tomato, 3 folded napkin, 4 red lid.
void DrawRedThing(cv::Mat& table, cv::Mat* body_out, int kind, cv::Point2d at, Rng& rng) {
  const double r = kind == 0 ? rng.U(34, 48) : kind == 1 ? rng.U(26, 34) : kind == 2 ? rng.U(40, 56)
                 : kind == 3 ? rng.U(150, 230) : rng.U(45, 60);
  const int half = static_cast<int>(r * 1.8) + 20;
  cv::Rect box(static_cast<int>(at.x) - half, static_cast<int>(at.y) - half, 2 * half, 2 * half);
  box &= cv::Rect(0, 0, table.cols, table.rows);
  if (box.empty()) return;
  const cv::Point2d c = at - cv::Point2d(box.x, box.y);
  cv::Mat roi = table(box);
  const double ang = rng.U(0, 2 * kPi);
  Poly shape;
  if (kind == 0) {
    for (int i = 0; i < 48; ++i) {
      const double t = 2 * kPi * i / 48;
      const double w = 0.55 + 0.45 * (1 + std::cos(t)) / 2;
      const double lx = r * 0.9 * std::sin(t) * w, ly = -r * std::cos(t);
      shape.emplace_back(c.x + std::cos(ang) * lx - std::sin(ang) * ly, c.y + std::sin(ang) * lx + std::cos(ang) * ly);
    }
  } else if (kind == 3) {
    // A folded napkin: a slightly crumpled square with a weave and a fold line.
    const cv::Point2d u(std::cos(ang), std::sin(ang)), v(-std::sin(ang), std::cos(ang));
    shape = {c, c + u * r * 1.6, c + u * r * 1.6 + v * r * 1.6, c + v * r * 1.6};
    for (auto& q : shape) q += cv::Point2d(rng.U(-8, 8), rng.U(-8, 8));
    for (auto& q : shape) q = c + (q - c) * 0.55 - (u + v) * r * 0.4;
  } else {
    shape = Ellipse(c, r * rng.U(0.95, 1.05), r * rng.U(0.9, 1.0), ang);
  }
  cv::Mat mask(roi.size(), CV_8U, cv::Scalar(0));
  FillPolys(mask, {shape}, cv::Scalar(255));
  // Shadow.
  cv::Mat shadow;
  cv::GaussianBlur(mask, shadow, cv::Size(0, 0), kind == 3 ? 4 : 7);
  cv::Mat shifted;
  cv::warpAffine(shadow, shifted, cv::Matx23d(1, 0, 6, 0, 1, 8), shadow.size());
  cv::Mat f;
  shifted.convertTo(f, CV_32F, -0.4 / 255.0);
  Shade(roi, f, 1.0, 0.0);
  // Colour: red, shaded towards the rim, textured.
  cv::Vec3d base = kind == 0 ? cv::Vec3d(rng.U(30, 55), rng.U(25, 45), rng.U(185, 225))
                 : kind == 1 ? cv::Vec3d(rng.U(25, 45), rng.U(10, 25), rng.U(130, 165))
                 : kind == 2 ? cv::Vec3d(rng.U(30, 50), rng.U(45, 75), rng.U(200, 235))
                 : kind == 3 ? cv::Vec3d(rng.U(45, 70), rng.U(35, 55), rng.U(170, 210))
                             : cv::Vec3d(rng.U(20, 40), rng.U(20, 40), rng.U(175, 205));
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, 3);
  cv::Mat tex = LowFreqNoise(rng, roi.size(), cv::Size(roi.cols / 6 + 2, roi.rows / 6 + 2));
  cv::Mat colour(roi.size(), CV_8UC3);
  for (int y = 0; y < colour.rows; ++y) {
    auto* row = colour.ptr<cv::Vec3b>(y);
    const float* d = dist.ptr<float>(y);
    const float* t = tex.ptr<float>(y);
    for (int x = 0; x < colour.cols; ++x) {
      double k = kind == 3 ? 1.0 + 0.08 * std::sin(x * 0.9) * std::sin(y * 0.9)  // weave
                           : 0.62 + 0.38 * std::min(1.0, d[x] / (0.6 * r));
      k *= 1.0 + 0.12 * t[x];
      for (int ch = 0; ch < 3; ++ch) row[x][ch] = cv::saturate_cast<uchar>(base[ch] * k);
    }
  }
  if (kind == 0) {  // seeds
    for (int s = 0; s < 40; ++s) {
      const cv::Point p(static_cast<int>(c.x + rng.U(-r, r)), static_cast<int>(c.y + rng.U(-r, r)));
      if (p.inside(cv::Rect(0, 0, mask.cols, mask.rows)) && mask.at<uchar>(p) && dist.at<float>(p) > 3) {
        cv::circle(colour, p, 1, cv::Scalar(70, 180, 225), cv::FILLED, cv::LINE_AA);
      }
    }
  }
  if (kind == 3) {  // a fold
    const cv::Point2d u(std::cos(ang), std::sin(ang));
    cv::line(colour, c - u * r, c + u * r, cv::Scalar(base[0] * 0.6, base[1] * 0.6, base[2] * 0.6), 3, cv::LINE_AA);
  }
  if (kind != 3) {  // specular highlight
    cv::Mat hl(roi.size(), CV_8U, cv::Scalar(0));
    const cv::Point2d hp = c + cv::Point2d(-0.35 * r, -0.35 * r);
    FillPolys(hl, {Ellipse(hp, r * 0.22, r * 0.12, -0.7)}, cv::Scalar(255));
    cv::GaussianBlur(hl, hl, cv::Size(0, 0), r * 0.06 + 1);
    cv::Mat hf;
    hl.convertTo(hf, CV_32F, 0.85 / 255.0);
    cv::Mat white(roi.size(), CV_8UC3, cv::Scalar(235, 240, 250));
    Over(colour, white, hf);
  }
  cv::Mat alpha;
  mask.convertTo(alpha, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), 0.8);
  Over(roi, colour, alpha);
  // Leaves / stem (not target pixels).
  if (kind == 0 || kind == 2) {
    const cv::Point2d top = kind == 0 ? c + cv::Point2d(std::sin(ang) * r, -std::cos(ang) * r) * 0.85 : c;
    for (int l = 0; l < 5; ++l) {
      const double a = 2 * kPi * l / 5 + rng.U(-0.2, 0.2);
      const cv::Point2d tip = top + cv::Point2d(std::cos(a), std::sin(a)) * r * 0.35;
      const cv::Point2d side(-std::sin(a) * r * 0.08, std::cos(a) * r * 0.08);
      FillPolys(roi, {{top + side, tip, top - side}}, cv::Scalar(rng.U(30, 50), rng.U(120, 150), rng.U(40, 70)));
    }
  } else if (kind == 1) {
    const cv::Point2d top = c + cv::Point2d(0, -r * 0.9);
    cv::line(roi, top, top + cv::Point2d(rng.U(-20, 20), -r * 1.2), cv::Scalar(40, 80, 90), 3, cv::LINE_AA);
  }
  if (body_out) (*body_out)(box).setTo(cv::Scalar(255), mask);
}

}  // namespace

void Scene::Impl::PlaceObjects() {
  Rng rng(opt.seed, 4);
  target_world = cv::Mat(kTableH, kTableW, CV_8U, cv::Scalar(0));
  const int n = opt.frames;
  // Where the camera passes: the target sits where frame f sees an upper-left image point.
  std::vector<cv::Point2d> placed;
  cv::Point2d target_at;
  if (contact) {
    placed.push_back(contact->info.target_world[0]);  // drawn frame by frame: it moves
  } else if (opt.target) {
    const int f = std::clamp(static_cast<int>(n * rng.U(0.35, 0.75)), 0, n - 1);
    target_at = Apply(PoseToWorld(poses[f]), cv::Point2d(rng.U(110, 420), rng.U(80, 250)));
    placed.push_back(target_at);
  }
  // Distractors first, kept away from the target and each other; the target is drawn last, so
  // nothing covers it on the table.
  const int kinds[] = {3, 2, 4};  // napkin, tomato, lid: each once before any repeats
  const int first_kind = rng.I(0, 2);
  for (int d = 0; d < opt.distractors; ++d) {
    const int kind = kinds[(d + first_kind) % 3];
    cv::Point2d at;
    for (int tries = 0; tries < 60; ++tries) {
      const int f = rng.I(0, n - 1);
      at = Apply(PoseToWorld(poses[f]), cv::Point2d(rng.U(80, 560), rng.U(60, 320)));
      bool far = true;
      for (const auto& q : placed) far = far && cv::norm(at - q) > (kind == 3 ? 380 : 260);
      if (far) break;
    }
    DrawRedThing(table, nullptr, kind, at, rng);
    placed.push_back(at);
  }
  if (opt.target && !contact)
    DrawRedThing(table, &target_world, rng.P(0.6) ? 0 : 1, target_at, rng);
}

// --- the tool and the fingers -----------------------------------------------------------------

void Scene::Impl::BuildTool() {
  Rng rng(opt.seed, 5);
  cv::Point2d e0, tip;
  if (opt.entry == Entry::kCorner) {
    e0 = {kWidth + rng.U(10, 40), kHeight + rng.U(10, 40)};
    tip = {rng.U(250, 380), rng.U(150, 260)};
  } else {
    e0 = {kWidth / 2.0 + rng.U(-30, 30), kHeight + rng.U(15, 35)};
    tip = {rng.U(250, 390), rng.U(140, 230)};
  }
  const double len = cv::norm(tip - e0);
  const cv::Point2d a = (tip - e0) / len, nrm(-a.y, a.x);
  auto at = [&](double d, double off) { return e0 + a * d + nrm * off; };
  tool_polys.clear();
  // Handle and neck: a tapered strip from the entry to the head.
  const bool fork = opt.tool == ToolKind::kFork;
  // A contact clip's tip is at a known distance from the lens: the head is drawn to that scale
  // (the handle's taper is a matter of the grip, left as it is).
  const double distance_mm = detail::TipDistanceMm(opt);
  const double hk = distance_mm > 0 ? detail::kToolOutlineMm / distance_mm : 1.0;
  const double head_len = (fork ? rng.U(18, 26) : rng.U(75, 100)) * hk;
  const double tine_len = (fork ? rng.U(28, 40) : 0) * hk;
  const double head_start = len - head_len - tine_len;
  std::vector<std::pair<double, double>> profile = {
      {0, rng.U(20, 25)},
      {head_start - 45, rng.U(10, 13)},
      {head_start + (fork ? 2 : 8), rng.U(4.5, 7) * hk}};
  Poly left, right;
  for (const auto& [d, hw] : profile) {
    left.push_back(at(d, hw));
    right.push_back(at(d, -hw));
  }
  Poly strip = left;
  strip.insert(strip.end(), right.rbegin(), right.rend());
  tool_polys.push_back(strip);
  if (!fork) {
    // The bowl, ending at the tip.
    const double bw = rng.U(21, 29) * hk;
    tool_shape = {tip, a, bw};
    tool_polys.push_back(Ellipse(at(len - head_len / 2, 0), head_len / 2, bw, std::atan2(a.y, a.x), 64));
  } else {
    const int tines = rng.I(3, 4);
    const double tw = rng.U(3.0, 4.0) * hk, gap = rng.U(2.0, 3.2) * hk;
    const double head_hw = (tines * tw + (tines - 1) * gap) / 2;
    tool_shape = {tip, a, head_hw};
    const double neck_hw = profile.back().second;
    tool_polys.push_back({at(head_start, neck_hw), at(head_start + head_len, head_hw),
                          at(head_start + head_len, -head_hw), at(head_start, -neck_hw)});
    for (int t = 0; t < tines; ++t) {
      const double o = -head_hw + t * (tw + gap);
      const double d0 = head_start + head_len - 1, d1 = len - 2;
      tool_polys.push_back({at(d0, o), at(d1, o), at(d1 + 2, o + tw / 2), at(d1, o + tw), at(d0, o + tw)});
    }
  }
  // Colour layer.
  cv::Vec3d base;
  double hi = 0.35;
  switch (opt.tool) {
    case ToolKind::kSpoon: {
      const cv::Vec3d choices[] = {{232, 234, 236}, {215, 185, 140}, {165, 210, 165}, {90, 205, 232}, {200, 175, 230}};
      base = choices[rng.I(0, 4)];
      break;
    }
    case ToolKind::kFork: {
      const cv::Vec3d choices[] = {{225, 226, 228}, {200, 200, 205}, {215, 185, 140}};
      base = choices[rng.I(0, 2)];
      break;
    }
    case ToolKind::kSteel:
      base = cv::Vec3d(150, 148, 145) * rng.U(0.85, 1.1);
      hi = 1.0;
      break;
    case ToolKind::kDark:
      base = rng.P(0.5) ? cv::Vec3d(28, 26, 30) : cv::Vec3d(22, 34, 52);
      hi = 0.18;
      break;
  }
  tool_alpha = SoftAlpha(tool_polys);
  // Shading: a gradient across the tool, darker rim, a concave bowl, highlight streaks.
  cv::Mat rim;
  cv::Mat hard(kHeight, kWidth, CV_8U, cv::Scalar(0));
  FillPolys(hard, tool_polys, cv::Scalar(255));
  cv::distanceTransform(hard, rim, cv::DIST_L2, 3);
  tool_highlight = cv::Mat(kHeight, kWidth, CV_32F, cv::Scalar(0));
  {
    cv::Mat hl(kHeight, kWidth, CV_8U, cv::Scalar(0));
    const double side = profile[0].second * 0.35;
    FillPolys(hl, {{at(20, -side - 2), at(head_start - 50, -side * 0.4 - 1), at(head_start - 50, -side * 0.4 + 1),
                    at(20, -side + 3)}}, cv::Scalar(255));
    if (!fork) {
      FillPolys(hl, {Ellipse(at(len - head_len * 0.6, -6), head_len * 0.18, 4, std::atan2(a.y, a.x))}, cv::Scalar(255));
      if (opt.tool == ToolKind::kSteel) {
        FillPolys(hl, {Ellipse(at(len - head_len * 0.3, 8), head_len * 0.08, 3, std::atan2(a.y, a.x) + 0.5)}, cv::Scalar(255));
      }
    }
    cv::GaussianBlur(hl, hl, cv::Size(0, 0), opt.tool == ToolKind::kSteel ? 1.5 : 3.0);
    hl.convertTo(tool_highlight, CV_32F, hi / 255.0);
  }
  tool_colour.create(kHeight, kWidth, CV_32FC3);
  cv::Mat bowl(kHeight, kWidth, CV_8U, cv::Scalar(0));
  if (!fork)
    FillPolys(bowl,
              {Ellipse(at(len - head_len / 2, 0), head_len * 0.38, 15 * hk, std::atan2(a.y, a.x))},
              cv::Scalar(255));
  cv::GaussianBlur(bowl, bowl, cv::Size(0, 0), 5);
  for (int y = 0; y < kHeight; ++y) {
    auto* row = tool_colour.ptr<cv::Vec3f>(y);
    const float* rm = rim.ptr<float>(y);
    const uchar* bw = bowl.ptr<uchar>(y);
    const float* h = tool_highlight.ptr<float>(y);
    for (int x = 0; x < kWidth; ++x) {
      const double across = (x - e0.x) * nrm.x + (y - e0.y) * nrm.y;
      double k = 0.92 + 0.10 * std::tanh(across / 15.0);
      k *= 0.78 + 0.22 * std::min(1.0, rm[x] / 4.0);
      k *= 1.0 - 0.12 * bw[x] / 255.0;
      for (int c = 0; c < 3; ++c) {
        row[x][c] = static_cast<float>(std::min(255.0, base[c] * k + (opt.tool == ToolKind::kSteel ? 0 : 255.0 * h[x])));
      }
    }
  }
  // Defocus: the tool is close to the lens.
  cv::GaussianBlur(tool_colour, tool_colour, cv::Size(0, 0), tool_defocus);
  cv::GaussianBlur(tool_alpha, tool_alpha, cv::Size(0, 0), tool_defocus * 0.7);
  if (opt.tool == ToolKind::kSteel) cv::GaussianBlur(tool_highlight, tool_highlight, cv::Size(0, 0), tool_defocus);

  if (opt.fingers) {
    Rng frng(opt.seed, 6);
    finger_polys.clear();
    const double ang = std::atan2(a.y, a.x);
    // Thumb on one side, middle finger under the other, and a third finger further back.
    const double t1 = len * frng.U(0.2, 0.28), t2 = len * frng.U(0.12, 0.2);
    const double l1 = frng.U(55, 75), w1 = frng.U(21, 27), l2 = frng.U(60, 85), w2 = frng.U(23, 29);
    finger_polys.push_back(Ellipse(at(t1, frng.U(20, 28)), l1, w1, ang + frng.U(-0.25, 0.1)));
    finger_polys.push_back(Ellipse(at(t2, -frng.U(22, 30)), l2, w2, ang + frng.U(-0.1, 0.25)));
    finger_polys.push_back(Ellipse(at(t2 * 0.3, -frng.U(50, 65)), frng.U(60, 80), frng.U(24, 30), ang + 0.2));
    const cv::Vec3d skins[] = {{150, 172, 222}, {120, 150, 205}, {90, 120, 170}, {62, 86, 128}};
    const cv::Vec3d skin = skins[frng.I(0, 3)];
    finger_alpha = SoftAlpha(finger_polys);
    cv::Mat fh(kHeight, kWidth, CV_8U, cv::Scalar(0));
    FillPolys(fh, finger_polys, cv::Scalar(255));
    cv::Mat round;
    cv::distanceTransform(fh, round, cv::DIST_L2, 3);
    cv::Mat tex = LowFreqNoise(frng, cv::Size(kWidth, kHeight), cv::Size(kWidth / 12, kHeight / 12));
    // Nails near the far end of each finger.
    cv::Mat nails(kHeight, kWidth, CV_8U, cv::Scalar(0));
    FillPolys(nails, {Ellipse(at(t1 + l1 * 0.75, frng.U(20, 28)), l1 * 0.16, w1 * 0.45, ang)}, cv::Scalar(255));
    cv::GaussianBlur(nails, nails, cv::Size(0, 0), 1.5);
    finger_colour.create(kHeight, kWidth, CV_32FC3);
    for (int y = 0; y < kHeight; ++y) {
      auto* row = finger_colour.ptr<cv::Vec3f>(y);
      const float* rd = round.ptr<float>(y);
      const float* t = tex.ptr<float>(y);
      const uchar* nl = nails.ptr<uchar>(y);
      for (int x = 0; x < kWidth; ++x) {
        const double k = (0.6 + 0.4 * std::min(1.0, rd[x] / 18.0)) * (1.0 + 0.05 * t[x]);
        const double nk = nl[x] / 255.0 * 0.35;
        for (int c = 0; c < 3; ++c) row[x][c] = static_cast<float>(std::min(255.0, skin[c] * k * (1 - nk) + 225 * nk));
      }
    }
    cv::GaussianBlur(finger_colour, finger_colour, cv::Size(0, 0), tool_defocus * 1.3);
    cv::GaussianBlur(finger_alpha, finger_alpha, cv::Size(0, 0), tool_defocus);
  }
}

// --- per frame --------------------------------------------------------------------------------

// Image -> world for frame i with the rolling-shutter skew; `velocity` (may be null) gets the
// background displacement at the image centre since the previous frame.
cv::Matx33d Scene::Impl::WorldMap(int i, cv::Point2d* velocity) const {
  const cv::Matx33d h = PoseToWorld(poses[i]);
  const cv::Point2d c((kWidth - 1) / 2.0, (kHeight - 1) / 2.0);
  cv::Point2d v(0, 0);
  const Pose& a = poses[i];
  const Pose& b = poses[i > 0 ? i - 1 : 0];
  const bool still = a.x == b.x && a.y == b.y && a.theta == b.theta && a.s == b.s && a.ax == b.ax && a.ay == b.ay;
  if (!still) v = Apply(h.inv(), cv::Point2d(b.x, b.y)) - c;
  // The previous frame's centre was at world (x, y) of its pose (the tilt keeps the centre
  // fixed); where that point is now, minus the centre, is how the background moved.
  if (velocity) *velocity = v;
  const double speed = cv::norm(v);
  if (speed < 6.0) return h;
  // Row y is read out later by k (y - cy) frames; it shows what was at p - v dt.
  const double k = rolling / kHeight;
  const cv::Matx33d shear(1, -v.x * k, v.x * k * c.y, 0, 1 - v.y * k, v.y * k * c.y, 0, 0, 1);
  return h * shear;
}

Scene::Scene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Scene::~Scene() = default;

int Scene::frames() const { return impl_->opt.frames; }

double Scene::MotionPx(int i) const {
  cv::Point2d v;
  impl_->WorldMap(i, &v);
  return cv::norm(v);
}

Result<std::unique_ptr<Scene>> Scene::Make(const Options& options) {
  auto impl = std::make_unique<Impl>();
  impl->opt = options;
  const std::vector<cv::Mat> photos = LoadPhotos(options.photos_dir);
  if (photos.empty()) {
    return Status::NotFound("no photos in " + options.photos_dir +
                            " (install opencv-doc, or give --photos DIR with fruits.jpg, baboon.jpg, ...)");
  }
  impl->BuildTable(photos);
  impl->PlanCamera();
  impl->BuildTool();
  if (options.event == ContactEvent::kNone) {
    impl->PlanMotion();
  } else {
    impl->opt.target = true;
    impl->contact = std::make_unique<detail::ContactPlan>(
        detail::PlanContact(impl->opt, impl->tool_shape, impl->tool_wobble));
    impl->poses = impl->contact->poses;
  }
  impl->PlaceObjects();
  impl->PlanControls();
  auto scene = std::unique_ptr<Scene>(new Scene(std::move(impl)));
  // A planned path can run the camera near the tilted table's horizon, where the map from image
  // to table diverges (seed 11 of contact_roll_right: 140000 px in a frame, and a blur kernel of
  // 25 GB). No hand moves the view that fast; say so instead of rendering nonsense.
  for (int i = 0; i < scene->frames(); ++i) {
    const double px = scene->MotionPx(i);
    if (!(px <= kMaxMotionPx)) {
      return Status::InvalidArgument(
          "seed " + std::to_string(options.seed) + ": the planned camera path moves the view " +
          std::to_string(static_cast<long long>(px)) + " px at frame " + std::to_string(i) +
          " (more than " + std::to_string(static_cast<int>(kMaxMotionPx)) +
          "; the path runs near the table's horizon): choose another --seed");
    }
  }
  return scene;
}

void Scene::Render(int i, Frame& out) const {
  const Impl& m = *impl_;
  cv::Point2d v;
  cv::Matx33d h = m.WorldMap(i, &v);
  if (m.Breathes(i)) {
    // The whole image is scaled about its centre: an image point shows what was 1/k as far out.
    const double k = m.focus.magnification[i];
    const double cx = (kWidth - 1) / 2.0, cy = (kHeight - 1) / 2.0;
    h = h * cv::Matx33d(1 / k, 0, cx - cx / k, 0, 1 / k, cy - cy / k, 0, 0, 1);
  }
  const cv::Size size(kWidth, kHeight);
  cv::Mat world;
  cv::warpPerspective(m.table, world, h, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
  cv::Mat target;
  if (m.contact) {
    // The moving target, its shadow first, on the table before the camera's blurs.
    detail::TargetLayers layers;
    detail::DrawTarget(*m.contact, i, h, layers);
    cv::Mat dark;
    layers.shadow.convertTo(dark, CV_32F, -1.0);
    Shade(world, dark, 1.0, 0.0);
    Over(world, layers.colour, layers.alpha);
    target = layers.body;
  } else {
    cv::warpPerspective(m.target_world, target, h, size, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT);
  }
  // Defocus and motion blur along the background's motion.
  cv::GaussianBlur(world, world, cv::Size(0, 0), m.WorldSigma(i));
  const double blur_len = m.exposure * cv::norm(v);
  if (blur_len >= 1.2) {
    const int ks = 2 * static_cast<int>(std::ceil(blur_len / 2)) + 3;
    cv::Mat kernel(ks, ks, CV_32F, cv::Scalar(0));
    const cv::Point2d dir = v / cv::norm(v);
    const double cc = (ks - 1) / 2.0;
    for (double t = -blur_len / 2; t <= blur_len / 2; t += 0.2) {
      const double x = cc + dir.x * t, y = cc + dir.y * t;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      const double fx = x - x0, fy = y - y0;
      kernel.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
      kernel.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
      kernel.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
      kernel.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
    }
    kernel /= cv::sum(kernel)[0];
    cv::filter2D(world, world, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  }
  cv::Mat img;
  world.convertTo(img, CV_32FC3);
  // The tool, with its grip wobble.
  const cv::Point2d tw = m.tool_wobble[i];
  const cv::Matx23d shift = m.Placement(i, tw);
  cv::Mat tool_colour, tool_alpha;
  cv::warpAffine(m.tool_colour, tool_colour, shift, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::warpAffine(m.tool_alpha, tool_alpha, shift, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  m.Refocus(i, 1.0, 0.7, tool_colour, tool_alpha);  // BuildTool's ratios
  if (m.opt.tool == ToolKind::kSteel) {
    // Steel mirrors a blurred, flipped patch of the world and shines with it.
    cv::Mat small, refl;
    cv::resize(world, small, cv::Size(32, 24), 0, 0, cv::INTER_AREA);
    cv::flip(small, small, -1);
    cv::resize(small, refl, size, 0, 0, cv::INTER_LINEAR);
    refl.convertTo(refl, CV_32FC3);
    const double lum = cv::mean(world)[1];
    cv::Mat hl;
    cv::warpAffine(m.tool_highlight, hl, shift, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::Mat none;
    m.Refocus(i, 1.0, 0.0, hl, none);
    for (int y = 0; y < kHeight; ++y) {
      auto* c = tool_colour.ptr<cv::Vec3f>(y);
      const auto* r = refl.ptr<cv::Vec3f>(y);
      const float* hp = hl.ptr<float>(y);
      const float* al = tool_alpha.ptr<float>(y);
      const float shine = static_cast<float>(0.75 + 0.25 * lum / 128.0);
      for (int x = 0; x < kWidth; ++x) {
        if (al[x] <= 0.f) continue;
        for (int k = 0; k < 3; ++k) {
          c[x][k] = std::min(255.f, 0.6f * c[x][k] + 0.4f * r[x][k] + 255.f * hp[x] * shine);
        }
      }
    }
  }
  OverF(img, tool_colour, tool_alpha);
  out.tool_mask = cv::Mat(size, CV_8U, cv::Scalar(0));
  m.FillPlaced(out.tool_mask, m.tool_polys, tw, i);
  out.finger_mask = cv::Mat(size, CV_8U, cv::Scalar(0));
  if (m.opt.fingers) {
    const cv::Point2d fw = m.finger_wobble[i];
    const cv::Matx23d fshift = m.Placement(i, fw);
    cv::Mat fc, fa;
    cv::warpAffine(m.finger_colour, fc, fshift, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::warpAffine(m.finger_alpha, fa, fshift, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    m.Refocus(i, 1.3, 1.0, fc, fa);  // BuildTool's ratios
    OverF(img, fc, fa);
    m.FillPlaced(out.finger_mask, m.finger_polys, fw, i);
  }
  // Lens and sensor: vignetting, exposure and white-balance gains, noise (more in the bright),
  // then JPEG.
  cv::Mat noise(size, CV_32FC3);
  cv::RNG rng(m.opt.seed * 1000003ULL + static_cast<uint64_t>(i) * 7919ULL + 17ULL);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  const cv::Vec3f g = m.ChannelGains(i);
  const float ns = static_cast<float>(m.noise_sigma);
  for (int y = 0; y < kHeight; ++y) {
    auto* p = img.ptr<cv::Vec3f>(y);
    const auto* nz = noise.ptr<cv::Vec3f>(y);
    const float* vg = m.vignette.ptr<float>(y);
    for (int x = 0; x < kWidth; ++x) {
      for (int k = 0; k < 3; ++k) {
        const float val = p[x][k] * vg[x] * g[k];
        p[x][k] = val + nz[x][k] * ns * (0.6f + 0.4f * std::min(val, 255.f) / 128.f);
      }
    }
  }
  cv::Mat img8;
  img.convertTo(img8, CV_8UC3);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", img8, jpeg, {cv::IMWRITE_JPEG_QUALITY, m.jpeg_quality});
  out.bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR);
  // Truth.
  out.tool_mask.setTo(cv::Scalar(0), out.finger_mask);
  cv::Mat hidden = out.finger_mask.clone();
  m.FillPlaced(hidden, m.tool_polys, tw, i);
  target.setTo(cv::Scalar(0), hidden);
  out.target_mask = target;
  bench::TruthRow row;
  row.frame = i;
  const cv::Point2d e = EntryPoint(m.opt.entry);
  double best = -1;
  for (int y = 0; y < kHeight; ++y) {
    const uchar* t = out.tool_mask.ptr<uchar>(y);
    for (int x = 0; x < kWidth; ++x) {
      if (!t[x]) continue;
      const double d = (x - e.x) * (x - e.x) + (y - e.y) * (y - e.y);
      if (d > best) {
        best = d;
        row.tip_x = x;
        row.tip_y = y;
      }
    }
  }
  const cv::Moments mo = cv::moments(target, true);
  if (mo.m00 > 0) {
    row.target_x = mo.m10 / mo.m00;
    row.target_y = mo.m01 / mo.m00;
    row.target_area = mo.m00;
  }
  row.phase = PhaseAt(i);
  row.event = EventAt(i);
  row.motion_px = cv::norm(v);
  out.truth = row;
}

const std::vector<CameraStep>& Scene::steps() const { return impl_->steps; }

Scene::CameraState Scene::CameraAt(int i) const {
  const Impl& m = *impl_;
  CameraState c;
  c.gain = m.gain[i];
  c.white_balance = m.wb[i];
  c.tool_blur = m.focus.tool_sigma.empty() ? m.tool_defocus : m.focus.tool_sigma[i];
  c.world_blur = m.WorldSigma(i);
  c.magnification = m.focus.magnification.empty() ? 1.0 : m.focus.magnification[i];
  return c;
}

const ContactInfo& Scene::contact() const {
  return impl_->contact ? impl_->contact->info : impl_->no_contact;
}

const char* Scene::PhaseAt(int i) const {
  const ContactInfo& c = contact();
  if (c.event == ContactEvent::kNone) return "none";
  return i < c.event_frame ? "approach" : i < c.end_frame ? "contact" : "after";
}

const char* Scene::EventAt(int i) const {
  const ContactInfo& c = contact();
  const bool on = c.event != ContactEvent::kNone && i >= c.event_frame && i < c.end_frame;
  return on ? EventName(c.event) : "none";
}

cv::Point2d Scene::WorldToImage(int i, cv::Point2d world) const {
  return Apply(PoseToWorld(impl_->poses[i]).inv(), world);
}

const char* EventName(ContactEvent event) {
  switch (event) {
    case ContactEvent::kMiss:
      return "miss";
    case ContactEvent::kBump:
      return "bump";
    case ContactEvent::kRollLeft:
      return "roll_left";
    case ContactEvent::kRollRight:
      return "roll_right";
    case ContactEvent::kNone:
      break;
  }
  return "none";
}

cv::Point2d EntryPoint(Entry entry) {
  return entry == Entry::kCorner ? cv::Point2d(kWidth - 1, kHeight - 1) : cv::Point2d((kWidth - 1) / 2.0, kHeight - 1);
}

}  // namespace fs::scenegen
