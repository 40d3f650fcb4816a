// The fake V4L2 kernel (see fake_v4l2_kernel.h): the model of a capture device, and the
// interposers that route the driver's libc calls for registered devices to it.
#undef _FORTIFY_SOURCE  // the interposers below replace open() and poll(), not their wrappers

#include "support/fake_v4l2_kernel.h"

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
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace fs::testing::fake_v4l2 {
namespace {

constexpr uint32_t kOffsetStep = 1u << 16;  // QUERYBUF m.offset of buffer i is i * kOffsetStep
constexpr int kMaxDevices = 8;
constexpr int kMaxFds = 32;
constexpr int kMaxMappings = 128;
constexpr uint32_t kMinDriverBuffers = 2;
constexpr uint32_t kMaxDriverBuffers = 8;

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

int QueryCap(const Device& d, v4l2_capability* cap) {
  *cap = {};
  Copy(d.driver, cap->driver, sizeof(cap->driver));
  Copy(d.card, cap->card, sizeof(cap->card));
  Copy(d.bus_info, cap->bus_info, sizeof(cap->bus_info));
  cap->capabilities = d.capabilities;
  cap->device_caps = d.device_caps;
  return 0;
}

int EnumFormat(const Device& d, v4l2_fmtdesc* desc) {
  if (desc->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || desc->index >= d.formats.size()) {
    return Fail(EINVAL);
  }
  desc->pixelformat = d.formats[desc->index];
  return 0;
}

int SetFormat(Device& d, v4l2_format* fmt) {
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

// G_PARM, and S_PARM (set == true), which rounds the rate to 15 or 30.
int Parm(Device& d, bool set, v4l2_streamparm* parm) {
  if (!d.has_parm) return Fail(ENOTTY);
  if (parm->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return Fail(EINVAL);
  v4l2_fract& tpf = parm->parm.capture.timeperframe;
  if (set && tpf.numerator > 0) {
    d.fps = static_cast<double>(tpf.denominator) / tpf.numerator < 22.5 ? 15 : 30;
  }
  parm->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
  tpf = {1, d.fps};
  return 0;
}

int RequestBuffers(Device& d, int fd, v4l2_requestbuffers* req) {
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

// DQBUF: the oldest done buffer, or EAGAIN.
int Dequeue(Device& d, v4l2_buffer* buf) {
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

// QUERYBUF, QBUF and DQBUF.
int BufferIoctl(Device& d, unsigned long request, v4l2_buffer* buf) {
  if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->memory != V4L2_MEMORY_MMAP) {
    return Fail(EINVAL);
  }
  if (request == VIDIOC_DQBUF) return Dequeue(d, buf);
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

// Whether the automatic `auto_id` is on: any non-zero boolean, any exposure menu but manual.
bool AutoOn(Device& d, uint32_t auto_id) {
  const Control* a = d.FindControl(auto_id);
  if (a == nullptr) return false;
  return auto_id == V4L2_CID_EXPOSURE_AUTO ? a->value != V4L2_EXPOSURE_MANUAL : a->value != 0;
}

int QueryControl(Device& d, v4l2_queryctrl* q) {
  const Control* c = d.FindControl(q->id);
  if (c == nullptr) return Fail(EINVAL);
  q->type = c->type;
  q->minimum = c->minimum;
  q->maximum = c->maximum;
  q->step = static_cast<uint32_t>(c->step);
  q->default_value = c->value;
  q->flags = c->flags;
  std::snprintf(reinterpret_cast<char*>(q->name), sizeof(q->name), "control %x", c->id);
  return 0;
}

int QueryMenu(Device& d, v4l2_querymenu* m) {
  const Control* c = d.FindControl(m->id);
  if (c == nullptr || c->type != V4L2_CTRL_TYPE_MENU) return Fail(EINVAL);
  const int32_t index = static_cast<int32_t>(m->index);
  if (std::find(c->menu.begin(), c->menu.end(), index) == c->menu.end()) return Fail(EINVAL);
  std::snprintf(reinterpret_cast<char*>(m->name), sizeof(m->name), "item %d", index);
  return 0;
}

int GetControl(Device& d, v4l2_control* ctrl) {
  const Control* c = d.FindControl(ctrl->id);
  if (c == nullptr || (c->flags & V4L2_CTRL_FLAG_DISABLED) != 0) return Fail(EINVAL);
  ctrl->value = c->follows_auto != 0 && AutoOn(d, c->follows_auto) ? c->auto_value : c->value;
  return 0;
}

int SetControl(Device& d, v4l2_control* ctrl) {
  Control* c = d.FindControl(ctrl->id);
  if (c == nullptr || (c->flags & V4L2_CTRL_FLAG_DISABLED) != 0) return Fail(EINVAL);
  if ((c->flags & V4L2_CTRL_FLAG_READ_ONLY) != 0) return Fail(EACCES);
  int32_t v = ctrl->value;
  if (c->type == V4L2_CTRL_TYPE_INTEGER) {
    v = std::clamp(v, c->minimum, c->maximum);
    if (c->step > 1) v = c->minimum + (v - c->minimum) / c->step * c->step;
  } else if (c->type == V4L2_CTRL_TYPE_MENU) {
    if (std::find(c->menu.begin(), c->menu.end(), v) == c->menu.end()) return Fail(EINVAL);
  } else if (v < c->minimum || v > c->maximum) {
    return Fail(EINVAL);
  }
  c->value = v;
  ctrl->value = v;
  d.set_ctrls.emplace_back(c->id, v);
  d.set_ctrls_at_capture.push_back(d.captures);
  return 0;
}

int Ioctl(Device& d, int fd, unsigned long request, void* arg) {
  switch (request) {
    case VIDIOC_QUERYCAP:
      return QueryCap(d, static_cast<v4l2_capability*>(arg));
    case VIDIOC_ENUM_FMT:
      return EnumFormat(d, static_cast<v4l2_fmtdesc*>(arg));
    case VIDIOC_S_FMT:
      return SetFormat(d, static_cast<v4l2_format*>(arg));
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM:
      return Parm(d, request == VIDIOC_S_PARM, static_cast<v4l2_streamparm*>(arg));
    case VIDIOC_REQBUFS:
      return RequestBuffers(d, fd, static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF:
    case VIDIOC_DQBUF:
      return BufferIoctl(d, request, static_cast<v4l2_buffer*>(arg));
    case VIDIOC_STREAMON:
      if (d.buffers.empty()) return Fail(EINVAL);
      d.streaming = true;
      ++d.streamons;
      return 0;
    case VIDIOC_QUERYCTRL:
      return QueryControl(d, static_cast<v4l2_queryctrl*>(arg));
    case VIDIOC_QUERYMENU:
      return QueryMenu(d, static_cast<v4l2_querymenu*>(arg));
    case VIDIOC_G_CTRL:
      return GetControl(d, static_cast<v4l2_control*>(arg));
    case VIDIOC_S_CTRL:
      return SetControl(d, static_cast<v4l2_control*>(arg));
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

}  // namespace

void Device::FreeBuffers() {
  for (Buffer& b : buffers) retired.push_back(std::move(b.memory));
  buffers.clear();
  streaming = false;
  owner_fd = -1;
}

Control* Device::FindControl(uint32_t id) {
  for (Control& c : controls) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

void Device::Replug() {
  present = true;
  ++generation;
  FreeBuffers();
  next_sequence = 0;
}

Registered::Registered(Device& d) : device_(d) {
  // The log of S_CTRLs must not allocate on the frame path of the driver under test.
  d.set_ctrls.reserve(256);
  d.set_ctrls_at_capture.reserve(256);
  for (Device*& slot : g_devices) {
    if (slot == nullptr) {
      slot = &d;
      return;
    }
  }
  ADD_FAILURE() << "too many fake devices";
}

Registered::~Registered() {
  for (Device*& slot : g_devices) {
    if (slot == &device_) slot = nullptr;
  }
}

int Capture(Device& d, Fill fill, uint32_t flags) {
  Buffer* oldest = nullptr;
  for (Buffer& b : d.buffers) {
    if (b.state == BufferState::kQueued && (oldest == nullptr || b.order < oldest->order)) {
      oldest = &b;
    }
  }
  if (!d.streaming || oldest == nullptr) return -1;
  const uint32_t sequence = d.next_sequence++;
  ++d.captures;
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

int BufferHolding(const Device& d, const uint8_t* p) {
  for (size_t i = 0; i < d.buffers.size(); ++i) {
    const uint8_t* begin = d.buffers[i].memory.data();
    if (p >= begin && p < begin + d.buffers[i].memory.size()) return static_cast<int>(i);
  }
  return -1;
}

int CountInState(const Device& d, BufferState state) {
  return static_cast<int>(std::count_if(d.buffers.begin(), d.buffers.end(),
                                        [state](const Buffer& b) { return b.state == state; }));
}

}  // namespace fs::testing::fake_v4l2

namespace fake = fs::testing::fake_v4l2;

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
