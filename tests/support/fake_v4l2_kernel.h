// A fake V4L2 kernel, for testing drivers/src/v4l2_source.cc on a host without cameras.
//
// What it fakes: linking fake_v4l2_kernel.cc into a test executable defines open, open64,
// __open_2, __open64_2, close, ioctl, mmap, mmap64, munmap, poll and __poll_chk in that
// executable (ELF interposition: the driver's calls land there, not in libc). Paths and fds of
// the Devices a test has registered are served by the small V4L2 model below (QUERYCAP, ENUM_FMT,
// S_FMT, G_PARM/S_PARM, REQBUFS, QUERYBUF, QBUF, DQBUF, STREAMON, STREAMOFF, QUERYCTRL, QUERYMENU,
// G_CTRL, S_CTRL); every other path and
// fd goes to libc through dlsym(RTLD_NEXT, ...). It interposes for the whole executable, so a test
// that links it is a binary of its own (and cannot run under a sanitizer, which intercepts the
// same functions).
//
// How a test scripts it: declare a Device, set its configuration fields (path, formats, caps,
// errors to inject), register it with a Registered for the test's lifetime, open the driver on
// device.path, and then play the hardware: Capture() fills the oldest queued buffer the way a
// capture driver does (the test's Fill writes the pixels; sequence and time are stamped, the
// buffer is marked done) and DQBUF hands done buffers back oldest first. Unplug() and Replug()
// model a USB camera going away and coming back. The fake never sleeps: a poll with nothing done
// is an instant timeout. The counters (opens, mmaps, streamons, last_poll_timeout, ...) are what
// the tests assert on.
#pragma once

#include <linux/videodev2.h>
#include <sys/time.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace fs::testing::fake_v4l2 {

enum class BufferState { kDequeued, kQueued, kDone };

struct Buffer {
  std::vector<uint8_t> memory;  // what mmap hands out
  BufferState state = BufferState::kDequeued;
  uint64_t order = 0;  // when it was queued or done: both queues are FIFO, as in the kernel
  uint32_t sequence = 0;
  uint32_t flags = 0;
  timeval timestamp{};
};

// A V4L2 control the device offers (QUERYCTRL, QUERYMENU, G_CTRL, S_CTRL). An integer S_CTRL is
// clamped to the range and step as the kernel's control framework does; a menu or boolean out of
// range is EINVAL. A control named as `follows_auto` of another reads, while that one is on (not
// 1 for an exposure menu: V4L2_EXPOSURE_MANUAL), the value the automatic "chose", auto_value: a
// volatile control, like vivid's gain under autogain or a UVC camera's exposure under AE.
struct Control {
  uint32_t id = 0;
  uint32_t type = V4L2_CTRL_TYPE_INTEGER;
  int32_t minimum = 0;
  int32_t maximum = 255;
  int32_t step = 1;
  int32_t value = 0;
  std::vector<int32_t> menu;  // V4L2_CTRL_TYPE_MENU: the indices QUERYMENU answers
  uint32_t flags = 0;         // e.g. V4L2_CTRL_FLAG_DISABLED
  uint32_t follows_auto = 0;  // the automatic that drives this value, 0 for none
  int32_t auto_value = 0;

  static Control Boolean(uint32_t id, bool on) {
    Control c;
    c.id = id;
    c.type = V4L2_CTRL_TYPE_BOOLEAN;
    c.maximum = 1;
    c.value = on;
    return c;
  }
  static Control Integer(uint32_t id, int32_t minimum, int32_t maximum, int32_t step,
                         int32_t value) {
    Control c;
    c.id = id;
    c.minimum = minimum;
    c.maximum = maximum;
    c.step = step;
    c.value = value;
    return c;
  }
  static Control Menu(uint32_t id, std::vector<int32_t> items, int32_t value) {
    Control c;
    c.id = id;
    c.type = V4L2_CTRL_TYPE_MENU;
    c.minimum = *std::min_element(items.begin(), items.end());
    c.maximum = *std::max_element(items.begin(), items.end());
    c.menu = std::move(items);
    c.value = value;
    return c;
  }
  // While the automatic `auto_id` runs, G_CTRL reads `chosen`.
  Control FollowingAuto(uint32_t auto_id, int32_t chosen) const {
    Control c = *this;
    c.follows_auto = auto_id;
    c.auto_value = chosen;
    return c;
  }
};

