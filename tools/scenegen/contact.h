// Private to tools/scenegen: the contact-event model (README.md "Contact events"). The camera
// path of an approach to the target, the physics of a spoon or fork tip meeting a small sphere
// on the table, and the sphere drawn as it turns. Host only; allocates.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "fs/scenegen/scenegen.h"
#include "scene_parts.h"

namespace fs::scenegen::detail {

// The camera's focal length in image px: 100 degrees across the 640 px width, a wide ring lens.
inline constexpr double kFocalPx = 268.0;
// The tool outline BuildTool draws is the size of a teaspoon whose tip is this far from the lens;
// nearer tips draw the head larger by kToolOutlineMm / distance.
inline constexpr double kToolOutlineMm = 120.0;

// The tool tip's distance from the lens for the clip's range (from the seed unless given), mm;
// 0 for clips without an event.
double TipDistanceMm(const Options& o);

// The tool as drawn at rest, image px: the tip, its unit pointing direction (entry to tip), and
// the half-width of its head (the spoon's bowl, the fork's tines).
struct ToolShape {
  cv::Point2d tip, axis;
  double half_width = 0;
};

// The target's looks and its orientation per frame.
struct TargetLook {
  int kind = 0;       // 0 cherry tomato, 1 round strawberry, 2 red ball
  double radius = 0;  // table px
  cv::Vec3d body;     // BGR
  // Marks on the surface (unit vectors in the ball's own axes): the stem first, then seeds or
  // spots; drawn where they face up, so the ball is seen to roll.
  std::vector<cv::Vec3d> marks;
  std::vector<cv::Matx33d> turn;  // per frame: the ball's axes -> table axes (x, y, z down)
};

struct ContactPlan {
  std::vector<Pose> poses;
  TargetLook look;
  ContactInfo info;
};

// Plans the camera path, the contact and the target's motion. `wobble` is the tool's grip wobble
// per frame (the tool is where it is drawn).
ContactPlan PlanContact(const Options& o, const ToolShape& tool,
                        const std::vector<cv::Point2d>& wobble);

// The target in frame i, image-sized: colour (8UC3), alpha (32F), the body mask (8U, nearest
// neighbour) and its shadow on the table (32F, the fraction of light taken). `to_world` is the
// frame's image -> table map.
struct TargetLayers {
  cv::Mat colour, alpha, body, shadow;
};
void DrawTarget(const ContactPlan& plan, int i, const cv::Matx33d& to_world, TargetLayers& out);

}  // namespace fs::scenegen::detail
