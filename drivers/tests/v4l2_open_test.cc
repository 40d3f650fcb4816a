// V4l2Source, opening: which device, the errors a device that cannot be opened or is not a
// capture device gives (a code, and one line naming the device and the fix), and listing the
// capture devices. The fake V4L2 kernel is tests/support/fake_v4l2_kernel.h.
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "v4l2_source_fixture.h"

namespace fs::v4l2_test {
namespace {

TEST_F(V4l2Source, EmptyDeviceMeansDevVideo0) {
  fake::Device video0;
  video0.path = "/dev/video0";  // served by the fake: no real camera is touched
  Registered registered(video0);
  CameraOptions options = Options();
  options.device = "";
  Result<std::unique_ptr<Source>> source = Source::Open(options);
  ASSERT_TRUE(source.ok());
  EXPECT_EQ(video0.opens, 1);
  EXPECT_EQ(source.value()->info().name, "v4l2 /dev/video0 (Fake Cam)");
}

// Open errors: a code, nothing left open, and (once for the device's errors, once for a node that
// is not a capture device) the one line naming the device and the fix.
TEST_F(V4l2Source, MissingDeviceSaysToPlugInACamera) {
  CameraOptions options = Options();
  options.device = "/dev/video-fake-missing";  // not a fake: the real open() says ENOENT
  const Status status = OpenError(options);
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_EQ(status.message(),
            "no camera at /dev/video-fake-missing (plug in a USB camera or set camera.device; "
            "`fingersight list-cameras` lists what is there)");
}

TEST_F(V4l2Source, PermissionDeniedSaysToAddTheUserToGroupVideo) {
  cam_.open_errno = EACCES;
  EXPECT_EQ(OpenError(Options()).code(), StatusCode::kPermissionDenied);
}

TEST_F(V4l2Source, BusyDeviceSaysAnotherProgramHasIt) {
  cam_.open_errno = EBUSY;
  EXPECT_EQ(OpenError(Options()).code(), StatusCode::kUnavailable);
}

TEST_F(V4l2Source, MetadataNodeIsNotACaptureDeviceByItsDeviceCaps) {
  // A UVC camera's second node: the physical device captures, this node only carries metadata.
  cam_.device_caps = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  const Status status = OpenError(Options());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(),
            "/dev/video-fake0 (Fake Cam) is not a video capture device (set camera.device to a "
            "capture node; `fingersight list-cameras` lists them)");
}

TEST_F(V4l2Source, ListKeepsCaptureNodesWithCardDriverAndBusInNumericOrder) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fs_v4l2_list_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  // video2 and media0 are plain files: the real open works, QUERYCAP fails or is never asked.
  for (const char* name : {"video0", "video1", "video2", "video10", "media0"}) {
    std::ofstream(dir / name).put('x');
  }
  fake::Device video0;
  video0.path = (dir / "video0").string();
  video0.card = "HD Webcam C525";
  video0.driver = "uvcvideo";
  video0.bus_info = "usb-0000:00:14.0-1";
  fake::Device video1 = video0;  // the same camera's metadata node (copied before the controls)
  video0.controls = {fake::Control::Boolean(V4L2_CID_AUTOGAIN, true),
                     fake::Control::Integer(V4L2_CID_FOCUS_ABSOLUTE, 0, 250, 1, 0)};
  video1.path = (dir / "video1").string();
  video1.device_caps = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  fake::Device video10;
  video10.path = (dir / "video10").string();
  video10.capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;  // old driver: no device_caps
  video10.device_caps = 0;
  fake::Device media0;
  media0.path = (dir / "media0").string();
  Registered r0(video0);
  Registered r1(video1);
  Registered r10(video10);
  Registered rm(media0);

  const std::vector<drivers::CameraDescription> cameras = Source::List(dir.string());
  std::filesystem::remove_all(dir);

  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[0].backend, "v4l2");
  EXPECT_EQ(cameras[0].id, video0.path);
  EXPECT_EQ(cameras[0].description, "HD Webcam C525 (uvcvideo, usb-0000:00:14.0-1)");
  EXPECT_EQ(cameras[1].id, video10.path);
  EXPECT_EQ(cameras[1].description, "Fake Cam (fakevid, usb-fake-1)");
  EXPECT_EQ(cameras[0].controls, "gain focus");  // which camera.* keys it can act on
  EXPECT_EQ(cameras[1].controls, "none");
  for (const fake::Device* d : {&video0, &video1, &video10, &media0}) {
    EXPECT_EQ(d->open_fds(), 0) << d->path;
    EXPECT_EQ(d->mmaps, 0) << d->path;
  }
  EXPECT_EQ(media0.opens, 0) << "only video* nodes are looked at";
}

}  // namespace
}  // namespace fs::v4l2_test
