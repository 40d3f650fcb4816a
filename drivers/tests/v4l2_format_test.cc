// V4l2Source, format negotiation: the format picked from what the device offers, how each is
// lent (zero-copy NV12, YU12 and GREY; YUYV converted), the size and rate the driver settled on,
// and the errors when nothing fits. The fake V4L2 kernel is tests/support/fake_v4l2_kernel.h.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cstdint>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "v4l2_source_fixture.h"

namespace fs::v4l2_test {
namespace {

TEST_F(V4l2Source, LendsNv12FramesZeroCopyWithTheDriversStrides) {
  OpenWith({V4L2_PIX_FMT_NV12});
  EXPECT_EQ(source_->fourcc(), V4L2_PIX_FMT_NV12);
  const int index = Capture();
  ASSERT_GE(index, 0);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);

  const uint8_t* base = cam_.buffers[static_cast<size_t>(index)].memory.data();
  const int line = kWidth + kPadding;
  EXPECT_EQ(f.format, PixelFormat::kNv12);
  EXPECT_EQ(f.width, kWidth);
  EXPECT_EQ(f.height, kHeight);
  EXPECT_EQ(f.y, base);
  EXPECT_EQ(f.y_stride, line);
  EXPECT_EQ(f.u, base + line * kHeight);
  EXPECT_EQ(f.v, f.u + 1);
  EXPECT_EQ(f.chroma_stride, line);
  EXPECT_EQ(f.sequence, 0u);
  EXPECT_EQ(f.timestamp_us, fake::TimestampUs(0));
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) ASSERT_EQ(f.y[y * f.y_stride + x], LumaAt(x, y, 0));
  }
  for (int cy = 0; cy < kHeight / 2; ++cy) {
    for (int cx = 0; cx < kWidth / 2; ++cx) {
      ASSERT_EQ(f.u[cy * f.chroma_stride + 2 * cx], UAt(cx, cy, 0));
      ASSERT_EQ(f.v[cy * f.chroma_stride + 2 * cx], VAt(cx, cy, 0));
    }
  }
}

TEST_F(V4l2Source, LendsYu12FramesZeroCopyWithHalfStrideChromaPlanes) {
  OpenWith({V4L2_PIX_FMT_YUV420});
  EXPECT_EQ(source_->fourcc(), V4L2_PIX_FMT_YUV420);
  const int index = Capture();
  ASSERT_GE(index, 0);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);

  const uint8_t* base = cam_.buffers[static_cast<size_t>(index)].memory.data();
  const int line = kWidth + kPadding;
  EXPECT_EQ(f.format, PixelFormat::kI420);
  EXPECT_EQ(f.y, base);
  EXPECT_EQ(f.y_stride, line);
  EXPECT_EQ(f.u, base + line * kHeight);
  EXPECT_EQ(f.chroma_stride, line / 2);
  EXPECT_EQ(f.v, f.u + (line / 2) * (kHeight / 2));
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) ASSERT_EQ(f.y[y * f.y_stride + x], LumaAt(x, y, 0));
  }
  for (int cy = 0; cy < kHeight / 2; ++cy) {
    for (int cx = 0; cx < kWidth / 2; ++cx) {
      ASSERT_EQ(f.u[cy * f.chroma_stride + cx], UAt(cx, cy, 0));
      ASSERT_EQ(f.v[cy * f.chroma_stride + cx], VAt(cx, cy, 0));
    }
  }
}

// Reference: luma copied (checked against OpenCV's YUYV-to-grey too); chroma of a 2x2 block is
// the rounded mean of the top and bottom row's 4:2:2 samples, (top + bottom + 1) / 2.
TEST_F(V4l2Source, ConvertsYuyvToI420ExactlyAveragingChromaOverRowPairs) {
  OpenWith({V4L2_PIX_FMT_YUYV});
  EXPECT_EQ(source_->fourcc(), V4L2_PIX_FMT_YUYV);
  ASSERT_GE(Capture(), 0);
  const int index = Capture();  // the second frame, so the pattern is not frame 0's
  ASSERT_GE(index, 0);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  ASSERT_EQ(f.sequence, 1u);

  const int line = 2 * kWidth + kPadding;
  uint8_t* raw = cam_.buffers[static_cast<size_t>(index)].memory.data();
  EXPECT_EQ(f.format, PixelFormat::kI420);
  EXPECT_EQ(BufferHolding(cam_, f.y), -1) << "YUYV is converted into the source's own buffer";
  EXPECT_EQ(f.y_stride, kWidth);
  EXPECT_EQ(f.chroma_stride, kWidth / 2);
  EXPECT_EQ(f.u, f.y + kWidth * kHeight);
  EXPECT_EQ(f.v, f.u + (kWidth / 2) * (kHeight / 2));

  cv::Mat grey;
  cv::cvtColor(cv::Mat(kHeight, kWidth, CV_8UC2, raw, static_cast<size_t>(line)), grey,
               cv::COLOR_YUV2GRAY_YUYV);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      ASSERT_EQ(f.y[y * f.y_stride + x], raw[y * line + 2 * x]) << x << "," << y;
      ASSERT_EQ(f.y[y * f.y_stride + x], grey.at<uint8_t>(y, x)) << x << "," << y;
    }
  }
  for (int cy = 0; cy < kHeight / 2; ++cy) {
    for (int cx = 0; cx < kWidth / 2; ++cx) {
      const uint8_t* top = raw + (2 * cy) * line + 4 * cx;
      const uint8_t* bottom = top + line;
      ASSERT_EQ(f.u[cy * f.chroma_stride + cx], (top[1] + bottom[1] + 1) / 2) << cx << "," << cy;
      ASSERT_EQ(f.v[cy * f.chroma_stride + cx], (top[3] + bottom[3] + 1) / 2) << cx << "," << cy;
    }
  }
}

