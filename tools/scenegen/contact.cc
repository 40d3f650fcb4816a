// The contact-event model: a hand brings a spoon or fork tip to a small round target on the
// table, and what happens then follows from the mechanics below (README.md "Contact events").
//
// The target is a solid sphere, radius r, mass m, I = 2/5 m r^2, resting on the table. The tool
// is fixed to the camera (it is drawn in camera coordinates), so its tip moves over the table as
// the table point seen under the tip, and the hand is so much heavier than the target that the
// impact does not slow it. In the table plane the tip is a circle of the head's half-width rho
// (the bowl's rounded end); it meets the sphere at the tip's height h above the table, where the
// sphere's cross-section has the radius r_h = sqrt(r^2 - (h - r)^2): contact when the centres
// are r_h + rho apart. A tip higher than 2r passes over the target (a miss); so does one whose
// line of motion passes the centre farther than r_h + rho to the side.
//
// Impact (an infinitely heavy wall): the normal n points from the tip circle's centre to the
// sphere's; the tool's approach speed along it, u_n = (V - v).n, is reversed with restitution e,
// so the sphere gains (1 + e) u_n along n. The offset b of the sphere's centre from the tip's
// line of motion fixes n: sin(phi) = b / (r_h + rho). A centred hit (small phi) pushes the target
// ahead along the motion, a bump; an off-centre one sends it off at phi to the side it was hit
// on, with the speed (1 + e) V cos(phi), a roll to that side. Friction at the tool (mu_t) adds at
// most mu_t times the normal impulse along the sliding, and no more than makes the surfaces
// stick (2/7 of the tangential speed, the sphere's effective mass at its rim).
//
// The impulse acts at h - r above the centre, so it also spins the sphere: r dw = 5/2 (h - r)/r
// dv. A spoon scooping low (h < r) gives back-spin. On the table the sphere first slides: the
// friction mu_s m g slows the centre and winds the spin up at 5/2 the rate, until the contact
// point stops slipping; the angular momentum about that point is kept, so the sphere then rolls
// at 5/7 (1 + (h - r)/r) of the speed the impulse gave it. Rolling, it slows at mu_r g (mu_r:
// the rolling resistance, the fruit's flattening under its weight over its radius): a firm
// cherry tomato rolls far, a soft strawberry hardly. A hand that goes on keeps the tip against
// the sphere (it is caught up with at once when e is small), pushing it ahead or, off-centre,
// sweeping it round the tip circle and off to the side; the sphere never overlaps the tool.
//
// The camera: a pinhole of focal length f looking down at the table at an elevation of 62-76
// degrees; 1/depth is linear in the image, falling by cot(elevation)/f per pixel towards the
// far side, which is the pose's perspective tilt. So a target pushed away from the lens shrinks
// (a disk on the table drawn through the homography is the size a sphere there would look).
// The tool lies along the finger, parallel to the optical axis: its image runs in from the corner
// only because it is held below and right of the lens, and over the table it points forward, to
// the far side, which the image shows as up. The hand pushes it that way, give or take 20 deg.
#include "contact.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fs::scenegen::detail {
namespace {

constexpr double kGravity = 9810.0 * kWorldPxPerMm;  // table px / s^2
constexpr int kSubsteps = 20;
constexpr double kDt = 1.0 / (kFps * kSubsteps);
const cv::Point2d kCentre((kWidth - 1) / 2.0, (kHeight - 1) / 2.0);

// The target's mechanics.
struct Ball {
  double r = 0;         // radius, table px
  double e = 0;         // restitution against the tool
  double mu_slide = 0;  // sliding friction on the table
  double mu_roll = 0;   // rolling resistance
  double mu_tool = 0;   // friction against the tool
};

// Fruit on wood: a firm tomato is springy and rolls well, a strawberry is soft and rolls badly,
// a rubber or foam ball (the paper's "foam cherry") bounces most.
Ball PickBall(Rng& rng, TargetLook& look) {
  Ball b;
  look.kind = rng.I(0, 2);
  double r_mm = 0;
  if (look.kind == 0) {
    r_mm = rng.U(10, 14);
    b.e = rng.U(0.3, 0.45);
    b.mu_roll = rng.U(0.008, 0.02);
    b.mu_slide = rng.U(0.3, 0.5);
    look.body = {rng.U(25, 45), rng.U(35, 60), rng.U(195, 230)};
  } else if (look.kind == 1) {
    r_mm = rng.U(11, 15);
    b.e = rng.U(0.1, 0.25);
    b.mu_roll = rng.U(0.04, 0.08);
    b.mu_slide = rng.U(0.4, 0.6);
    look.body = {rng.U(30, 55), rng.U(25, 45), rng.U(185, 225)};
  } else {
    r_mm = rng.U(8, 10);
    b.e = rng.U(0.4, 0.6);
    b.mu_roll = rng.U(0.005, 0.015);
    b.mu_slide = rng.U(0.3, 0.5);
    look.body = {rng.U(20, 40), rng.U(15, 35), rng.U(170, 215)};
  }
  b.mu_tool = rng.U(0.15, 0.3);
  b.r = r_mm * kWorldPxPerMm;
  look.radius = b.r;
  return b;
}

cv::Vec3d RandomUnit(Rng& rng) {
  const double z = rng.U(-1, 1), t = rng.U(0, 2 * kPi), q = std::sqrt(1 - z * z);
  return {q * std::cos(t), q * std::sin(t), z};
}

// The rotation by the vector `w` (axis times angle).
cv::Matx33d Rotation(const cv::Vec3d& w) {
  const double t = cv::norm(w);
  if (t < 1e-12) return cv::Matx33d::eye();
  const cv::Vec3d k = w / t;
  const cv::Matx33d kx(0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0);
  return cv::Matx33d::eye() + std::sin(t) * kx + (1 - std::cos(t)) * (kx * kx);
}

// The stem (on top, give or take 40 degrees), then seeds all over a strawberry or a few faint
// spots on a ball; a tomato shows its turning by the calyx alone.
void PickMarks(Rng& rng, TargetLook& look) {
  look.marks = {cv::Vec3d(0, 0, -1)};
  const int extra = look.kind == 1 ? 40 : look.kind == 2 ? 5 : 0;
  for (int k = 0; k < extra; ++k) look.marks.push_back(RandomUnit(rng));
  const cv::Vec3d axis = RandomUnit(rng);
  look.turn.assign(1, Rotation(axis * rng.U(0, 0.7)));
}

struct BallState {
  cv::Point2d p, v;
  cv::Point2d w;  // the spin as the ground speed it would roll at: r (omega x up)
  cv::Matx33d turn;
};

// One substep: the tool (its tip circle at c, moving at vt, `reach` from the sphere's centre at
// contact, the impulse `lever` above the centre) then the table. See the comment at the top.
void Step(const Ball& b, bool touches, cv::Point2d c, cv::Point2d vt, double reach, double lever,
          BallState& s) {
  const cv::Point2d d = s.p - c;
  const double dist = cv::norm(d);
  if (touches && dist < reach && dist > 1e-9) {
    const cv::Point2d n = d / dist;
    const cv::Point2d rel = vt - s.v;
    const double un = rel.dot(n);
    if (un > 0) {
      const double jn = (1 + b.e) * un;
      const cv::Point2d ut = rel - un * n;
      const double utn = cv::norm(ut);
      cv::Point2d dv = jn * n;
      if (utn > 1e-9) dv += ut / utn * std::min(b.mu_tool * jn, 2.0 / 7.0 * utn);
      s.v += dv;
      s.w += 2.5 * (lever / b.r) * (jn * n);
    }
    s.p = c + n * reach;
  }
  const cv::Point2d slip = s.v - s.w;
  const double slipping = cv::norm(slip);
  const double dv_slide = b.mu_slide * kGravity * kDt;
  if (slipping > 3.5 * dv_slide) {
    s.v -= slip / slipping * dv_slide;
    s.w += slip / slipping * (2.5 * dv_slide);
  } else {
    s.v -= slip * (2.0 / 7.0);  // the point of contact stops: rolling from here
    const double speed = cv::norm(s.v), dv_roll = b.mu_roll * kGravity * kDt;
    s.v = speed > dv_roll ? s.v * (1 - dv_roll / speed) : cv::Point2d(0, 0);
    s.w = s.v;
  }
  s.p += s.v * kDt;
  // Table axes x right, y down, z into the table: omega = up x w / r = (w.y, -w.x, 0) / r.
  s.turn = Rotation(cv::Vec3d(s.w.y, -s.w.x, 0) * (kDt / b.r)) * s.turn;
}

// The pose's image -> table map without its translation (c relative to the image centre), and
// its inverse.
cv::Point2d Linear(const Pose& p, cv::Point2d c) {
  const double k = p.s / (1 + p.ax * c.x + p.ay * c.y);
  const double cs = std::cos(p.theta), sn = std::sin(p.theta);
  return {k * (cs * c.x - sn * c.y), k * (sn * c.x + cs * c.y)};
}
cv::Point2d LinearInverse(const Pose& p, cv::Point2d m) {
  const double cs = std::cos(p.theta), sn = std::sin(p.theta);
  const cv::Point2d q((cs * m.x + sn * m.y) / p.s, (-sn * m.x + cs * m.y) / p.s);
  return q / (1 - p.ax * q.x - p.ay * q.y);
}

// Image direction from the angle off image-up (positive: to the right).
cv::Point2d Dir(double ang) { return {std::sin(ang), -std::cos(ang)}; }
double Angle(cv::Point2d d) { return std::atan2(d.x, -d.y); }
cv::Point2d Left(cv::Point2d d) { return {d.y, -d.x}; }  // image y is down

// The deflection angle of a roll: one that sends the target clearly to the image side the event
// names (|n.x| >= 0.45) when the tool moves along d, chosen at random among those of 40-75 deg.
double RollAngle(cv::Point2d d, bool left, Rng& rng) {
  const cv::Point2d side = left ? Left(d) : -Left(d);
  double lo = 1.3;
  for (double phi = 0.7; phi <= 1.3; phi += 0.01) {
    const double nx = std::cos(phi) * d.x + std::sin(phi) * side.x;
    if (left ? nx <= -0.45 : nx >= 0.45) {
      lo = phi;
      break;
    }
  }
  return rng.U(lo, 1.3);
}

// The approach, planned backwards from contact: the image path of the target's resting point.
// The last leg runs straight (a slight curve) at the target along `w_dir`; before it the hand
// wanders as guidance cues turn it, kept near the view and upstream of the tip. Speeds 2-12
// px/frame, varying; a hand that slows near the target eases down over its last frames.
std::vector<cv::Point2d> PlanApproach(Rng& rng, int t_c, cv::Point2d u_c, cv::Point2d w_dir,
                                      cv::Point2d c_img, double reach_img, double& speed_c) {
  const double v_base = rng.U(3, 12);
  const bool slows = rng.P(0.5);
  const int slow_len = rng.I(12, 40);
  const double v_end = slows ? std::max(2.0, v_base * rng.U(0.2, 0.55))
                             : std::clamp(v_base * rng.U(0.8, 1.15), 2.0, 12.0);
  const double wave_period = rng.U(25, 70), wave_phase = rng.U(0, 2 * kPi);
  auto speed = [&](int t) {
    const int k = t_c - t;
    double v = v_base;
    if (k < slow_len) {
      const double x = static_cast<double>(k) / slow_len;
      v = v_end + (v_base - v_end) * x * x * (3 - 2 * x);
    }
    return std::clamp(v * (1 + 0.2 * std::sin(2 * kPi * t / wave_period + wave_phase)), 2.0, 12.0);
  };
  std::vector<cv::Point2d> u(t_c + 1);
  u[t_c] = u_c;
  const int last_leg = rng.I(20, 50);
  const double curve = rng.U(-0.006, 0.006);
  const cv::Point2d ahead = -w_dir;  // where the target is from the tip before contact
  double ang = Angle(w_dir);
  int leg_left = last_leg;
  double turn_to = ang;
  for (int t = t_c; t >= 1; --t) {
    const int k = t_c - t;
    if (k < last_leg) {
      ang = Angle(w_dir) - curve * k;
    } else {
      if (--leg_left <= 0) {
        leg_left = rng.I(15, 45);
        turn_to = ang + rng.U(0.4, 1.6) * (rng.P(0.5) ? 1 : -1);
      }
      ang += (turn_to - ang) / 6;  // a turn takes the hand some 6 frames
    }
    cv::Point2d w = Dir(ang) * speed(t);
    cv::Point2d prev = u[t] - w;
    if (k >= last_leg) {
      // Stay near the view, and ahead of the tip (the hand has not reached the target yet).
      if (prev.x < -120 || prev.x > kWidth + 120) w.x = -w.x;
      if (prev.y < -120 || prev.y > kHeight + 120) w.y = -w.y;
      prev = u[t] - w;
      if ((prev - c_img).dot(ahead) < reach_img + 15) w -= 2 * w.dot(ahead) * ahead;
      prev = u[t] - w;
      ang = Angle(w);
      turn_to = ang;
    }
    u[t - 1] = prev;
  }
  speed_c = speed(t_c);
  return u;
}

}  // namespace

