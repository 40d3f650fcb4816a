// USB cameras through V4L2 (Linux kernel video capture, mmap streaming). Buffers are requested
// and mapped once at Open(); Read() dequeues, lends the newest buffer and re-queues the rest,
// with no allocation, mapping or logging per frame.
//
// Formats, in order of preference: NV12 and YU12 are lent zero-copy; YUYV (4:2:2) is converted
// into one I420 buffer sized at Open(); GREY lends Y zero-copy with chroma pointing at a constant
// 128 plane (no colour).
//
// One thread owns a source: Open, Read, Restart and the destructor must not run concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fs/drivers/frame_source.h"

namespace fs::drivers {

class V4l2Controls;  // the camera.* controls (src/v4l2_controls.h)

class V4l2Source final : public FrameSource {
 public:
  static constexpr const char* kDefaultDevice = "/dev/video0";
  static constexpr const char* kDeviceDir = "/dev";
  static constexpr int kMinBuffers = 2;
  static constexpr int kMaxBuffers = 32;

  // Opens options.device ("" means kDefaultDevice), negotiates a format near options.width x
  // options.height at options.fps, maps options.buffers (clamped to 2..32) buffers and starts
  // streaming. Errors are one line naming the device and the fix, with a code: no such device
  // (kNotFound), permission denied (kPermissionDenied), busy (kUnavailable); not a V4L2 capture
  // device (kInvalidArgument); multi-planar, no streaming I/O or no mmap streaming
  // (kUnimplemented); none of NV12/YU12/YUYV/GREY offered or an odd size (kInvalidArgument); a
  // size above fs::kMaxFrameWidth x kMaxFrameHeight (kOutOfRange); too few buffers or no USB
  // bandwidth (kResourceExhausted); lines or buffers too small for the frame (kInternal, a driver
  // bug). On error nothing stays open or mapped.
  static Result<std::unique_ptr<V4l2Source>> Open(const CameraOptions& options);

  // The capture devices (capture + streaming) among <dir>/video*, sorted by number; id is the
  // device path. Devices that cannot be opened or queried are left out. Any thread.
  static std::vector<CameraDescription> List();
  static std::vector<CameraDescription> List(const std::string& dir);

  V4l2Source(const V4l2Source&) = delete;
  V4l2Source& operator=(const V4l2Source&) = delete;
  ~V4l2Source() override;  // STREAMOFF, munmap, close

  // name "v4l2 <path> (<card>)", the negotiated size, and the rate VIDIOC_G_PARM reports (the
  // requested rate when the driver does not say).
  const SourceInfo& info() const override { return info_; }

  // Re-queues the frame lent by the previous call, then waits up to options.timeout_ms
  // (kTimeout, also when a signal interrupts the wait). Takes every buffer the driver has ready,
  // lends the newest and re-queues the older ones at once (counted in dropped()); buffers the
  // driver flags as errored or short are re-queued and counted in corrupt(). kError when the
  // device is gone (ENODEV) or failed (EIO, ...): last_error() then names the device, and the
  // caller Restart()s. No allocation, mapping or logging on the frame path.
  ReadResult Read(Frame& frame) override;
  const std::string& last_error() const override { return error_; }

  // STREAMOFF, re-queue every buffer, STREAMON. When the device had gone away (unplugged), closes
  // it and opens the path again, remapping buffers; the error says why that failed (device still
  // missing, a different size than before, ...). Frames lent before are invalid afterwards.
  Status Restart() override;

  // camera.* controls: applied at open (info().controls says how), the lock on the frame that
  // ends camera.settle_ms. The report adds the values the lock held.
  std::string ControlsReport() const override;
  bool controls_locked() const;

  uint64_t frames() const { return frames_; }    // frames lent by Read()
  uint64_t dropped() const { return dropped_; }  // ready buffers skipped for a newer one
  uint64_t corrupt() const { return corrupt_; }  // buffers flagged as errored or short
  uint32_t fourcc() const { return fourcc_; }    // the negotiated V4L2 pixel format
  int buffer_count() const { return static_cast<int>(buffers_.size()); }

 private:
  struct Buffer {
    uint8_t* data = nullptr;
    size_t length = 0;
  };

  explicit V4l2Source(const CameraOptions& options);
  // Open() and Restart(): the steps below in order; fills info_ and the layout. On error the
  // source holds what the steps got to, for Teardown().
  Status Setup();
  Status OpenDevice();       // open the path, QUERYCAP: a capture device that can stream
  Status NegotiateFormat();  // S_FMT the first of NV12, YU12, YUYV, GREY the device takes
  // Checks the size the driver settled on and sets the layout (frame_bytes_, converted_).
  Status TakeFormat(uint32_t fourcc, int width, int height, int bytes_per_line);
  double NegotiateRate();   // asks for options_.fps; returns the rate the driver reports
  Status MapBuffers();      // REQBUFS, then QUERYBUF and mmap every buffer the driver gave
  Status StartStreaming();  // QueueAll, STREAMON
  void Teardown();          // STREAMOFF if streaming, munmap, close; safe on partial setup
  Status QueueAll();        // queues every buffer (none may be queued already)
  std::string Who() const;  // "/dev/video0 (HD Webcam C525)", for messages
  ReadResult Fail(const char* what, int err);
  void Lend(int index, int64_t timestamp_us, uint32_t sequence, Frame& frame);
  void ConvertYuyv(const uint8_t* src);

  CameraOptions options_;
  std::string path_;
  std::string card_;  // for messages: "/dev/video0 (HD Webcam C525)"
  SourceInfo info_;
  std::string error_;

  int fd_ = -1;
  bool streaming_ = false;
  std::vector<Buffer> buffers_;
  int lent_ = -1;  // buffer index lent by the last Read(), re-queued by the next

  uint32_t fourcc_ = 0;
  int width_ = 0;
  int height_ = 0;
  int bytes_per_line_ = 0;
  size_t frame_bytes_ = 0;          // bytes a complete frame occupies in a buffer
  std::vector<uint8_t> converted_;  // YUYV: the I420 frame; GREY: the constant-128 chroma plane

  std::unique_ptr<V4l2Controls> controls_;
  uint64_t frames_at_setup_ = 0;  // frames_ when the controls were last applied

  uint64_t frames_ = 0;
  uint64_t dropped_ = 0;
  uint64_t corrupt_ = 0;
};

}  // namespace fs::drivers
