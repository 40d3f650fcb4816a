// Video files replace the camera on the bench (OpenCV VideoCapture). Decoding allocates inside
// OpenCV; that is decode time, outside the hot path the bench measures. The converted 4:2:0
// frame lives in a buffer sized once at Open().
#pragma once

#include <memory>
#include <string>

#include "fs/drivers/frame_source.h"

namespace fs::drivers {

class VideoFileSource final : public FrameSource {
 public:
  // Errors (one line naming the file and the fix): missing file (kNotFound), a directory, an
  // empty file or not a video (kInvalidArgument), no decodable frame (kDataLoss), frame size
  // above max_width x max_height (kOutOfRange; callers pass fs::kMaxFrameWidth/Height) or odd
  // (kInvalidArgument: 4:2:0 needs even sizes). Builds without video files: kUnimplemented.
  // fit_width x fit_height, when both are > 0: frames larger than that are scaled down on input
  // to fit inside it, aspect kept, to even sizes (info() gives the scaled size and the file's);
  // the size limits then apply to the scaled frames.
  static Result<std::unique_ptr<VideoFileSource>> Open(const std::string& path, int max_width,
                                                       int max_height, int fit_width = 0,
                                                       int fit_height = 0);
  ~VideoFileSource() override;

  const SourceInfo& info() const override { return info_; }
  ReadResult Read(Frame& frame) override;
  const std::string& last_error() const override { return error_; }
  // Back to the first frame (a long bench run plays the clip again): frame numbers start over.
  Status Restart() override;

 private:
  struct Impl;
  explicit VideoFileSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  SourceInfo info_;
  std::string error_;
};

}  // namespace fs::drivers
