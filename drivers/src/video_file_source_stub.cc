// VideoFileSource for builds without video files (FS_WITH_VIDEO_FILES=OFF: the board's cross
// build, which has no OpenCV videoio). CMake picks this file instead of video_file_source.cc;
// every caller (`camera.source = file`, `fingersight bench`) gets one clear error from Open().
#include "fs/drivers/video_file_source.h"

namespace fs::drivers {

struct VideoFileSource::Impl {};

VideoFileSource::VideoFileSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VideoFileSource::~VideoFileSource() = default;

Result<std::unique_ptr<VideoFileSource>> VideoFileSource::Open(const std::string& path, int, int,
                                                               int, int) {
  return Status::Unimplemented(
      "cannot open video " + path +
      ": this build has no video-file support (built for the board); run the "
      "bench on the host");
}

ReadResult VideoFileSource::Read(Frame&) { return ReadResult::kEnd; }
Status VideoFileSource::Restart() {
  return Status::Unimplemented("no video-file support in this build");
}

}  // namespace fs::drivers
