#include "opencv_reference.h"

#include <vector>

#include <opencv2/imgproc.hpp>

namespace fs::testing {

OpenCvTool OpenCvToolDetector::Process(const cv::Mat& gray) {
  if (sum_.empty()) sum_ = cv::Mat::zeros(gray.size(), CV_32F);
  frames_.push_back(gray.clone());
  cv::accumulate(gray, sum_);
  if (static_cast<int>(frames_.size()) > n_) {
    cv::Mat old;
    frames_.front().convertTo(old, CV_32F);
    sum_ -= old;
    frames_.pop_front();
  }
  OpenCvTool out;
  if (static_cast<int>(frames_.size()) < n_) return out;

  cv::Mat mean = sum_ / static_cast<double>(n_);
  cv::Mat current;
  gray.convertTo(current, CV_32F);
  cv::Mat diff;
  cv::absdiff(current, mean, diff);
  cv::Mat mask;
  cv::threshold(diff, mask, h_, 255, cv::THRESH_BINARY_INV);  // 255 where |I - M| <= h
  mask.convertTo(mask, CV_8U);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {k_, k_});
  cv::Mat eroded;
  cv::erode(mask, eroded, kernel);
  cv::dilate(eroded, opened_, kernel);

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(opened_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  int best = -1;
  double best_area = -1;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best_area) {
      best_area = a;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) return out;
  const cv::Point corner(right_ ? gray.cols - 1 : 0, gray.rows - 1);
  double far = -1;
  for (const cv::Point& p : contours[best]) {
    const double d = (p.x - corner.x) * double(p.x - corner.x) + (p.y - corner.y) * double(p.y - corner.y);
    if (d > far) {
      far = d;
      out.tip = p;
    }
  }
  out.found = true;
  out.area = best_area;
  return out;
}

}  // namespace fs::testing
