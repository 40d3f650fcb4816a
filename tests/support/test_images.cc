#include "test_images.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

namespace fs::testing {

std::vector<std::string> RealPhotoPaths() {
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  std::vector<std::string> paths;
  for (const char* name : {"left01.jpg", "left04.jpg", "left08.jpg", "left12.jpg", "right05.jpg"}) {
    if (std::filesystem::exists(dir + name)) paths.push_back(dir + name);
  }
  EXPECT_FALSE(paths.empty()) << "no real photos in " << dir
                              << ": install opencv-doc (tools/dev deps)";
  return paths;
}

cv::Mat RandomGray(cv::RNG& rng, cv::Size size) {
  cv::Mat m(size, CV_8U);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

cv::Mat RandomBinary(cv::RNG& rng, cv::Size size, double noise_density) {
  cv::Mat noise(size, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat m = noise < noise_density;  // 0/255
  const int shapes = rng.uniform(3, 20);
  for (int i = 0; i < shapes; ++i) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    if (rng.uniform(0, 2) == 0) {
      cv::rectangle(m, c, c + cv::Point(rng.uniform(1, 120), rng.uniform(1, 90)),
                    rng.uniform(0, 4) == 0 ? 0 : 255, cv::FILLED);
    } else {
      cv::circle(m, c, rng.uniform(1, 60), rng.uniform(0, 4) == 0 ? 0 : 255, cv::FILLED);
    }
  }
  return m / 255;
}

OwnedBits::OwnedBits(int width, int height)
    : words(static_cast<size_t>(vision::BitImage::WordsPerRow(width)) * height, 0),
      image{words.data(), width, height, vision::BitImage::WordsPerRow(width)} {}

OwnedBits Pack(const cv::Mat& binary) {
  OwnedBits bits(binary.cols, binary.rows);
  for (int y = 0; y < binary.rows; ++y) {
    for (int x = 0; x < binary.cols; ++x) {
      if (binary.at<uint8_t>(y, x)) bits.image.Row(y)[x >> 6] |= uint64_t{1} << (x & 63);
    }
  }
  return bits;
}

cv::Mat Unpack(const vision::BitImage& bits) {
  cv::Mat m(bits.height, bits.width, CV_8U);
  for (int y = 0; y < bits.height; ++y) {
    for (int x = 0; x < bits.width; ++x) m.at<uint8_t>(y, x) = bits.Get(x, y) ? 1 : 0;
  }
  return m;
}

I420Frame ToI420(const cv::Mat& bgr) {
  I420Frame f;
  cv::cvtColor(bgr, f.yuv, cv::COLOR_BGR2YUV_I420);
  const int w = bgr.cols;
  const int h = bgr.rows;
  const uint8_t* base = f.yuv.data;
  f.view.y = {base, w, h, w};
  f.view.u = base + static_cast<size_t>(w) * h;
  f.view.v = f.view.u + static_cast<size_t>(w / 2) * (h / 2);
  f.view.chroma_stride = w / 2;
  f.view.chroma_step = 1;
  return f;
}

}  // namespace fs::testing
