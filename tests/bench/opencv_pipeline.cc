// fs_opencv_pipeline: the plain one-thread OpenCV version of the bench's per-frame vision work
// as a whole program, so that the whole-program ratio can be timed from outside both it and
// `fingersight bench --preload --repeat N` (tools/perf/whole_program.sh).
//
//   fs_opencv_pipeline --video CLIP [--repeat N]
//
// Like the bench: the clip is decoded once into memory as I420 (decode time is outside the
// passes), then each pass starts from an empty window and runs, on every frame, the steps of
// BM_OpenCv_Pipeline (tests/bench/vision_bench.cc): the tool (mean window, stationary mask,
// opening, largest contour, farthest point), the block motion test, the colour target. The
// grey image is the I420 frame's luma, as ours takes it. The parameters are the defaults
// `fingersight bench` runs with (firmware::Config{}). Prints the frames processed.
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fs/firmware/config.h"
#include "support/opencv_reference.h"

namespace {

int Run(const std::string& video, int repeat) {
  // One thread, as ours runs (and as the Google Benchmark pins it).
  cv::setNumThreads(1);
  cv::VideoCapture capture(video);
  if (!capture.isOpened()) {
    std::fprintf(stderr, "fs_opencv_pipeline: cannot open %s (is it a video file?)\n",
                 video.c_str());
    return 1;
  }
  std::vector<cv::Mat> i420;
  for (cv::Mat bgr; capture.read(bgr);) {
    cv::Mat yuv;
    cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV_I420);
    i420.push_back(yuv);
  }
  if (i420.empty()) {
    std::fprintf(stderr, "fs_opencv_pipeline: no frame decoded from %s\n", video.c_str());
    return 1;
  }
  const int w = i420[0].cols;
  const int h = i420[0].rows * 2 / 3;

  const fs::firmware::Config config;
  const fs::vision::ToolParams& tool = config.vision.tool;
  const fs::vision::TargetParams& t = config.vision.target;
  const cv::Scalar low(t.y_min, t.u_min, t.v_min);
  const cv::Scalar high(t.y_max, t.u_max, t.v_max);
  long long processed = 0;
  int found = 0;
  int targets = 0;
  long long checksum = 0;  // uses every result, so none of the work can be left out
  for (int pass = 0; pass < repeat; ++pass) {
    fs::testing::OpenCvToolDetector detector(tool.n, tool.h, tool.k, tool.hand == fs::Hand::kRight);
    for (const cv::Mat& frame : i420) {
      const fs::testing::OpenCvTool r = detector.Process(frame(cv::Rect(0, 0, w, h)));
      const int moving = detector.MovingBlocks(tool.block);
      const fs::testing::OpenCvTarget target = fs::testing::OpenCvTargetCentroid(frame, low, high);
      found += r.found;
      targets += target.area > 0;
      checksum += r.tip.x + r.tip.y + moving + static_cast<long long>(target.cx + target.cy);
      ++processed;
    }
  }
  std::printf("frames processed %lld (%d x %zu frames, %dx%d); tool on %d, target on %d, "
              "checksum %lld\n",
              processed, repeat, i420.size(), w, h, found, targets, checksum);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string video;
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--video" && i + 1 < argc) {
      video = argv[++i];
    } else if (arg == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else {
      video.clear();
      break;
    }
  }
  if (video.empty() || repeat < 1) {
    std::fprintf(stderr, "usage: fs_opencv_pipeline --video CLIP [--repeat N >= 1]\n");
    return 2;
  }
  return Run(video, repeat);
}
