// V4l2Source at the kernel boundary. The host has no cameras, so this executable defines open,
// open64, close, ioctl, mmap, mmap64, munmap and poll itself (ELF interposition: the driver's
// calls land here, not in libc). Paths and fds of registered fake devices are served by a small
// V4L2 model below; everything else is forwarded to libc through dlsym(RTLD_NEXT, ...).
//
// The fake device fills buffers the way a capture driver does: Capture() takes the oldest queued
// buffer, writes a known pattern, stamps sequence and time and marks it done; DQBUF hands done
// buffers back oldest first. The fake never sleeps: poll with nothing done is an instant timeout.
//
// support/heap_guard.cc is linked in too (it interposes malloc), so this is a binary of its own.
#undef _FORTIFY_SOURCE  // the interposers below replace open() and poll(), not their wrappers

#include "fs/drivers/v4l2_source.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "support/heap_guard.h"

namespace fake {

constexpr uint32_t kOffsetStep = 1u << 16;  // QUERYBUF m.offset of buffer i is i * kOffsetStep
constexpr int kMaxDevices = 8;
constexpr int kMaxFds = 32;
constexpr int kMaxMappings = 128;
constexpr uint32_t kMinDriverBuffers = 2;
constexpr uint32_t kMaxDriverBuffers = 8;

enum class BufferState { kDequeued, kQueued, kDone };

struct Buffer {
  std::vector<uint8_t> memory;  // what mmap hands out
  BufferState state = BufferState::kDequeued;
  uint64_t order = 0;  // when it was queued or done: both queues are FIFO, as in the kernel
  uint32_t sequence = 0;
  uint32_t flags = 0;
  timeval timestamp{};
};

// One /dev/video* node. The test sets the configuration fields before Open; the rest is the
// state the ioctls below keep, and counters the tests assert on.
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

  int open_fds() const { return opens - closes; }

  void Unplug() { present = false; }
  // Buffers go when their owner closes or the device is replaced; mappings keep the memory.
  void FreeBuffers() {
    for (Buffer& b : buffers) retired.push_back(std::move(b.memory));
    buffers.clear();
    streaming = false;
    owner_fd = -1;
  }
  void Replug() {
    present = true;
    ++generation;
    FreeBuffers();
    next_sequence = 0;
  }
};

struct FdEntry {
  int fd = -1;
  Device* device = nullptr;
  int generation = 0;
};

struct Mapping {
  const void* address = nullptr;
  Device* device = nullptr;
};

// Plain arrays, trivially destructible: the interposers also run before main and after exit.
Device* g_devices[kMaxDevices];
FdEntry g_fds[kMaxFds];
Mapping g_mappings[kMaxMappings];

