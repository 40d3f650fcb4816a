// V4l2Source, when frames stop: read timeouts, a camera unplugged or failing mid-stream (kError
// and a last_error() naming the device and the fix), and Restart() in place or after the camera
// comes back. The fake V4L2 kernel is tests/support/fake_v4l2_kernel.h.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cerrno>
#include <string>

#include "v4l2_source_fixture.h"

namespace fs::v4l2_test {
namespace {

TEST_F(V4l2Source, PollTimeoutGivesTimeoutAfterTheConfiguredWait) {
  OpenWith({V4L2_PIX_FMT_NV12});
  Frame f;
  EXPECT_EQ(source_->Read(f), ReadResult::kTimeout);
  EXPECT_EQ(cam_.last_poll_timeout, Options().timeout_ms);
  EXPECT_EQ(source_->frames(), 0u);
  Capture();
  EXPECT_EQ(source_->Read(f), ReadResult::kFrame) << "a timeout does not end the stream";
}

TEST_F(V4l2Source, UnpluggedCameraGivesAnErrorNamingTheDevice) {
  OpenWith({V4L2_PIX_FMT_NV12});
  Capture();
  cam_.Unplug();
  Frame f;
  EXPECT_EQ(source_->Read(f), ReadResult::kError);
  EXPECT_EQ(source_->last_error(),
            "/dev/video-fake0 (Fake Cam) was unplugged or lost power (reconnect the camera)");
}

TEST_F(V4l2Source, EnodevOnDequeueGivesAnErrorNamingTheDevice) {
  OpenWith({V4L2_PIX_FMT_NV12});
  Capture();
  cam_.dqbuf_errno = ENODEV;
  Frame f;
  EXPECT_EQ(source_->Read(f), ReadResult::kError);
  EXPECT_EQ(source_->last_error(),
            "/dev/video-fake0 (Fake Cam) was unplugged or lost power (reconnect the camera)");
}

TEST_F(V4l2Source, IoErrorOnDequeueGivesAnErrorNamingTheDevice) {
  OpenWith({V4L2_PIX_FMT_NV12});
  Capture();
  cam_.dqbuf_errno = EIO;
  Frame f;
  EXPECT_EQ(source_->Read(f), ReadResult::kError);
  EXPECT_EQ(source_->last_error(),
            "/dev/video-fake0 (Fake Cam): capture failed with an I/O error (check the camera's "
            "cable and power)");
}

TEST_F(V4l2Source, RestartInPlaceRequeuesEveryBufferWithoutRemapping) {
  OpenWith({V4L2_PIX_FMT_NV12});
  Capture();
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);  // one buffer lent
  Capture();                                        // one done, not yet read
  cam_.dqbuf_errno = EIO;
  ASSERT_EQ(source_->Read(f), ReadResult::kError);
  cam_.dqbuf_errno = 0;

  const Status status = source_->Restart();
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(cam_.streamoffs, 1);
  EXPECT_EQ(cam_.streamons, 2);
  EXPECT_EQ(CountInState(cam_, fake::BufferState::kQueued), kBuffers);
  EXPECT_EQ(cam_.mmaps, kBuffers);
  EXPECT_EQ(cam_.opens, 1);
  Capture();
  EXPECT_EQ(source_->Read(f), ReadResult::kFrame);
  EXPECT_TRUE(source_->last_error().empty());
}

TEST_F(V4l2Source, RestartAfterTheCameraComesBackStreamsAgain) {
  OpenWith({V4L2_PIX_FMT_NV12});
  Capture();
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  cam_.Unplug();
  ASSERT_EQ(source_->Read(f), ReadResult::kError);

  // Still unplugged: Restart says so, and Read keeps failing with that message.
  const std::string missing =
      "no camera at /dev/video-fake0 (plug in a USB camera or set camera.device; `fingersight "
      "list-cameras` lists what is there)";
  Status status = source_->Restart();
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_EQ(source_->Read(f), ReadResult::kError);
  EXPECT_EQ(source_->last_error(), missing);
  EXPECT_EQ(cam_.munmaps, kBuffers) << "the dead device's buffers are unmapped";
  EXPECT_EQ(cam_.open_fds(), 0) << "and its fd closed";

  cam_.Replug();
  status = source_->Restart();
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(cam_.mmaps, 2 * kBuffers) << "a new device means new mappings, once";
  const int index = Capture();
  ASSERT_GE(index, 0);
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  EXPECT_EQ(f.y, cam_.buffers[static_cast<size_t>(index)].memory.data());
  EXPECT_EQ(f.sequence, 0u);
  EXPECT_EQ(f.y[5], LumaAt(5, 0, 0));
}

}  // namespace
}  // namespace fs::v4l2_test
