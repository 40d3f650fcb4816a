// The desk under the hand (private to tools/clipgen): a world texture of wood with a printed
// checkerboard, tiled photos or a plain cloth, and its view through the moving camera.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "camera.h"

namespace fs::clipgen::internal {

// The desk for the spec's clip type, kWorldWidth x kWorldHeight desk pixels, BGRA (CV_8UC4,
// which remaps faster than BGR), drawn from the kWorld stream. Photo clips that find no
// readable pictures in spec.photo_dir get the checkerboard desk and photo_fallback.
struct DeskTexture {
  cv::Mat bgra;
  bool photo_fallback = false;
};
DeskTexture MakeDesk(const ClipSpec& spec);

// The desk seen through a pose. Keeps its maps between calls; not thread-safe.
class DeskView {
 public:
  DeskView(const ClipSpec& spec, const Camera& camera);

  bool photo_fallback() const { return photo_fallback_; }

  // The desk through one pose (BGRA, the frame size); at half the frame size, from the
  // half-resolution desk, when `half`.
  void Render(const Pose& pose, bool half, cv::Mat& out);

 private:
  void BuildMap(const cv::Matx33d& image_to_desk, int w, int h, cv::Mat& map);

  Camera camera_;
  int width_;
  int height_;
  bool photo_fallback_ = false;
  cv::Mat world_;       // BGRA desk
  cv::Mat world_half_;  // the same at half resolution, for the fast-motion end sub-frames
  cv::Mat map_;
  std::vector<cv::Vec2f> map_grid_, map_row_;
};

}  // namespace fs::clipgen::internal