template <typename F>
F Real(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

int RealOpen(const char* path, int flags, mode_t mode) {
  static const auto real = Real<int (*)(const char*, int, ...)>("open");
  return real(path, flags, mode);
}

Device* DeviceAt(const char* path) {
  if (path == nullptr) return nullptr;
  for (Device* d : g_devices) {
    if (d != nullptr && d->path == path) return d;
  }
  return nullptr;
}

FdEntry* EntryFor(int fd) {
  if (fd < 0) return nullptr;
  for (FdEntry& e : g_fds) {
    if (e.device != nullptr && e.fd == fd) return &e;
  }
  return nullptr;
}

int Fail(int err) {
  errno = err;
  return -1;
}

int FakeOpen(Device& d) {
  if (d.open_errno != 0) return Fail(d.open_errno);
  if (!d.present) return Fail(ENOENT);
  // A real fd, so its number is unique in the process.
  const int fd = RealOpen("/dev/null", O_RDWR | O_CLOEXEC, 0);
  if (fd < 0) return fd;
  for (FdEntry& e : g_fds) {
    if (e.device == nullptr) {
      e = {fd, &d, d.generation};
      ++d.opens;
      return fd;
    }
  }
  static const auto real_close = Real<int (*)(int)>("close");
  real_close(fd);
  return Fail(EMFILE);
}

void Copy(const std::string& from, uint8_t* to, size_t capacity) {
  std::memset(to, 0, capacity);
  std::memcpy(to, from.data(), std::min(from.size(), capacity - 1));
}

int NaturalLine(uint32_t format, int width) {
  return format == V4L2_PIX_FMT_YUYV ? 2 * width : width;
}

int ImageSize(uint32_t format, int line, int height) {
  switch (format) {
    case V4L2_PIX_FMT_NV12:
      return line * height + line * (height / 2);
    case V4L2_PIX_FMT_YUV420:
      return line * height + 2 * (line / 2) * (height / 2);
    default:
      return line * height;
  }
}

int Ioctl(Device& d, int fd, unsigned long request, void* arg) {
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      *cap = {};
      Copy(d.driver, cap->driver, sizeof(cap->driver));
      Copy(d.card, cap->card, sizeof(cap->card));
      Copy(d.bus_info, cap->bus_info, sizeof(cap->bus_info));
      cap->capabilities = d.capabilities;
      cap->device_caps = d.device_caps;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* desc = static_cast<v4l2_fmtdesc*>(arg);
      if (desc->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || desc->index >= d.formats.size()) {
        return Fail(EINVAL);
      }
      desc->pixelformat = d.formats[desc->index];
      return 0;
    }
    case VIDIOC_S_FMT: {
      auto* fmt = static_cast<v4l2_format*>(arg);
      if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return Fail(EINVAL);
      if (d.streaming || !d.buffers.empty()) return Fail(EBUSY);
      v4l2_pix_format& pix = fmt->fmt.pix;
      // Like real drivers: an unknown format is replaced, not refused.
      const bool known =
          std::find(d.formats.begin(), d.formats.end(), pix.pixelformat) != d.formats.end();
      d.pixelformat = known ? pix.pixelformat : d.formats.front();
      d.width = d.fixed_width > 0 ? d.fixed_width : static_cast<int>(pix.width);
      d.height = d.fixed_height > 0 ? d.fixed_height : static_cast<int>(pix.height);
      d.bytesperline = NaturalLine(d.pixelformat, d.width) + d.line_padding;
      d.sizeimage = ImageSize(d.pixelformat, d.bytesperline, d.height);
      pix.pixelformat = d.pixelformat;
      pix.width = static_cast<uint32_t>(d.width);
      pix.height = static_cast<uint32_t>(d.height);
      pix.bytesperline = static_cast<uint32_t>(d.bytesperline);
      pix.sizeimage = static_cast<uint32_t>(d.sizeimage);
      pix.field = V4L2_FIELD_NONE;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* parm = static_cast<v4l2_streamparm*>(arg);
      if (!d.has_parm) return Fail(ENOTTY);
      if (parm->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return Fail(EINVAL);
      v4l2_fract& tpf = parm->parm.capture.timeperframe;
      if (request == VIDIOC_S_PARM && tpf.numerator > 0) {
        d.fps = static_cast<double>(tpf.denominator) / tpf.numerator < 22.5 ? 15 : 30;
      }
      parm->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      tpf = {1, d.fps};
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* req = static_cast<v4l2_requestbuffers*>(arg);
      if (req->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || req->memory != V4L2_MEMORY_MMAP) {
        return Fail(EINVAL);
      }
      if (d.streaming) return Fail(EBUSY);
      for (const Mapping& m : g_mappings) {
        if (m.device == &d) return Fail(EBUSY);
      }
      if (d.owner_fd >= 0 && d.owner_fd != fd) return Fail(EBUSY);
      d.requested_buffers = req->count;
      d.owner_fd = req->count == 0 ? -1 : fd;
      const uint32_t count =
          req->count == 0 ? 0 : std::clamp(req->count, kMinDriverBuffers, kMaxDriverBuffers);
      d.buffers.clear();
      d.buffers.resize(count);
      for (Buffer& b : d.buffers) b.memory.assign(static_cast<size_t>(d.sizeimage), 0);
      req->count = count;
      return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF:
    case VIDIOC_DQBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->memory != V4L2_MEMORY_MMAP) {
        return Fail(EINVAL);
      }
      if (request == VIDIOC_DQBUF) {
        if (!d.streaming) return Fail(EINVAL);
        if (d.dqbuf_errno != 0) return Fail(d.dqbuf_errno);
        Buffer* oldest = nullptr;
        for (Buffer& b : d.buffers) {
          if (b.state == BufferState::kDone && (oldest == nullptr || b.order < oldest->order)) {
            oldest = &b;
          }
        }
        if (oldest == nullptr) return Fail(EAGAIN);
        oldest->state = BufferState::kDequeued;
        buf->index = static_cast<uint32_t>(oldest - d.buffers.data());
        buf->sequence = oldest->sequence;
        buf->timestamp = oldest->timestamp;
        buf->flags = oldest->flags | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
        buf->bytesused = static_cast<uint32_t>(d.sizeimage);
        buf->length = static_cast<uint32_t>(oldest->memory.size());
        return 0;
      }
      if (buf->index >= d.buffers.size()) return Fail(EINVAL);
      Buffer& b = d.buffers[buf->index];
      if (request == VIDIOC_QUERYBUF) {
        buf->length = static_cast<uint32_t>(b.memory.size());
        buf->m.offset = buf->index * kOffsetStep;
        return 0;
      }
      if (b.state != BufferState::kDequeued) return Fail(EINVAL);  // queued twice: a bug
      b.state = BufferState::kQueued;
      b.order = d.next_order++;
      return 0;
    }
    case VIDIOC_STREAMON:
      if (d.buffers.empty()) return Fail(EINVAL);
      d.streaming = true;
      ++d.streamons;
      return 0;
    case VIDIOC_STREAMOFF:
      d.streaming = false;
      ++d.streamoffs;
      for (Buffer& b : d.buffers) b.state = BufferState::kDequeued;
      return 0;
    default:
      return Fail(ENOTTY);
  }
}

