// The camera's optics and sensor (private to tools/clipgen): lens blur, vignetting, exposure
// drift, the light level and Gaussian noise.
#pragma once

#include <opencv2/core.hpp>

#include "internal.h"

namespace fs::clipgen::internal {

class Sensor {
 public:
  // Draws from the kExposure, kNoise and kNoiseOffsets streams.
  explicit Sensor(const ClipSpec& spec);

  // The frame the camera records at time t of the sharp scene (BGR, the frame size): lens blur,
  // vignetting, exposure and light gain, noise, 8-bit clipping. Fresh noise on every call.
  void Capture(double t, const cv::Mat& scene, cv::Mat& bgr);

 private:
  void Expose(double t, const cv::Mat& src, cv::Mat& dst);

  cv::Mat vignette_;  // CV_32F gain per pixel
  Waves exposure_;
  double light_gain_ = 1, noise_sigma_ = 3, lens_sigma_ = 1;
  cv::Mat noise_bank_;  // CV_8S, one row
  cv::RNG noise_rng_;
  cv::Mat blurred_;
};

}  // namespace fs::clipgen::internal
