// The camera's white balance and focus (README.md "Camera settings").
//
// Focus, from the lens. A thin lens of focal length f and entrance pupil A = f / N, focused at
// s_f, images a point at s as a disc of diameter A f |1/s_f - 1/s| on the sensor (s, s_f >> f),
// that is kFocalPx A |1/s_f - 1/s| image px (kFocalPx is f over the pixel pitch). A ring
// camera's lens is small: f 1.4-2.0 mm at f/2-2.4, so A 0.6-1.0 mm. Focused at the tool (70-100
// mm), a world at 250-420 mm is 0.006-0.012 /mm off focus: a disc of 1.0-3.2 px, which blurs
// like a Gaussian of sigma a quarter of its diameter (the disc's second moment is R^2 / 4 per
// axis), 0.25-0.8 px, on top of the lens's and sensor's own 0.5-0.8 px: 0.55-1.1 px in all.
// Focused on the world, the tool is as far off in 1/distance, so as blurred. A wide, small lens
// has a deep field: either focus costs the other subject under a pixel of blur. Moving the lens
// to focus also scales the image (focus breathing): the image distance is f / (1 - f/s_f), so
// from 85 to 320 mm the image shrinks by f (1/85 - 1/320), 1.2-1.7 %: up to 4 px at the tool
// tip, 250 px from the centre, which a stationary-tool test sees as motion.
#include "camera.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "contact.h"

