// Annotate() for builds without video files (FS_WITH_VIDEO_FILES=OFF: the board's cross build has
// no OpenCV videoio or imgcodecs). CMake picks this file instead of annotate.cc.
#include "fs/annotate/annotate.h"

namespace fs::annotate {

Status Annotate(const AnnotateOptions& options, const firmware::Config&, const RunLog&,
                AnnotateResult*) {
  return Status::Unimplemented(
      "cannot annotate " + options.video +
      ": this build has no video-file support (built for the board); run the "
      "bench on the host");
}

}  // namespace fs::annotate
