// The desk seen through the camera: a remap of the world texture by the pose's homography.
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "desk.h"

namespace fs::clipgen::internal {
namespace {

// Grid step of the exactly projected points of a render map.
constexpr int kMapStep = 8;

}  // namespace

DeskView::DeskView(const ClipSpec& spec, const Camera& camera)
    : camera_(camera), width_(spec.width), height_(spec.height) {
  DeskTexture desk = MakeDesk(spec);
  world_ = desk.bgra;
  photo_fallback_ = desk.photo_fallback;
  cv::resize(world_, world_half_, cv::Size(world_.cols / 2, world_.rows / 2), 0, 0, cv::INTER_AREA);
}

// Image-to-desk coordinates (CV_32FC2): exact on a kMapStep grid, bilinear in between. That
// stays within 0.1 px of the projection and costs far less than warpPerspective's per-pixel
// divide, which dominated the render.
void DeskView::BuildMap(const cv::Matx33d& image_to_desk, int w, int h, cv::Mat& map) {
  const int cols = (w + kMapStep - 1) / kMapStep + 1, rows = (h + kMapStep - 1) / kMapStep + 1;
  map_grid_.resize(static_cast<size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      const cv::Point2d p = Apply(image_to_desk, cv::Point2d(i * kMapStep, j * kMapStep));
      map_grid_[j * cols + i] = cv::Vec2f(static_cast<float>(p.x), static_cast<float>(p.y));
    }
  }
  map.create(h, w, CV_32FC2);
  map_row_.resize(cols);
  for (int y = 0; y < h; ++y) {
    const int j = y / kMapStep;
    const float fy = static_cast<float>(y - j * kMapStep) / kMapStep;
    const cv::Vec2f* top = &map_grid_[j * cols];
    const cv::Vec2f* bottom = &map_grid_[(j + 1) * cols];
    for (int i = 0; i < cols; ++i) map_row_[i] = top[i] + (bottom[i] - top[i]) * fy;
    cv::Vec2f* m = map.ptr<cv::Vec2f>(y);
    for (int i = 0; i * kMapStep < w; ++i) {
      const cv::Vec2f start = map_row_[i];
      const cv::Vec2f step = (map_row_[i + 1] - start) * (1.0f / kMapStep);
      const int x0 = i * kMapStep, x1 = std::min(w, x0 + kMapStep);
      for (int x = x0; x < x1; ++x) m[x] = start + step * static_cast<float>(x - x0);
    }
  }
}

void DeskView::Render(const Pose& pose, bool half, cv::Mat& out) {
  const cv::Matx33d image_to_desk = camera_.Homography(pose).inv();
  if (half) {
    // Half-resolution pixel i is full-resolution pixel 2i + 0.5, on the image and the desk.
    const cv::Matx33d up(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1);
    const cv::Matx33d down(0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1);
    BuildMap(down * image_to_desk * up, width_ / 2, height_ / 2, map_);
    cv::remap(world_half_, out, map_, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  } else {
    BuildMap(image_to_desk, width_, height_, map_);
    cv::remap(world_, out, map_, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  }
}

}  // namespace fs::clipgen::internal
