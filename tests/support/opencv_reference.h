// The plain OpenCV implementation of design §2 steps 1-5, written the obvious way (cv::Mat
// temporaries, absdiff, threshold, erode/dilate, findContours). It is the benchmark's reference
// and a whole-pipeline oracle for the tests; it is not used by the runtime.
#pragma once

#include <deque>
#include <opencv2/core.hpp>

namespace fs::testing {

struct OpenCvTool {
  bool found = false;
  cv::Point tip{-1, -1};
  double area = 0;  // contour area of the largest contour
};

class OpenCvToolDetector {
 public:
  OpenCvToolDetector(int n, int h, int k, bool right_hand)
      : n_(n), h_(h), k_(k), right_(right_hand) {}

  // Steps 1-5 on one grey frame. Reports nothing until the window holds n frames.
  OpenCvTool Process(const cv::Mat& gray);

  const cv::Mat& last_mask() const { return opened_; }
  // Seed 000's block test on the last stationary mask (before opening), the OpenCV way.
  int MovingBlocks(int block) const;

 private:
  int n_, h_, k_;
  bool right_;
  std::deque<cv::Mat> frames_;
  cv::Mat sum_;  // CV_32F running sum
  cv::Mat stationary_;
  cv::Mat opened_;
};

// The colour target step the lean OpenCV way on an I420 frame, on the chroma grid: luma
// subsampled (nearest), each plane thresholded with inRange, the three masks ANDed, then the
// area and centroid from row and column sums (cv::reduce). It does the paper's step (one
// centroid of every matching pixel); vision/target.h does more for its time: it cuts the mask
// into pieces, leaves out the held tool's, groups and follows the target, and sums quadrants.
struct OpenCvTarget {
  double area = 0;  // chroma-grid pixels
  double cx = 0;    // centroid, chroma-grid coordinates
  double cy = 0;
};
OpenCvTarget OpenCvTargetCentroid(const cv::Mat& i420, cv::Scalar low, cv::Scalar high);

}  // namespace fs::testing