TEST_F(V4l2Source, GreyLendsLumaZeroCopyAndChromaIsAll128) {
  OpenWith({V4L2_PIX_FMT_GREY});
  EXPECT_EQ(source_->fourcc(), V4L2_PIX_FMT_GREY);
  const int index = Capture();
  ASSERT_GE(index, 0);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);

  EXPECT_EQ(f.format, PixelFormat::kI420);
  EXPECT_EQ(f.y, cam_.buffers[static_cast<size_t>(index)].memory.data());
  EXPECT_EQ(f.y_stride, kWidth + kPadding);
  EXPECT_EQ(BufferHolding(cam_, f.u), -1);
  EXPECT_EQ(f.chroma_stride, kWidth / 2);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) ASSERT_EQ(f.y[y * f.y_stride + x], LumaAt(x, y, 0));
  }
  for (int cy = 0; cy < kHeight / 2; ++cy) {
    for (int cx = 0; cx < kWidth / 2; ++cx) {
      ASSERT_EQ(f.u[cy * f.chroma_stride + cx], 128);
      ASSERT_EQ(f.v[cy * f.chroma_stride + cx], 128);
    }
  }
}

TEST_F(V4l2Source, PicksNv12ThenYu12ThenYuyvThenGreyFromWhatTheDeviceOffers) {
  struct Case {
    std::vector<uint32_t> offered;
    uint32_t chosen;
  };
  const std::vector<Case> cases = {
      {{V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_YUV420,
        V4L2_PIX_FMT_NV12},
       V4L2_PIX_FMT_NV12},
      {{V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_YUV420}, V4L2_PIX_FMT_YUV420},
      {{V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV}, V4L2_PIX_FMT_YUYV},
      {{V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_GREY}, V4L2_PIX_FMT_GREY},
  };
  for (const Case& c : cases) {
    cam_.formats = c.offered;
    Result<std::unique_ptr<Source>> source = Source::Open(Options());
    ASSERT_TRUE(source.ok()) << source.status().message();
    EXPECT_EQ(source.value()->fourcc(), c.chosen);
    EXPECT_EQ(cam_.pixelformat, c.chosen) << "the device is set to what the source reports";
  }
}

TEST_F(V4l2Source, ReportsTheSizeAndRateTheDriverSettledOn) {
  cam_.fixed_width = 320;
  cam_.fixed_height = 240;
  CameraOptions options = Options();
  options.fps = 12;  // the fake rounds to 15 or 30
  ASSERT_TRUE(Open(options));
  EXPECT_EQ(source_->info().width, 320);
  EXPECT_EQ(source_->info().height, 240);
  EXPECT_DOUBLE_EQ(source_->info().fps, 15);
  EXPECT_EQ(source_->info().frame_count, -1);
  EXPECT_EQ(source_->info().name, "v4l2 /dev/video-fake0 (Fake Cam)");
  Capture();
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  EXPECT_EQ(f.width, 320);
  EXPECT_EQ(f.height, 240);
}

TEST_F(V4l2Source, ReportsTheRequestedRateWhenTheDriverCannotSetOne) {
  cam_.has_parm = false;
  CameraOptions options = Options();
  options.fps = 25;
  ASSERT_TRUE(Open(options));
  EXPECT_DOUBLE_EQ(source_->info().fps, 25);
}

TEST_F(V4l2Source, NoUsableFormatListsTheFormatsTheDeviceHas) {
  cam_.formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_H264};
  const Status status = OpenError(Options());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(),
            "/dev/video-fake0 offers none of NV12, YU12, YUYV, GREY (it has: MJPG H264; use a "
            "camera with uncompressed YUV output)");
}

TEST_F(V4l2Source, FrameAboveTheMaximumSaysToSetTheSize) {
  cam_.fixed_width = 1920;  // the driver's only mode, whatever was asked
  cam_.fixed_height = 1080;
  EXPECT_EQ(OpenError(Options()).code(), StatusCode::kOutOfRange);
}

TEST_F(V4l2Source, OddFrameSizeSaysToSetAnEvenSize) {
  cam_.fixed_width = 642;
  cam_.fixed_height = 481;
  EXPECT_EQ(OpenError(Options()).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fs::v4l2_test
