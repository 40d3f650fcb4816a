// Writing the plot as PNG needs OpenCV imgcodecs, which only host builds have (see
// CMakeLists.txt: png.cc or png_stub.cc).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "fs/base/status.h"

namespace fs::sweep {

// Errors name the file and the fix.
Status WritePng(const std::string& path, const cv::Mat& bgr);

}  // namespace fs::sweep
