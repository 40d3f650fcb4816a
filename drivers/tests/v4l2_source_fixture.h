// What the V4l2Source tests share (drivers/tests/v4l2_*_test.cc, one binary with the fake V4L2
// kernel of tests/support/fake_v4l2_kernel.h): a fake camera at kFakePath registered for each
// test, a pixel pattern that differs per frame, and the fixture that opens the source on it.
// The fixture is in a named namespace so that every file's TEST_F(V4l2Source, ...) shares it.
#pragma once

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/v4l2_source.h"
#include "support/fake_v4l2_kernel.h"

namespace fs::v4l2_test {

namespace fake = fs::testing::fake_v4l2;
using drivers::CameraOptions;
using drivers::Frame;
using drivers::PixelFormat;
using drivers::ReadResult;
using fake::Registered;
using Source = drivers::V4l2Source;

inline constexpr const char* kFakePath = "/dev/video-fake0";
inline constexpr int kWidth = 64;
inline constexpr int kHeight = 48;
inline constexpr int kPadding = 16;  // every line has 16 bytes the frame must skip
inline constexpr uint8_t kPadByte = 0xEE;
inline constexpr int kBuffers = 4;

// Known pixel values, different for every frame.
inline uint8_t LumaAt(int x, int y, uint32_t s) {
  return static_cast<uint8_t>(x * 7 + y * 3 + s * 11);
}
inline uint8_t UAt(int cx, int cy, uint32_t s) {
  return static_cast<uint8_t>(cx * 5 + cy * 13 + s + 64);
}
inline uint8_t VAt(int cx, int cy, uint32_t s) {
  return static_cast<uint8_t>(255 - cx * 3 - cy * 2 + s * 5);
}
// YUYV carries chroma on every row; the rows of a pair differ so averaging shows.
inline uint8_t U422At(int pair, int y, uint32_t s) {
  return static_cast<uint8_t>(pair * 9 + y * 17 + s);
}
inline uint8_t V422At(int pair, int y, uint32_t s) {
  return static_cast<uint8_t>(200 - pair * 4 + y * 29 + s);
}

// Fills a buffer in the device's current format, padding bytes set to kPadByte (a fake::Fill).
inline void FillPattern(fake::Device& d, uint8_t* mem, uint32_t s) {
  const int line = d.bytesperline;
  const int w = d.width;
  const int h = d.height;
  std::memset(mem, kPadByte, static_cast<size_t>(d.sizeimage));
  switch (d.pixelformat) {
    case V4L2_PIX_FMT_NV12: {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) mem[y * line + x] = LumaAt(x, y, s);
      }
      uint8_t* uv = mem + line * h;
      for (int cy = 0; cy < h / 2; ++cy) {
        for (int cx = 0; cx < w / 2; ++cx) {
          uv[cy * line + 2 * cx] = UAt(cx, cy, s);
          uv[cy * line + 2 * cx + 1] = VAt(cx, cy, s);
        }
      }
      break;
    }
    case V4L2_PIX_FMT_YUV420: {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) mem[y * line + x] = LumaAt(x, y, s);
      }
      const int chroma_line = line / 2;
      uint8_t* u = mem + line * h;
      uint8_t* v = u + chroma_line * (h / 2);
      for (int cy = 0; cy < h / 2; ++cy) {
        for (int cx = 0; cx < w / 2; ++cx) {
          u[cy * chroma_line + cx] = UAt(cx, cy, s);
          v[cy * chroma_line + cx] = VAt(cx, cy, s);
        }
      }
      break;
    }
    case V4L2_PIX_FMT_YUYV:
      for (int y = 0; y < h; ++y) {
        for (int p = 0; p < w / 2; ++p) {
          uint8_t* px = mem + y * line + 4 * p;
          px[0] = LumaAt(2 * p, y, s);
          px[1] = U422At(p, y, s);
          px[2] = LumaAt(2 * p + 1, y, s);
          px[3] = V422At(p, y, s);
        }
      }
      break;
    case V4L2_PIX_FMT_GREY:
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) mem[y * line + x] = LumaAt(x, y, s);
      }
      break;
    default:
      break;
  }
}

using fake::BufferHolding;
using fake::CountInState;

class V4l2Source : public ::testing::Test {
 protected:
  V4l2Source() { cam_.path = kFakePath; }

  CameraOptions Options() const {
    CameraOptions o;
    o.device = kFakePath;
    o.width = kWidth;
    o.height = kHeight;
    o.fps = 30;
    o.timeout_ms = 250;
    o.buffers = kBuffers;
    return o;
  }
  // Opens source_ with `options`; fails with Open's message.
  ::testing::AssertionResult Open(const CameraOptions& options) {
    Result<std::unique_ptr<Source>> opened = Source::Open(options);
    if (!opened.ok()) return ::testing::AssertionFailure() << opened.status().message();
    source_ = std::move(opened.value());
    return ::testing::AssertionSuccess();
  }
  // Opens with Options(); the device offers `formats` with padded lines.
  void OpenWith(std::vector<uint32_t> formats) {
    cam_.formats = std::move(formats);
    cam_.line_padding = kPadding;
    ASSERT_TRUE(Open(Options()));
    ASSERT_NE(source_, nullptr);
  }
  int Capture(uint32_t flags = 0) { return fake::Capture(cam_, FillPattern, flags); }
  // The error Open gives, after checking it left nothing open or mapped.
  Status OpenError(const CameraOptions& options) {
    Result<std::unique_ptr<Source>> opened = Source::Open(options);
    EXPECT_FALSE(opened.ok()) << "Open must fail";
    EXPECT_EQ(cam_.open_fds(), 0) << "a failed Open must close the device";
    EXPECT_EQ(cam_.mmaps, cam_.munmaps) << "a failed Open must unmap what it mapped";
    return opened.ok() ? Status::Ok() : opened.status();
  }

  fake::Device cam_;
  Registered registered_{cam_};
  std::unique_ptr<Source> source_;  // last: destroyed before the device
};

}  // namespace fs::v4l2_test