int Poll(Device& d, int generation, pollfd& p, int timeout) {
  ++d.polls;
  d.last_poll_timeout = timeout;
  p.revents = 0;
  if (!d.present || generation != d.generation || !d.streaming) {
    p.revents = POLLERR | POLLHUP;
    return 1;
  }
  const bool done = std::any_of(d.buffers.begin(), d.buffers.end(),
                                [](const Buffer& b) { return b.state == BufferState::kDone; });
  if (!done && d.dqbuf_errno == 0) return 0;  // a timeout, without waiting for it
  p.revents = POLLIN | POLLRDNORM;
  return 1;
}

void* Mmap(FdEntry& e, size_t length, off_t offset) {
  Device& d = *e.device;
  const size_t index = static_cast<size_t>(offset) / kOffsetStep;
  if (!d.present || e.generation != d.generation) {
    errno = ENODEV;
    return MAP_FAILED;
  }
  if (static_cast<size_t>(offset) % kOffsetStep != 0 || index >= d.buffers.size() ||
      length > d.buffers[index].memory.size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  for (Mapping& m : g_mappings) {
    if (m.device == nullptr) {
      m = {d.buffers[index].memory.data(), &d};
      ++d.mmaps;
      return d.buffers[index].memory.data();
    }
  }
  errno = ENOMEM;
  return MAP_FAILED;
}

// What the hardware does: fill the oldest queued buffer and mark it done. Returns its index, or
// -1 when no buffer is queued (the driver would drop the frame).
template <typename Fill>
int Capture(Device& d, Fill fill, uint32_t flags = 0) {
  Buffer* oldest = nullptr;
  for (Buffer& b : d.buffers) {
    if (b.state == BufferState::kQueued && (oldest == nullptr || b.order < oldest->order)) {
      oldest = &b;
    }
  }
  if (!d.streaming || oldest == nullptr) return -1;
  const uint32_t sequence = d.next_sequence++;
  fill(d, oldest->memory.data(), sequence);
  oldest->state = BufferState::kDone;
  oldest->order = d.next_order++;
  oldest->sequence = sequence;
  oldest->flags = flags;
  oldest->timestamp = {static_cast<time_t>(1000 + sequence / 30),
                       static_cast<suseconds_t>((sequence % 30) * 33333)};
  return static_cast<int>(oldest - d.buffers.data());
}

int64_t TimestampUs(uint32_t sequence) {
  return (1000 + static_cast<int64_t>(sequence / 30)) * 1000000 + (sequence % 30) * 33333;
}

}  // namespace fake

