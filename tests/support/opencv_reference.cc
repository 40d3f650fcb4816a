#include "opencv_reference.h"

#include <opencv2/imgproc.hpp>
#include <vector>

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
  mask.convertTo(stationary_, CV_8U);
  const cv::Mat& mask8 = stationary_;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {k_, k_});
  cv::Mat eroded;
  cv::erode(mask8, eroded, kernel);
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
    const double d =
        (p.x - corner.x) * double(p.x - corner.x) + (p.y - corner.y) * double(p.y - corner.y);
    if (d > far) {
      far = d;
      out.tip = p;
    }
  }
  out.found = true;
  out.area = best_area;
  return out;
}

int OpenCvToolDetector::MovingBlocks(int block) const {
  int moving = 0;
  for (int y = 0; y < stationary_.rows; y += block) {
    for (int x = 0; x < stationary_.cols; x += block) {
      const cv::Rect tile = cv::Rect(x, y, block, block) & cv::Rect({}, stationary_.size());
      const int still = cv::countNonZero(stationary_(tile));
      if (2 * (tile.area() - still) > tile.area()) ++moving;
    }
  }
  return moving;
}

OpenCvTarget OpenCvTargetCentroid(const cv::Mat& i420, cv::Scalar low, cv::Scalar high) {
  const int w = i420.cols;
  const int h = i420.rows * 2 / 3;
  const cv::Mat y = i420(cv::Rect(0, 0, w, h));
  const cv::Mat u(h / 2, w / 2, CV_8U, const_cast<uint8_t*>(i420.ptr(h)));
  const cv::Mat v(h / 2, w / 2, CV_8U, const_cast<uint8_t*>(i420.ptr(h)) + (w / 2) * (h / 2));
  cv::Mat y_small, pass, pass_u, pass_v;
  cv::resize(y, y_small, {w / 2, h / 2}, 0, 0, cv::INTER_NEAREST);
  cv::inRange(y_small, low[0], high[0], pass);
  cv::inRange(u, low[1], high[1], pass_u);
  cv::inRange(v, low[2], high[2], pass_v);
  cv::bitwise_and(pass, pass_u, pass);
  cv::bitwise_and(pass, pass_v, pass);
  cv::Mat per_column, per_row;  // sums of 255s
  cv::reduce(pass, per_column, 0, cv::REDUCE_SUM, CV_32S);
  cv::reduce(pass, per_row, 1, cv::REDUCE_SUM, CV_32S);
  OpenCvTarget t;
  double sx = 0, sy = 0;
  for (int x = 0; x < per_column.cols; ++x) {
    t.area += per_column.at<int>(0, x);
    sx += static_cast<double>(x) * per_column.at<int>(0, x);
  }
  for (int r = 0; r < per_row.rows; ++r) sy += static_cast<double>(r) * per_row.at<int>(r, 0);
  if (t.area > 0) {
    t.cx = sx / t.area;
    t.cy = sy / t.area;
  }
  t.area /= 255;
  return t;
}

}  // namespace fs::testing
