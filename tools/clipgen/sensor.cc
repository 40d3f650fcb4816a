// Optics and sensor: what the sharp scene becomes in the recorded frame.
#include "sensor.h"

#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace fs::clipgen::internal {

Sensor::Sensor(const ClipSpec& spec) {
  const cv::Size size(spec.width, spec.height);
  // Vignetting: a cheap lens loses ~22 % toward the corners.
  vignette_.create(size, CV_32F);
  const double half_diag2 = (size.width * size.width + size.height * size.height) / 4.0;
  for (int y = 0; y < size.height; ++y) {
    float* v = vignette_.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const double dx = x - (size.width - 1) * 0.5, dy = y - (size.height - 1) * 0.5;
      const double r2 = (dx * dx + dy * dy) / half_diag2;
      v[x] = static_cast<float>(1 - 0.18 * r2 - 0.04 * r2 * r2);
    }
  }

  cv::RNG exposure_rng = MakeRng(spec.seed, Stream::kExposure);
  light_gain_ = spec.light == Light::kDim ? 0.55 : spec.light == Light::kBright ? 1.3 : 1.0;
  noise_sigma_ = spec.light == Light::kDim ? 3.5 : spec.light == Light::kBright ? 2.5 : 3.0;
  lens_sigma_ = Uniform(exposure_rng, 0.8, 1.2);
  // Auto-exposure hunting: 0.93..1.07 over seconds (two terms; the third is unused).
  exposure_[0] = {0.045, 1 / Uniform(exposure_rng, 6, 9), Uniform(exposure_rng, 0, 2 * kPi)};
  exposure_[1] = {0.02, 1 / Uniform(exposure_rng, 2.5, 4), Uniform(exposure_rng, 0, 2 * kPi)};

  // Sensor noise: a bank of seeded Gaussian samples, two frames long, read from a random
  // offset each frame: fresh noise every frame at no per-frame cost.
  cv::RNG noise_seed = MakeRng(spec.seed, Stream::kNoise);
  noise_bank_.create(1, 2 * size.area() * 3, CV_8S);
  noise_seed.fill(noise_bank_, cv::RNG::NORMAL, 0.0, noise_sigma_);  // rounded, saturated
  noise_rng_ = MakeRng(spec.seed, Stream::kNoiseOffsets);
}

void Sensor::Capture(double t, const cv::Mat& scene, cv::Mat& bgr) {
  // A 5x5 kernel holds the 0.8-1.2 px lens blur and is cheaper than the automatic size.
  cv::GaussianBlur(scene, blurred_, cv::Size(5, 5), lens_sigma_);
  Expose(t, blurred_, bgr);
}

// Vignetting, exposure and light gain, Gaussian noise, 8-bit clipping.
void Sensor::Expose(double t, const cv::Mat& src, cv::Mat& dst) {
  const float gain = static_cast<float>(light_gain_ * (1 + Eval(exposure_, t)));
  const int frame_len = static_cast<int>(src.total() * 3);
  const int8_t* noise =
      noise_bank_.ptr<int8_t>() + noise_rng_.uniform(0, noise_bank_.cols - frame_len);
  dst.create(src.size(), CV_8UC3);
  for (int y = 0; y < src.rows; ++y) {
    const uchar* s = src.ptr<uchar>(y);
    const float* v = vignette_.ptr<float>(y);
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

}  // namespace fs::clipgen::internal