// The interposers. Each serves registered fakes and forwards everything else to libc.
extern "C" {

int open(const char* path, int flags, ...) {
  mode_t mode = 0;
  if ((flags & O_CREAT) != 0 || (flags & O_TMPFILE) == O_TMPFILE) {
    va_list args;
    va_start(args, flags);
    mode = va_arg(args, mode_t);
    va_end(args);
  }
  if (fake::Device* d = fake::DeviceAt(path)) return fake::FakeOpen(*d);
  return fake::RealOpen(path, flags, mode);
}

int open64(const char* path, int flags, ...) {
  mode_t mode = 0;
  if ((flags & O_CREAT) != 0 || (flags & O_TMPFILE) == O_TMPFILE) {
    va_list args;
    va_start(args, flags);
    mode = va_arg(args, mode_t);
    va_end(args);
  }
  if (fake::Device* d = fake::DeviceAt(path)) return fake::FakeOpen(*d);
  static const auto real = fake::Real<int (*)(const char*, int, ...)>("open64");
  return real(path, flags, mode);
}

// _FORTIFY_SOURCE builds of the driver call these instead of open().
int __open_2(const char* path, int flags) { return open(path, flags); }
int __open64_2(const char* path, int flags) { return open64(path, flags); }

int close(int fd) {
  if (fake::FdEntry* e = fake::EntryFor(fd)) {
    fake::Device& d = *e->device;
    ++d.closes;
    if (d.owner_fd == fd && e->generation == d.generation) d.FreeBuffers();
    *e = {};
  }
  static const auto real = fake::Real<int (*)(int)>("close");
  return real(fd);
}

int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list args;
  va_start(args, request);
  void* arg = va_arg(args, void*);
  va_end(args);
  if (fake::FdEntry* e = fake::EntryFor(fd)) {
    fake::Device& d = *e->device;
    if (!d.present || e->generation != d.generation) return fake::Fail(ENODEV);
    return fake::Ioctl(d, fd, request, arg);
  }
  static const auto real = fake::Real<int (*)(int, unsigned long, ...)>("ioctl");
  return real(fd, request, arg);
}

void* mmap(void* address, size_t length, int prot, int flags, int fd, off_t offset) noexcept {
  if (fake::FdEntry* e = fake::EntryFor(fd)) return fake::Mmap(*e, length, offset);
  static const auto real = fake::Real<void* (*)(void*, size_t, int, int, int, off_t)>("mmap");
  return real(address, length, prot, flags, fd, offset);
}

void* mmap64(void* address, size_t length, int prot, int flags, int fd, off64_t offset) noexcept {
  if (fake::FdEntry* e = fake::EntryFor(fd)) return fake::Mmap(*e, length, offset);
  static const auto real = fake::Real<void* (*)(void*, size_t, int, int, int, off64_t)>("mmap64");
  return real(address, length, prot, flags, fd, offset);
}

int munmap(void* address, size_t length) noexcept {
  for (fake::Mapping& m : fake::g_mappings) {
    if (m.device != nullptr && m.address == address) {
      ++m.device->munmaps;
      m = {};
      return 0;
    }
  }
  static const auto real = fake::Real<int (*)(void*, size_t)>("munmap");
  return real(address, length);
}

// glibc declares poll's array write-only (access attribute); it is read here as the kernel does.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
int poll(pollfd* fds, nfds_t count, int timeout) {
  if (count == 1) {
    if (fake::FdEntry* e = fake::EntryFor(fds[0].fd)) {
      return fake::Poll(*e->device, e->generation, fds[0], timeout);
    }
  }
  static const auto real = fake::Real<int (*)(pollfd*, nfds_t, int)>("poll");
  return real(fds, count, timeout);
}
#pragma GCC diagnostic pop

