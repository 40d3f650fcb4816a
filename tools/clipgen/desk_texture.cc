// The desk textures: wood with a printed checkerboard, tiled photos, a plain cloth.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "desk.h"

namespace fs::clipgen::internal {
namespace {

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

// A printed checkerboard sheet lying slightly rotated on the desk, in desk pixels.
struct CheckerSheet {
  cv::Point2d centre;
  double square = 0;  // side of one square
  int cols = 0;
  int rows = 0;
  double half_w = 0;  // the sheet's half extent, margin included
  double half_h = 0;
  double ca = 1;  // cosine and sine of its rotation
  double sa = 0;

  // 0 desk, 1 paper, 2 ink at a desk point.
  int Material(double x, double y) const {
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
  }
};

CheckerSheet MakeCheckerSheet(cv::RNG& rng, cv::Point2d centre) {
  CheckerSheet s;
  s.centre = centre;
  s.square = Uniform(rng, 55, 75);
  s.cols = static_cast<int>(std::lround(1320 / s.square));
  s.rows = static_cast<int>(std::lround(940 / s.square));
  const double margin = 0.6 * s.square;
  s.half_w = s.cols * s.square / 2 + margin;
  s.half_h = s.rows * s.square / 2 + margin;
  const double angle = (rng.uniform(0, 2) == 0 ? -1 : 1) * Uniform(rng, 2, 8) * kDeg;
  s.ca = std::cos(angle);
  s.sa = std::sin(angle);
  return s;
}

// The sheet's paper and ink over the desk. Pixels whose four corners see the same material are
// filled directly; the rest (edges) are 3x3 supersampled. fibre and tint (CV_32F, desk size)
// shade the paper.
void PaintCheckerSheet(const CheckerSheet& sheet, const cv::Vec3f& paper, const cv::Vec3f& ink,
                       const cv::Mat& fibre, const cv::Mat& tint, cv::Mat& world) {
  const cv::Point2d centre = sheet.centre;
  const double reach = std::hypot(sheet.half_w, sheet.half_h) + 2;
  const int x0 = std::max(0, static_cast<int>(centre.x - reach));
  const int x1 = std::min(world.cols, static_cast<int>(centre.x + reach));
  const int y0 = std::max(0, static_cast<int>(centre.y - reach));
  const int y1 = std::min(world.rows, static_cast<int>(centre.y + reach));
  constexpr int kSs = 3;
  // Materials at pixel corners, (x - 0.5, y - 0.5) for the row above and the row below.
  std::vector<int> above(x1 - x0 + 1), below(x1 - x0 + 1);
  for (int x = x0; x <= x1; ++x) above[x - x0] = sheet.Material(x - 0.5, y0 - 0.5);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x <= x1; ++x) below[x - x0] = sheet.Material(x - 0.5, y + 0.5);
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
            const int k = sheet.Material(x + (sx + 0.5) / kSs - 0.5, y + (sy + 0.5) / kSs - 0.5);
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

// A checkerboard sheet on the wooden desk, its centre within 40 px of the desk's.
cv::Mat CheckerDesk(cv::RNG& rng) {
  cv::Mat world = WoodDesk(rng);
  const cv::Point2d centre(kWorldWidth / 2.0 + Uniform(rng, -40, 40),
                           kWorldHeight / 2.0 + Uniform(rng, -40, 40));
  const CheckerSheet sheet = MakeCheckerSheet(rng, centre);
  const cv::Vec3f paper(Uniform(rng, 218, 226), Uniform(rng, 228, 234), Uniform(rng, 232, 238));
  const cv::Vec3f ink(38, 36, 42);
  // Paper fibre: white noise at half resolution, blurred and stretched to the desk.
  cv::Mat fibre(world.rows / 2, world.cols / 2, CV_32F);
  rng.fill(fibre, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::GaussianBlur(fibre, fibre, cv::Size(0, 0), 0.7);
  cv::resize(fibre, fibre, world.size(), 0, 0, cv::INTER_LINEAR);
  const cv::Mat tint = SmoothNoise(rng, world.size(), {400, 400});
  PaintCheckerSheet(sheet, paper, ink, fibre, tint, world);
  return world;
}

// Pictures shipped by opencv-doc: real checkerboard photos first, then varied scenes.
constexpr std::array<std::string_view, 24> kPhotoFiles = {
    "left01.jpg",  "left02.jpg", "left03.jpg",   "left04.jpg", "left05.jpg", "left06.jpg",
    "left07.jpg",  "left08.jpg", "left09.jpg",   "left11.jpg", "left12.jpg", "left13.jpg",
    "left14.jpg",  "fruits.jpg", "building.jpg", "home.jpg",   "baboon.jpg", "graf1.png",
    "leuvenA.jpg", "aero1.jpg",  "stuff.jpg",    "blox.jpg",   "orange.jpg", "starry_night.jpg"};

// The readable pictures of kPhotoFiles in dir, BGRA.
std::vector<cv::Mat> LoadPhotos(const std::string& dir) {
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
  return photos;
}

// Tiles the desk with photos, each scaled to cover its tile. Returns false when none load.
bool PhotoDesk(cv::RNG& rng, const std::string& dir, cv::Mat& world) {
  std::vector<cv::Mat> photos = LoadPhotos(dir);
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

}  // namespace

DeskTexture MakeDesk(const ClipSpec& spec) {
  cv::RNG rng = MakeRng(spec.seed, Stream::kWorld);
  DeskTexture desk;
  switch (spec.type) {
    case ClipType::kPlain:
      desk.bgra = PlainDesk(rng);
      break;
    case ClipType::kPhoto:
      desk.photo_fallback = !PhotoDesk(rng, spec.photo_dir, desk.bgra);
      if (desk.photo_fallback) desk.bgra = CheckerDesk(rng);
      break;
    default:
      desk.bgra = CheckerDesk(rng);
      break;
  }
  return desk;
}

}  // namespace fs::clipgen::internal