// One /dev/video* node. The test sets the configuration fields before opening it; the rest is
// the state the ioctls keep, and counters the tests assert on.
struct Device {
  // Configuration.
  std::string path;
  std::string card = "Fake Cam";
  std::string driver = "fakevid";
  std::string bus_info = "usb-fake-1";
  uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING | V4L2_CAP_DEVICE_CAPS;
  uint32_t device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<uint32_t> formats = {V4L2_PIX_FMT_NV12};
  int fixed_width = 0;  // when set, S_FMT answers this size whatever was asked
  int fixed_height = 0;
  int line_padding = 0;  // bytesperline = natural line length + this
  bool has_parm = true;  // G_PARM / S_PARM supported; rates are rounded to 15 or 30
  int open_errno = 0;    // open() fails with this
  int dqbuf_errno = 0;   // DQBUF fails with this
  bool present = true;   // false: unplugged (open ENOENT, ioctl ENODEV, poll POLLERR | POLLHUP)
  std::vector<Control> controls;  // none by default: a camera with no controls

  // State.
  uint32_t pixelformat = 0;
  int width = 0;
  int height = 0;
  int bytesperline = 0;
  int sizeimage = 0;
  uint32_t fps = 30;
  std::vector<Buffer> buffers;
  std::vector<std::vector<uint8_t>> retired;  // buffers of before a replug, until unmapped
  bool streaming = false;
  uint64_t next_order = 0;
  uint32_t next_sequence = 0;
  int generation = 0;  // fds opened before a replug stay dead
  int owner_fd = -1;   // the fd that requested the buffers; closing it frees them

  // Counters.
  int opens = 0;
  int closes = 0;
  int mmaps = 0;
  int munmaps = 0;
  int polls = 0;
  int last_poll_timeout = -2;
  int streamons = 0;
  int streamoffs = 0;
  uint32_t requested_buffers = 0;
  std::vector<std::pair<uint32_t, int32_t>> set_ctrls;  // every S_CTRL that took, in order
  uint32_t captures = 0;  // frames Capture() filled; set_ctrls_at_capture says when each S_CTRL was
  std::vector<uint32_t> set_ctrls_at_capture;

  Control* FindControl(uint32_t id);

  int open_fds() const { return opens - closes; }

  void Unplug() { present = false; }
  // Buffers go when their owner closes or the device is replaced; mappings keep the memory.
  void FreeBuffers();
  void Replug();
};

// Registers a fake device with the interposers for the lifetime of the object (at most 8 at
// once). Declare it before the source under test so the source is destroyed first.
class Registered {
 public:
  explicit Registered(Device& d);
  ~Registered();
  Registered(const Registered&) = delete;
  Registered& operator=(const Registered&) = delete;

 private:
  Device& device_;
};

// Writes one frame's pixels into `memory` (d.sizeimage bytes) in the device's current format.
using Fill = void (*)(Device& d, uint8_t* memory, uint32_t sequence);

// What the hardware does: fill the oldest queued buffer and mark it done, with `flags` (e.g.
// V4L2_BUF_FLAG_ERROR) and the time TimestampUs(sequence). Returns its index, or -1 when no
// buffer is queued or the device is not streaming (the driver would drop the frame).
int Capture(Device& d, Fill fill, uint32_t flags = 0);

// The capture time Capture() stamps frame `sequence` with: 30 frames a second from t = 1000 s.
int64_t TimestampUs(uint32_t sequence);

// Index of the fake buffer that holds `p`, or -1 when `p` is not in any of d's buffers.
int BufferHolding(const Device& d, const uint8_t* p);

int CountInState(const Device& d, BufferState state);

}  // namespace fs::testing::fake_v4l2
