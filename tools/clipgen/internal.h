// What the clip generator's files share (private to tools/clipgen): the numbers every part is
// designed around, small maths, the seeded random streams and smooth motion as sums of sinusoids.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>

#include "fs/clipgen/clipgen.h"

namespace fs::clipgen::internal {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180;

// Focal length for a 60-degree horizontal field of view, as a fraction of the width.
inline constexpr double kFocalPerWidth = 0.866;

// The desk texture, in desk pixels.
inline constexpr int kWorldWidth = 2400;
inline constexpr int kWorldHeight = 1800;

// Contact and demo clips: a target, an approach and an event.
inline bool IsContact(ClipType type) {
  return type == ClipType::kContactMiss || type == ClipType::kContactBump ||
         type == ClipType::kContactRollLeft || type == ClipType::kContactRollRight ||
         type == ClipType::kDemo;
}

inline double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
inline double Smoothstep(double x) {
  const double s = Clamp01(x);
  return s * s * (3 - 2 * s);
}
inline double Lerp(double a, double b, double w) { return a + (b - a) * w; }
inline cv::Point2d Lerp(cv::Point2d a, cv::Point2d b, double w) { return a + (b - a) * w; }
inline double Norm(cv::Point2d p) { return std::hypot(p.x, p.y); }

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

inline cv::RNG MakeRng(uint32_t seed, Stream stream) {
  const uint64_t state =
      (uint64_t{seed} << 24) ^ (static_cast<uint64_t>(stream) * 0x9E3779B97F4A7C15ull);
  return cv::RNG(state);
}

inline double Uniform(cv::RNG& rng, double lo, double hi) { return rng.uniform(lo, hi); }

// Smooth motion: sums of a few sinusoids with seeded frequencies and phases.
struct Wave {
  double amp = 0;
  double freq = 0;  // Hz
  double phase = 0;
};
using Waves = std::array<Wave, 3>;

inline double Eval(const Waves& waves, double t) {
  double sum = 0;
  for (const Wave& w : waves) sum += w.amp * std::sin(2 * kPi * w.freq * t + w.phase);
  return sum;
}

// Mean square of the derivative of a sum of sinusoids with distinct frequencies.
inline double MeanSquareRate(const Waves& waves) {
  double sum = 0;
  for (const Wave& w : waves) sum += 0.5 * std::pow(2 * kPi * w.freq * w.amp, 2);
  return sum;
}

// Octave-spaced bands from [f_lo, f_hi] Hz up, amplitudes amp * weights.
inline Waves MakeWaves(cv::RNG& rng, double amp, std::array<double, 3> weights, double f_lo,
                       double f_hi) {
  Waves waves;
  for (int i = 0; i < 3; ++i) {
    // Octave-spaced bands so the terms do not beat into long pauses.
    const double lo = f_lo * std::pow(2.0, i);
    const double hi = f_hi * std::pow(2.0, i);
    waves[i] = {amp * weights[i], Uniform(rng, lo, hi), Uniform(rng, 0, 2 * kPi)};
  }
  return waves;
}

}  // namespace fs::clipgen::internal