double TipDistanceMm(const Options& o) {
  if (o.event == ContactEvent::kNone) return 0;
  Rng rng(o.seed, 8);
  const bool near =
      o.range == ContactRange::kFromSeed ? rng.P(0.5) : o.range == ContactRange::kNear;
  const double near_mm = rng.U(62, 78), far_mm = rng.U(100, 140);
  return near ? near_mm : far_mm;
}

ContactPlan PlanContact(const Options& o, const ToolShape& tool,
                        const std::vector<cv::Point2d>& wobble) {
  Rng rng(o.seed, 7);
  ContactPlan plan;
  ContactInfo& info = plan.info;
  const int n = o.frames;
  info.event = o.event;
  info.range_mm = TipDistanceMm(o);
  const Ball ball = PickBall(rng, plan.look);
  PickMarks(rng, plan.look);
  info.radius_mm = ball.r / kWorldPxPerMm;

  // The camera's attitude (the comment at the top) and its scale at the tip.
  const double tilt = 1.0 / std::tan(rng.U(62, 76) * kPi / 180) / kFocalPx;
  const cv::Point2d far_side = Dir(rng.U(-0.25, 0.25));
  Pose pc;
  pc.ax = -tilt * far_side.x;
  pc.ay = -tilt * far_side.y;
  pc.theta = rng.U(-0.3, 0.3);
  const double s_tip = info.range_mm * kWorldPxPerMm / kFocalPx;
  pc.s = s_tip * (1 + pc.ax * (tool.tip.x - kCentre.x) + pc.ay * (tool.tip.y - kCentre.y));

  // The contact geometry: the tip's height, the tool's motion over the table (forward, give or
  // take 20 degrees), the offset that decides the event.
  const cv::Point2d c_img = tool.tip - tool.axis * tool.half_width;
  const double rho = tool.half_width * s_tip;
  const bool miss = o.event == ContactEvent::kMiss;
  const bool over = miss && rng.P(0.7);
  const double h = over ? rng.U(2.1, 2.6) : rng.U(0.25, 0.9);  // in radii
  const double r_h = h < 2 ? ball.r * std::sqrt(1 - (h - 1) * (h - 1)) : ball.r;
  const double reach = r_h + rho;
  const cv::Point2d d = Dir(std::clamp(Angle(far_side) + rng.U(-0.35, 0.35), -0.75, 0.75));
  double b = 0;
  if (o.event == ContactEvent::kBump) {
    b = reach * std::sin(rng.U(-0.18, 0.18));
  } else if (miss) {
    b = over ? reach * rng.U(-0.3, 0.3) : reach * rng.U(1.15, 1.4) * (rng.P(0.5) ? 1 : -1);
  } else {
    const bool left = o.event == ContactEvent::kRollLeft;
    b = reach * std::sin(RollAngle(d, left, rng)) * (left ? 1 : -1);
  }
  const double along = std::sqrt(std::max(0.0, reach * reach - b * b)) - 0.3;

  // Contact at 35-65 % of the clip; the after phase is the last 1-2 s.
  const int t_c = std::clamp(static_cast<int>(std::lround(n * rng.U(0.35, 0.65))), 1, n - 1);
  const int after = std::min(rng.I(30, 60), std::max(0, n - t_c - 10));
  const int t_end = std::max(std::min(n, t_c + 10), n - after);

  // Where the target's resting point is seen at contact, exactly (the pose's own map).
  const cv::Point2d c_rel = c_img + wobble[t_c] - kCentre;
  const cv::Point2d m_c = Linear(pc, c_rel);
  const cv::Point2d d_w = Linear(pc, c_rel + d) - m_c;
  const cv::Point2d dw = d_w / cv::norm(d_w);
  const cv::Point2d u_c = kCentre + LinearInverse(pc, m_c + dw * along + Left(dw) * b);
  double speed_c = 0;
  std::vector<cv::Point2d> u = PlanApproach(rng, t_c, u_c, -d, c_img, reach / s_tip, speed_c);
  info.speed_px = speed_c;
  u.resize(n);

  // The hand after contact: it reacts after 0.1-0.3 s; it stops (braking over 4-12 frames, then
  // only a tremor) or goes on, slowing to half its speed or not at all.
  info.hand_stops = !miss && rng.P(o.event == ContactEvent::kBump ? 0.75 : 0.55);
  const int react = rng.I(3, 9), brake = rng.I(4, 12);
  const double keep = rng.U(0.5, 1.0);
  const double tremor = rng.U(0.2, 0.6), t1 = rng.U(8, 20), t2 = rng.U(8, 20);
  const cv::Point2d w_c = -d * speed_c;
  auto hand = [&](int k) -> cv::Point2d {
    if (k <= react) return w_c;
    if (!info.hand_stops) return w_c * (1 - (1 - keep) * std::min(1.0, (k - react) / 10.0));
    const cv::Point2d shake(tremor * std::sin(2 * kPi * k / t1),
                            tremor * std::cos(2 * kPi * k / t2));
    const double x = std::min(1.0, static_cast<double>(k - react) / brake);
    return w_c * (1 - x) + shake * x;
  };
  for (int t = t_c + 1; t < t_end; ++t) u[t] = u[t - 1] + hand(t - t_c);

  // Poses from the path: the target's resting point is seen at u[t]. Before contact the hand
  // comes down to the table (the scale shrinks to the tip's) and the camera rolls slowly.
  const double descent = rng.U(0, 0.25), roll_rate = rng.U(-0.0015, 0.0015);
  const cv::Point2d rest(kTableW / 2.0 + rng.U(-250, 250), kTableH / 2.0 + rng.U(-200, 200));
  plan.poses.assign(n, pc);
  auto pose_at = [&](int t) {
    Pose p = pc;
    const double x = t < t_c ? static_cast<double>(t_c - t) / t_c : 0.0;
    p.s = pc.s * (1 + descent * x * x);
    p.theta = pc.theta + roll_rate * (t - t_c);
    const cv::Point2d m = Linear(p, u[t] - kCentre);
    p.x = rest.x - m.x;
    p.y = rest.y - m.y;
    return p;
  };

  // The physics, frame by frame (kSubsteps each), the tool's tip circle where it is drawn.
  BallState s{rest, {0, 0}, {0, 0}, plan.look.turn[0]};
  info.target_world.assign(n, rest);
  info.tip_world.assign(n, rest);
  info.axis_world.assign(n, {0, 0});
  plan.look.turn.assign(n, s.turn);
  const bool touches = h < 2;
  auto tool_centre = [&](int t) { return Apply(PoseToWorld(plan.poses[t]), c_img + wobble[t]); };
  auto simulate = [&](int from, int to) {
    for (int t = from; t < to; ++t) {
      plan.poses[t] = pose_at(t);
      const cv::Matx33d h_t = PoseToWorld(plan.poses[t]);
      info.tip_world[t] = Apply(h_t, tool.tip + wobble[t]);
      const cv::Point2d ax = Apply(h_t, tool.tip + wobble[t] + far_side) - info.tip_world[t];
      info.axis_world[t] = ax / cv::norm(ax);
      if (t > 0) {
        const cv::Point2d c0 = tool_centre(t - 1), c1 = tool_centre(t);
        for (int k = 1; k <= kSubsteps; ++k) {
          const double x = static_cast<double>(k) / kSubsteps;
          Step(ball, touches, c0 + (c1 - c0) * x, (c1 - c0) * kFps, reach, (h - 1) * ball.r, s);
        }
      }
      info.target_world[t] = s.p;
      plan.look.turn[t] = s.turn;
    }
  };
  simulate(0, t_end);

  // The after phase: the hand moves on at 1-3 px/frame, away from the target (the user has felt
  // or been told what happened), easing in over 8 frames.
  if (t_end < n) {
    const cv::Point2d seen = LinearInverse(
        plan.poses[t_end - 1], s.p - cv::Point2d(plan.poses[t_end - 1].x, plan.poses[t_end - 1].y));
    cv::Point2d w_after = Dir(rng.U(-kPi, kPi)) * rng.U(1, 3);
    if (w_after.dot(kCentre + seen - tool.tip) < 0) w_after = -w_after;
    const cv::Point2d w_from = u[t_end - 1] - u[std::max(0, t_end - 2)];
    for (int t = t_end; t < n; ++t) {
      const double x = std::min(1.0, (t - t_end + 1) / 8.0);
      u[t] = u[t - 1] + w_from * (1 - x) + w_after * x;
    }
    simulate(t_end, n);
  }

  // The event begins where the tool first moves the target; a miss, where the tip passes it.
  info.event_frame = t_c;
  for (int t = miss ? t_c : 1; t < t_end - 10; ++t) {
    const bool passed = (rest - info.tip_world[t]).dot(dw) <= 0;
    if (miss ? passed : cv::norm(info.target_world[t] - rest) > 0.05) {
      info.event_frame = t;
      break;
    }
  }
  info.end_frame = std::max(t_end, std::min(n, info.event_frame + 10));
  return plan;
}

