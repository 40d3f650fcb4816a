// Real photos decoded with libjpeg, for builds without OpenCV imgcodecs (the board's cross build:
// Debian's arm64 imgcodecs does not coinstall with the host's OpenCV). The photos are JPEGs; the
// kernels are checked against OpenCV on whatever pixels the decoder gives, so the decoder need
// not match imread bit for bit.
#include <gtest/gtest.h>

#include <cstdio>
#include <csetjmp>
#include <opencv2/imgproc.hpp>

#include "test_images.h"

extern "C" {
#include <jpeglib.h>
}

namespace fs::testing {

namespace {

struct ErrorManager {
  jpeg_error_mgr base;
  std::jmp_buf jump;
};

void OnError(j_common_ptr info) {
  std::longjmp(reinterpret_cast<ErrorManager*>(info->err)->jump, 1);
}

// `img` belongs to the caller, so nothing local changes between setjmp and a longjmp.
bool Decode(const std::string& path, J_COLOR_SPACE space, int channels, cv::Mat& img) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return false;
  jpeg_decompress_struct info{};
  ErrorManager error{};
  info.err = jpeg_std_error(&error.base);
  error.base.error_exit = OnError;
  if (setjmp(error.jump) != 0) {
    jpeg_destroy_decompress(&info);
    std::fclose(file);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_stdio_src(&info, file);
  jpeg_read_header(&info, TRUE);
  info.out_color_space = space;
  jpeg_start_decompress(&info);
  img.create(static_cast<int>(info.output_height), static_cast<int>(info.output_width),
             CV_8UC(channels));
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = img.ptr<uint8_t>(static_cast<int>(info.output_scanline));
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  std::fclose(file);
  return true;
}

cv::Mat Load(const std::string& path, cv::Size size, J_COLOR_SPACE space, int channels) {
  cv::Mat img;
  if (!Decode(path, space, channels, img)) img.release();
  EXPECT_FALSE(img.empty()) << "cannot read " << path;
  if (!img.empty() && size.area() > 0) cv::resize(img, img, size, 0, 0, cv::INTER_AREA);
  return img;
}

}  // namespace

cv::Mat LoadRealGray(const std::string& path, cv::Size size) {
  return Load(path, size, JCS_GRAYSCALE, 1);
}

cv::Mat LoadRealBgr(const std::string& path, cv::Size size) {
  return Load(path, size, JCS_EXT_BGR, 3);
}

}  // namespace fs::testing
