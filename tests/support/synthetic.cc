#include "synthetic.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "test_images.h"

namespace fs::testing {

std::vector<cv::Mat> MakeScene(const SceneSpec& spec) {
  cv::Mat world;
  if (spec.plain) {
    world = cv::Mat(spec.size.height * 3, spec.size.width * 3, CV_8UC3, cv::Scalar(150, 160, 170));
  } else {
    world = LoadRealBgr(RealPhotoPaths().front(), {spec.size.width * 3, spec.size.height * 3});
  }
  if (spec.world_grey >= 0) {
    const double mean = cv::mean(world)[0];
    world.convertTo(world, CV_8UC3, spec.world_contrast,
                    spec.world_grey - spec.world_contrast * mean);
  }
  cv::RNG rng(11);
  std::vector<cv::Mat> frames;
  cv::Point2d pos(spec.size.width, spec.size.height);
  if (spec.target) {
    cv::circle(world, cv::Point(pos) + spec.target_at, 25, {40, 40, 200}, cv::FILLED);
  }
  double angle = 0.3;
  for (int f = 0; f < spec.frames; ++f) {
    if (spec.stop_after < 0 || f < spec.stop_after) {
      angle += 0.21;
      pos += cv::Point2d(spec.speed_px * std::cos(angle), spec.speed_px * std::sin(1.3 * angle));
    }
    const cv::Rect view(static_cast<int>(pos.x), static_cast<int>(pos.y), spec.size.width,
                        spec.size.height);
    cv::Mat frame = world(view).clone();
    if (spec.tool) {
      const cv::Point corner(spec.size.width + 10, spec.size.height + 10);
      cv::line(frame, corner, spec.tip + cv::Point(14, 14), {205, 205, 205}, 26, cv::LINE_AA);
      cv::circle(frame, spec.tip + cv::Point(14, 14), 20, spec.bowl_bgr, cv::FILLED, cv::LINE_AA);
    }
    cv::Mat noise(frame.size(), CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2);
    cv::add(frame, noise, frame, cv::noArray(), CV_8UC3);
    frames.push_back(frame);
  }
  return frames;
}

}  // namespace fs::testing