int __poll_chk(pollfd* fds, nfds_t count, int timeout, size_t) { return poll(fds, count, timeout); }

}  // extern "C"

namespace fs {
namespace {

using drivers::CameraOptions;
using drivers::Frame;
using drivers::PixelFormat;
using drivers::ReadResult;
using Source = drivers::V4l2Source;

constexpr const char* kFakePath = "/dev/video-fake0";
constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr int kPadding = 16;  // every line has 16 bytes the frame must skip
constexpr uint8_t kPadByte = 0xEE;
constexpr int kBuffers = 4;

// Registers a fake device with the interposers for the lifetime of the object. Declare it before
// the source so the source is destroyed first.
class Registered {
 public:
  explicit Registered(fake::Device& d) : device_(d) {
    for (fake::Device*& slot : fake::g_devices) {
      if (slot == nullptr) {
        slot = &d;
        return;
      }
    }
    ADD_FAILURE() << "too many fake devices";
  }
  ~Registered() {
    for (fake::Device*& slot : fake::g_devices) {
      if (slot == &device_) slot = nullptr;
    }
  }
  Registered(const Registered&) = delete;
  Registered& operator=(const Registered&) = delete;

 private:
  fake::Device& device_;
};

// Known pixel values, different for every frame.
uint8_t LumaAt(int x, int y, uint32_t s) { return static_cast<uint8_t>(x * 7 + y * 3 + s * 11); }
uint8_t UAt(int cx, int cy, uint32_t s) { return static_cast<uint8_t>(cx * 5 + cy * 13 + s + 64); }
uint8_t VAt(int cx, int cy, uint32_t s) {
  return static_cast<uint8_t>(255 - cx * 3 - cy * 2 + s * 5);
}
// YUYV carries chroma on every row; the rows of a pair differ so averaging shows.
uint8_t U422At(int pair, int y, uint32_t s) { return static_cast<uint8_t>(pair * 9 + y * 17 + s); }
uint8_t V422At(int pair, int y, uint32_t s) {
  return static_cast<uint8_t>(200 - pair * 4 + y * 29 + s);
}

// Fills a buffer in the device's current format, padding bytes set to kPadByte.
void FillPattern(fake::Device& d, uint8_t* mem, uint32_t s) {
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

// Index of the fake buffer that holds `p`, or -1 when `p` is not in any mapped buffer.
int BufferHolding(const fake::Device& d, const uint8_t* p) {
  for (size_t i = 0; i < d.buffers.size(); ++i) {
    const uint8_t* begin = d.buffers[i].memory.data();
    if (p >= begin && p < begin + d.buffers[i].memory.size()) return static_cast<int>(i);
  }
  return -1;
}

int CountInState(const fake::Device& d, fake::BufferState state) {
  return static_cast<int>(
      std::count_if(d.buffers.begin(), d.buffers.end(),
                    [state](const fake::Buffer& b) { return b.state == state; }));
}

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
  // The message Open gives, after checking it left nothing open or mapped.
  std::string OpenError(const CameraOptions& options) {
    Result<std::unique_ptr<Source>> opened = Source::Open(options);
    EXPECT_FALSE(opened.ok()) << "Open must fail";
    EXPECT_EQ(cam_.open_fds(), 0) << "a failed Open must close the device";
    EXPECT_EQ(cam_.mmaps, cam_.munmaps) << "a failed Open must unmap what it mapped";
    return opened.status().message();
  }

  fake::Device cam_;
  Registered registered_{cam_};
  std::unique_ptr<Source> source_;  // last: destroyed before the device
};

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

TEST_F(V4l2Source, AsksForAtLeastTwoBuffersAndMapsAllTheDriverGives) {
  CameraOptions options = Options();
  options.buffers = 1;
  ASSERT_TRUE(Open(options));
  EXPECT_EQ(cam_.requested_buffers, 2u);
  EXPECT_EQ(source_->buffer_count(), 2);
  EXPECT_EQ(cam_.mmaps, 2);
  EXPECT_EQ(CountInState(cam_, fake::BufferState::kQueued), 2);
  EXPECT_TRUE(cam_.streaming);
}

TEST_F(V4l2Source, WithThreeBuffersReadyReadReturnsTheNewestAndRequeuesTheOthers) {
  OpenWith({V4L2_PIX_FMT_NV12});
  const int first = Capture();
  const int second = Capture();
  const int newest = Capture();
  ASSERT_GE(first, 0);
  ASSERT_GE(second, 0);
  ASSERT_GE(newest, 0);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);