void DrawTarget(const ContactPlan& plan, int i, const cv::Matx33d& to_world, TargetLayers& out) {
  const TargetLook& look = plan.look;
  const double r = look.radius;
  const int half = static_cast<int>(std::ceil(1.7 * r)) + 4;
  const cv::Point2d at = plan.info.target_world[i];
  const cv::Point2d origin(at.x - half, at.y - half);
  const cv::Size size(2 * half + 1, 2 * half + 1);
  const cv::Point2d c(half, half);
  // Shaded by a light from the upper left and above, with its specular highlight.
  const cv::Vec3d light = cv::normalize(cv::Vec3d(-0.4, -0.5, -0.77));
  const cv::Vec3d halfway = cv::normalize(light + cv::Vec3d(0, 0, -1));
  cv::Mat colour(size, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat alpha(size, CV_32F, cv::Scalar(0));
  cv::Mat body(size, CV_8U, cv::Scalar(0));
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const double dx = (x - c.x) / r, dy = (y - c.y) / r, rr = dx * dx + dy * dy;
      const double dist = std::sqrt(rr) * r;
      alpha.at<float>(y, x) = static_cast<float>(std::clamp(r + 0.5 - dist, 0.0, 1.0));
      if (rr > 1) continue;
      body.at<uchar>(y, x) = 255;
      const cv::Vec3d nrm(dx, dy, -std::sqrt(1 - rr));
      const double k = 0.35 + 0.75 * std::max(0.0, nrm.dot(light));
      const double spec = 0.8 * std::pow(std::max(0.0, nrm.dot(halfway)), 40);
      cv::Vec3b& px = colour.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch)
        px[ch] = cv::saturate_cast<uchar>(look.body[ch] * k + 240 * spec);
    }
  }
  // The marks that face up (z into the table is down), where they are seen from above.
  const cv::Matx33d& turn = look.turn[i];
  for (size_t k = 0; k < look.marks.size(); ++k) {
    const cv::Vec3d q = turn * look.marks[k];
    if (q[2] > -0.15) continue;
    const cv::Point2d p = c + cv::Point2d(q[0], q[1]) * r;
    if (k == 0 && look.kind != 2) {
      // The calyx: sepals round the stem, foreshortened as the stem tilts away.
      const int sepals = look.kind == 0 ? 5 : 7;
      const double len = r * (look.kind == 0 ? 0.35 : 0.5) * std::max(0.3, -q[2]);
      for (int l = 0; l < sepals; ++l) {
        const cv::Point2d tip = p + Dir(2 * kPi * l / sepals) * len;
        cv::line(colour, p, tip, cv::Scalar(40, 130, 55), std::max(2, static_cast<int>(r * 0.1)),
                 cv::LINE_AA);
      }
      cv::circle(colour, p, std::max(2, static_cast<int>(r * 0.07)), cv::Scalar(35, 90, 60),
                 cv::FILLED, cv::LINE_AA);
    } else if (k > 0) {
      const cv::Scalar seed =
          look.kind == 1 ? cv::Scalar(70, 180, 225)
                         : cv::Scalar(look.body[0] * 0.6, look.body[1] * 0.6, look.body[2] * 0.6);
      cv::circle(colour, p, std::max(1, static_cast<int>(r * (look.kind == 1 ? 0.05 : 0.12))), seed,
                 cv::FILLED, cv::LINE_AA);
    }
  }
  colour.setTo(cv::Scalar(0, 0, 0), alpha == 0);
  // Its shadow, cast to the lower right and soft.
  cv::Mat shade(size, CV_8U, cv::Scalar(0));
  FillPolys(shade, {Ellipse(c + cv::Point2d(0.25 * r, 0.3 * r), r, 0.9 * r, 0.6)}, cv::Scalar(255));
  cv::GaussianBlur(shade, shade, cv::Size(0, 0), 0.35 * r);
  cv::Mat shadow;
  shade.convertTo(shadow, CV_32F, 0.45 / 255.0);
  // Into the image: image -> table -> sprite.
  const cv::Matx33d to_sprite = cv::Matx33d(1, 0, -origin.x, 0, 1, -origin.y, 0, 0, 1) * to_world;
  const cv::Size image(kWidth, kHeight);
  const int flags = cv::INTER_LINEAR | cv::WARP_INVERSE_MAP;
  cv::warpPerspective(colour, out.colour, to_sprite, image, flags, cv::BORDER_CONSTANT);
  cv::warpPerspective(alpha, out.alpha, to_sprite, image, flags, cv::BORDER_CONSTANT);
  cv::warpPerspective(shadow, out.shadow, to_sprite, image, flags, cv::BORDER_CONSTANT);
  cv::warpPerspective(body, out.body, to_sprite, image, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT);
}

}  // namespace fs::scenegen::detail
