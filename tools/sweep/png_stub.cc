// WritePng() for builds without video files (FS_WITH_VIDEO_FILES=OFF: the board's cross build has
// no OpenCV imgcodecs). There the bench cannot open a clip either, so a sweep never gets here.
#include "png.h"

namespace fs::sweep {

Status WritePng(const std::string& path, const cv::Mat&) {
  return Status::Unimplemented("cannot write " + path +
                               ": this build has no image-file support (built for the board); "
                               "run the sweep on the host");
}

}  // namespace fs::sweep
