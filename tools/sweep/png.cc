#include "png.h"

#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace fs::sweep {

Status WritePng(const std::string& path, const cv::Mat& bgr) {
  const std::vector<int> params{cv::IMWRITE_PNG_COMPRESSION, 6};
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr, params);
  } catch (const cv::Exception& e) {
    return Status::Unavailable("cannot write " + path + ": " + e.what() +
                               " (check the --out path)");
  }
  if (!ok) {
    return Status::Unavailable("cannot write " + path +
                               " (check that the directory exists and is writable)");
  }
  return {};
}

}  // namespace fs::sweep
