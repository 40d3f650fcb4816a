// Real photos through OpenCV imgcodecs (host builds; real_photos_libjpeg.cc where there is none).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test_images.h"

namespace fs::testing {

cv::Mat LoadRealGray(const std::string& path, cv::Size size) {
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(img.empty()) << "cannot read " << path;
  if (!img.empty() && size.area() > 0) cv::resize(img, img, size, 0, 0, cv::INTER_AREA);
  return img;
}

cv::Mat LoadRealBgr(const std::string& path, cv::Size size) {
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << "cannot read " << path;
  if (!img.empty() && size.area() > 0) cv::resize(img, img, size, 0, 0, cv::INTER_AREA);
  return img;
}

}  // namespace fs::testing
