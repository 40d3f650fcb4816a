// The tool's shape (spoon, thin spoon, fork), its shading and its sprite.
#include "tool.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace fs::clipgen::internal {
namespace {

// A plastic utensil in its local frame: u along the tool from the handle end (outside the image)
// to the tip, v across it.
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

// Supersampled 4x4 per sprite pixel.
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

}  // namespace

Sprite MakeToolSprite(cv::RNG& rng, ToolKind kind, Distance distance, double tip_u, double scale) {
  const ToolShape shape = MakeToolShape(rng, kind, distance, tip_u, scale);
  // Plastic: white, grey, pale blue, green or black (never red: that is the target's colour).
  static const std::array<cv::Vec3d, 5> kPlastic = {
      cv::Vec3d(232, 234, 230), cv::Vec3d(196, 198, 194), cv::Vec3d(210, 165, 100),
      cv::Vec3d(120, 185, 110), cv::Vec3d(56, 54, 52)};
  const cv::Vec3d colour = kPlastic[rng.uniform(0, static_cast<int>(kPlastic.size()))];
  return RenderToolSprite(shape, colour);
}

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

}  // namespace fs::clipgen::internal