namespace fs::scenegen::detail {
namespace {

// The mean colour (B, G, R) of the table in view in each frame, from a table an eighth the size
// warped to an 80 x 60 view: what an ISP's colour statistics see, without the tool (a small,
// steady part of the view).
std::vector<cv::Vec3d> ViewColours(const cv::Mat& table, const std::vector<Pose>& poses) {
  constexpr int kDown = 8;
  cv::Mat small;
  cv::resize(table, small, cv::Size(table.cols / kDown, table.rows / kDown), 0, 0, cv::INTER_AREA);
  const double half = (kDown - 1) / 2.0;  // the centre of a block of kDown pixels
  const cv::Matx33d up(kDown, 0, half, 0, kDown, half, 0, 0, 1);
  const cv::Matx33d down = up.inv();
  std::vector<cv::Vec3d> colours;
  colours.reserve(poses.size());
  cv::Mat view;
  for (const Pose& p : poses) {
    const cv::Matx33d m = down * PoseToWorld(p) * up;
    cv::warpPerspective(small, view, m, cv::Size(kWidth / kDown, kHeight / kDown),
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    const cv::Scalar c = cv::mean(view);
    colours.emplace_back(std::max(c[0], 1.0), std::max(c[1], 1.0), std::max(c[2], 1.0));
  }
  return colours;
}

// The AWB's aim for the (B, R) gains from a frame's colour, relative to frame 0's: a partial grey
// world, (G/B)^s and (G/R)^s with s 0.4-0.7, since a camera leaves a warm scene somewhat warm.
cv::Vec2d Aim(const cv::Vec3d& c, const cv::Vec3d& c0, double s) {
  return {std::pow((c[1] / c[0]) / (c0[1] / c0[0]), s),
          std::pow((c[1] / c[2]) / (c0[1] / c0[2]), s)};
}

double Eased(double from, double to, int k, int frames) {
  return from + (to - from) * (0.5 - 0.5 * std::cos(kPi * k / frames));
}

// The point the lens is focused on, as a share of the way from the tool (0) to the world (1),
// per frame, for a continuous AF: it holds 40-120 frames (the view's contrast is steady), then
// searches: the lens moves to the other subject over 5-15 frames, in 4 searches of 10 running
// past it by 20-50 % of the move and coming back over 3-6 frames. It starts on either (seed).
std::vector<double> HuntingFocus(uint64_t seed, int n) {
  Rng rng(seed, 11);
  std::vector<double> u(n, 0.0);
  double at = rng.P(0.5) ? 0.0 : 1.0;
  for (int i = 0; i < n;) {
    const int hold = rng.I(40, 120);
    for (int k = 0; k < hold && i < n; ++k) u[i++] = at;
    const double to = 1.0 - at;
    const int move = rng.I(5, 15);
    const bool past = rng.P(0.4);
    const double beyond = past ? to + (to - at) * rng.U(0.2, 0.5) : to;
    const int back = rng.I(3, 6);
    for (int k = 1; k <= move && i < n; ++k) u[i++] = Eased(at, beyond, k, move);
    for (int k = 1; past && k <= back && i < n; ++k) u[i++] = Eased(beyond, to, k, back);
    at = to;
  }
  return u;
}

// The world's distance from the lens in a frame, mm: the pose's scale is the camera's height.
// A contact clip's table is at the tip (kWorldPxPerMm, kFocalPx); the photo clips' world is
// 250-420 mm away (scale 0.95-1.6), the tool held well above the table.
double WorldMm(const Options& o, const Pose& p) {
  return o.event != ContactEvent::kNone ? kFocalPx * p.s / kWorldPxPerMm : 263.0 * p.s;
}

// How far apart two (B, R) gain pairs are: the larger log ratio.
double Off(const cv::Vec2d& a, const cv::Vec2d& b) {
  return std::max(std::abs(std::log(a[0] / b[0])), std::abs(std::log(a[1] / b[1])));
}

}  // namespace

WhiteBalancePlan PlanWhiteBalance(const Options& o, const cv::Mat& table,
                                  const std::vector<Pose>& poses) {
  WhiteBalancePlan plan;
  const int n = static_cast<int>(poses.size());
  plan.gains.assign(n, cv::Vec3f(1, 1, 1));
  if (o.white_balance != WhiteBalanceMode::kAuto || n == 0) return plan;
  Rng rng(o.seed, 9);
  const double strength = rng.U(0.4, 0.7);
  // It starts to move when its aim is 2.5-4 % away (a dead band, so that it does not hunt on
  // small changes) and goes on until within a quarter of that, at most 0.6-1.2 % a frame.
  const double dead_band = rng.U(0.025, 0.04), rate = rng.U(0.006, 0.012);
  // The statistics are averaged over the last 6-12 frames (a damped AWB does not flicker as the
  // view waves), and are the previous frame's when a frame is taken, as an ISP's are.
  const std::vector<cv::Vec3d> colours = ViewColours(table, poses);
  const double tau = rng.U(6, 12);
  std::vector<cv::Vec3d> seen(colours);
  for (int i = 1; i < n; ++i) seen[i] = seen[i - 1] + (colours[i] - seen[i - 1]) * (1.0 / tau);
  cv::Vec2d now(1, 1), from(1, 1);  // (B, R)
  int start = -1;                   // the first frame of the step under way, if any
  auto finish = [&](int last) {
    plan.steps.push_back({CameraStep::Kind::kWhiteBalance, start, last - start + 1,
                          now[1] / from[1], 1.0, now[0] / from[0]});
    start = -1;
  };
  for (int i = 1; i < n; ++i) {
    const cv::Vec2d want = Aim(seen[i - 1], seen[0], strength);
    if (start < 0 && Off(want, now) > dead_band) {
      start = i;
      from = now;
    }
    if (start >= 0) {
      for (int c = 0; c < 2; ++c) {
        now[c] *= std::clamp(want[c] / now[c], 1.0 / (1 + rate), 1 + rate);
      }
      if (Off(want, now) < dead_band / 4) finish(i);
    }
    plan.gains[i] = cv::Vec3f(static_cast<float>(now[0]), 1.f, static_cast<float>(now[1]));
  }
  if (start >= 0) finish(n - 1);
  return plan;
}

Lens DrawLens(uint64_t seed) {
  Rng rng(seed, 10);
  Lens lens;
  lens.focal_mm = rng.U(1.4, 2.0);
  lens.aperture_mm = lens.focal_mm / rng.U(2.0, 2.4);
  lens.base_sigma = rng.U(0.5, 0.8);
  lens.tool_mm = rng.U(70, 100);
  lens.near_mm = rng.U(70, 100);
  return lens;
}

FocusPlan PlanFocus(const Options& o, const Lens& lens, const std::vector<Pose>& poses) {
  const int n = static_cast<int>(poses.size());
  const double tool_mm = o.event != ContactEvent::kNone ? TipDistanceMm(o) : lens.tool_mm;
  // The blur of a subject at 1/distance d_subject with the lens focused at 1/distance d.
  auto blur = [&lens](double d, double d_subject) {
    const double disc = kFocalPx * lens.aperture_mm * std::abs(d - d_subject);
    return std::hypot(lens.base_sigma, disc / 4.0);
  };
  const std::vector<double> hunt =
      o.focus == FocusMode::kAuto ? HuntingFocus(o.seed, n) : std::vector<double>();
  const double world_lock = n > 0 ? 1.0 / WorldMm(o, poses[0]) : 0.0;  // focused on it at the start
  const double d_near = 1.0 / lens.near_mm;
  FocusPlan plan;
  for (int i = 0; i < n; ++i) {
    const double d_tool = 1.0 / tool_mm, d_world = 1.0 / WorldMm(o, poses[i]);
    double d = d_near;
    if (o.focus == FocusMode::kWorld) d = world_lock;
    // A search running past the world stops at infinity, one past the tool at 40 mm.
    if (o.focus == FocusMode::kAuto) {
      d = std::clamp(d_tool + hunt[i] * (d_world - d_tool), 0.0, 1.0 / 40);
    }
    plan.tool_sigma.push_back(blur(d, d_tool));
    plan.world_sigma.push_back(blur(d, d_world));
    // Image distance f / (1 - f d), relative to the near focus's.
    plan.magnification.push_back((1.0 - lens.focal_mm * d_near) / (1.0 - lens.focal_mm * d));
  }
  return plan;
}

}  // namespace fs::scenegen::detail