  EXPECT_EQ(f.sequence, 2u);
  EXPECT_EQ(f.timestamp_us, fake::TimestampUs(2));
  EXPECT_EQ(BufferHolding(cam_, f.y), newest);
  EXPECT_EQ(f.y[0], LumaAt(0, 0, 2));
  EXPECT_EQ(source_->dropped(), 2u);
  EXPECT_EQ(source_->frames(), 1u);
  using fake::BufferState;
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(first)].state, BufferState::kQueued);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(second)].state, BufferState::kQueued);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(newest)].state, BufferState::kDequeued)
      << "the lent buffer stays out of the queue until the next Read";
  EXPECT_EQ(CountInState(cam_, BufferState::kQueued), kBuffers - 1);
}

TEST_F(V4l2Source, TheLentBufferIsRequeuedAtTheNextRead) {
  OpenWith({V4L2_PIX_FMT_NV12});
  const int lent = Capture();
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  ASSERT_EQ(cam_.buffers[static_cast<size_t>(lent)].state, fake::BufferState::kDequeued);
  EXPECT_EQ(source_->Read(f), ReadResult::kTimeout);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(lent)].state, fake::BufferState::kQueued);
  EXPECT_EQ(CountInState(cam_, fake::BufferState::kQueued), kBuffers);
}

TEST_F(V4l2Source, PollTimeoutGivesTimeoutAfterTheConfiguredWait) {
  OpenWith({V4L2_PIX_FMT_NV12});
  Frame f;
  EXPECT_EQ(source_->Read(f), ReadResult::kTimeout);
  EXPECT_EQ(cam_.last_poll_timeout, Options().timeout_ms);
  EXPECT_EQ(source_->frames(), 0u);
  Capture();
  EXPECT_EQ(source_->Read(f), ReadResult::kFrame) << "a timeout does not end the stream";
}

TEST_F(V4l2Source, CorruptBuffersAreRequeuedAndNotLent) {
  OpenWith({V4L2_PIX_FMT_NV12});
  const int good = Capture();
  const int corrupt = Capture(V4L2_BUF_FLAG_ERROR);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  EXPECT_EQ(BufferHolding(cam_, f.y), good);
  EXPECT_EQ(f.sequence, 0u);
  EXPECT_EQ(source_->corrupt(), 1u);
  EXPECT_EQ(source_->dropped(), 0u);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(corrupt)].state, fake::BufferState::kQueued);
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
  EXPECT_EQ(status.message(), missing);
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

TEST_F(V4l2Source, MapsEveryBufferOnceAtOpenAndNeverDuringAThousandReads) {
  OpenWith({V4L2_PIX_FMT_NV12});
  EXPECT_EQ(cam_.mmaps, kBuffers);
  constexpr int kReads = 1000;
  Frame f;
  for (int i = 0; i < kReads; ++i) {
    Capture();
    if (i % 3 == 0) Capture();  // sometimes two ready: one is dropped
    ASSERT_EQ(source_->Read(f), ReadResult::kFrame) << i;
    ASSERT_GE(BufferHolding(cam_, f.y), 0);
  }
  EXPECT_EQ(cam_.mmaps, kBuffers);
  EXPECT_EQ(cam_.munmaps, 0);
  EXPECT_EQ(source_->frames(), static_cast<uint64_t>(kReads));
  EXPECT_EQ(source_->dropped(), static_cast<uint64_t>((kReads + 2) / 3));
  EXPECT_EQ(cam_.opens, 1);

  source_.reset();
  EXPECT_EQ(cam_.munmaps, kBuffers);
  EXPECT_EQ(cam_.open_fds(), 0);
  EXPECT_EQ(cam_.streamoffs, 1) << "STREAMOFF before closing";
}

