// Helpers shared by the tests: views over cv::Mat, packed masks, real photos, random images.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "fs/vision/image.h"

namespace fs::testing {

// Real photos shipped by Debian's opencv-doc (checkerboards on a desk, taken with a camera).
std::vector<std::string> RealPhotoPaths();
// Loads a real photo as 8-bit grey, resized to `size` when given. Fails the test if missing.
cv::Mat LoadRealGray(const std::string& path, cv::Size size = {});
cv::Mat LoadRealBgr(const std::string& path, cv::Size size = {});

cv::Mat RandomGray(cv::RNG& rng, cv::Size size);
// Random blobs: a binary (0/1) image of rectangles and discs on a noisy field.
cv::Mat RandomBinary(cv::RNG& rng, cv::Size size, double noise_density);

inline vision::ImageView View(const cv::Mat& m) {
  return {m.data, m.cols, m.rows, static_cast<int>(m.step[0])};
}

// Owns a packed bit image for a test.
struct OwnedBits {
  std::vector<uint64_t> words;
  vision::BitImage image;
  OwnedBits(int width, int height);
};
// 0/non-zero bytes to bits and back (out is 0/1 CV_8U).
OwnedBits Pack(const cv::Mat& binary);
cv::Mat Unpack(const vision::BitImage& bits);

// BGR to planar I420 with OpenCV, and a YuvView over it.
struct I420Frame {
  cv::Mat yuv;  // (h * 3 / 2) x w, CV_8U
  vision::YuvView view;
};
I420Frame ToI420(const cv::Mat& bgr);

}  // namespace fs::testing