TEST_F(V4l2Source, ReadAllocatesNothingForAnyFormat) {
  for (const uint32_t format :
       {V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_YUV420, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY}) {
    source_.reset();
    OpenWith({format});
    constexpr int kReads = 200;
    int64_t allocations = 0;
    int frames = 0;
    Frame f;
    for (int i = 0; i < kReads; ++i) {
      Capture();
      if (i % 2 == 0) Capture();
      testing::ArmHeapGuard();
      frames += source_->Read(f) == ReadResult::kFrame;
      allocations += testing::DisarmHeapGuard();
    }
    testing::ArmHeapGuard();
    const ReadResult timeout = source_->Read(f);  // nothing ready
    allocations += testing::DisarmHeapGuard();
    EXPECT_EQ(timeout, ReadResult::kTimeout);
    EXPECT_EQ(frames, kReads);
    EXPECT_EQ(allocations, 0) << "format " << format;
  }
}

// Open errors: one line naming the device and the fix, and nothing left open.
TEST_F(V4l2Source, MissingDeviceSaysToPlugInACamera) {
  CameraOptions options = Options();
  options.device = "/dev/video-fake-missing";  // not a fake: the real open() says ENOENT
  EXPECT_EQ(OpenError(options),
            "no camera at /dev/video-fake-missing (plug in a USB camera or set camera.device; "
            "`fingersight list-cameras` lists what is there)");
}

TEST_F(V4l2Source, PermissionDeniedSaysToAddTheUserToGroupVideo) {
  cam_.open_errno = EACCES;
  EXPECT_EQ(OpenError(Options()),
            "cannot open /dev/video-fake0: permission denied (add the user to group video)");
}

TEST_F(V4l2Source, BusyDeviceSaysAnotherProgramHasIt) {
  cam_.open_errno = EBUSY;
  EXPECT_EQ(OpenError(Options()),
            "cannot open /dev/video-fake0: device busy (another program is using the camera; "
            "close it)");
}

TEST_F(V4l2Source, MetadataNodeIsNotACaptureDeviceByItsDeviceCaps) {
  // A UVC camera's second node: the physical device captures, this node only carries metadata.
  cam_.device_caps = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  EXPECT_EQ(OpenError(Options()),
            "/dev/video-fake0 (Fake Cam) is not a video capture device (set camera.device to a "
            "capture node; `fingersight list-cameras` lists them)");
}

TEST_F(V4l2Source, NoUsableFormatListsTheFormatsTheDeviceHas) {
  cam_.formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_H264};
  EXPECT_EQ(OpenError(Options()),
            "/dev/video-fake0 offers none of NV12, YU12, YUYV, GREY (it has: MJPG H264; use a "
            "camera with uncompressed YUV output)");
}

TEST_F(V4l2Source, FrameAboveTheMaximumSaysToSetTheSize) {
  cam_.fixed_width = 1920;  // the driver's only mode, whatever was asked
  cam_.fixed_height = 1080;
  EXPECT_EQ(OpenError(Options()),
            "/dev/video-fake0: frame size 1920x1080 is above the 1280x720 maximum (set "
            "camera.width/height)");
}

TEST_F(V4l2Source, OddFrameSizeSaysToSetAnEvenSize) {
  cam_.fixed_width = 642;
  cam_.fixed_height = 481;
  EXPECT_EQ(OpenError(Options()),
            "/dev/video-fake0: frame size 642x481 is not even; 4:2:0 needs an even width and "
            "height (set camera.width/height)");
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
  fake::Device video1 = video0;  // the same camera's metadata node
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
  for (const fake::Device* d : {&video0, &video1, &video10, &media0}) {
    EXPECT_EQ(d->open_fds(), 0) << d->path;
    EXPECT_EQ(d->mmaps, 0) << d->path;
  }
  EXPECT_EQ(media0.opens, 0) << "only video* nodes are looked at";
}

}  // namespace
}  // namespace fs
