#include "fs/drivers/v4l2_source.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include "fs/base/frame_size.h"
#include "v4l2_controls.h"
#include "v4l2_ioctl.h"

namespace fs::drivers {
namespace {

constexpr uint32_t kCapture = V4L2_BUF_TYPE_VIDEO_CAPTURE;

// In order of preference: zero-copy 4:2:0 first, then the conversions.
constexpr std::array<uint32_t, 4> kPreferred = {V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_YUV420,
                                                V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
constexpr const char* kPreferredNames = "NV12, YU12, YUYV, GREY";
constexpr uint32_t kMaxFormatsListed = 64;

std::string FromKernel(const uint8_t* text, size_t capacity) {
  const char* s = reinterpret_cast<const char*>(text);
  return std::string(s, strnlen(s, capacity));
}

std::string FourccName(uint32_t fourcc) {
  std::string name;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0x7f);
    name += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  while (!name.empty() && name.back() == ' ') name.pop_back();
  if ((fourcc & (1u << 31)) != 0) name += "-BE";
  return name;
}

std::string Size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

int64_t MonotonicMs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<int64_t>(t.tv_sec) * 1000 + t.tv_nsec / 1000000;
}

v4l2_buffer MmapBuffer(uint32_t index) {
  v4l2_buffer b{};
  b.type = kCapture;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = index;
  return b;
}

// The formats VIDIOC_ENUM_FMT lists, in the driver's order (at most kMaxFormatsListed).
std::vector<uint32_t> OfferedFormats(int fd) {
  std::vector<uint32_t> offered;
  for (uint32_t i = 0; i < kMaxFormatsListed; ++i) {
    v4l2_fmtdesc desc{};
    desc.index = i;
    desc.type = kCapture;
    if (Xioctl(fd, VIDIOC_ENUM_FMT, &desc) < 0) break;
    offered.push_back(desc.pixelformat);
  }
  return offered;
}

// VIDIOC_S_FMT with each of kPreferred the device offers, in order, until the driver takes one
// as it is. Returns the format the driver settled on, or pixelformat 0 when it took none; an
// error only when the device is busy.
Result<v4l2_pix_format> SetPreferredFormat(int fd, int width, int height,
                                           const std::vector<uint32_t>& offered,
                                           const std::string& who) {
  for (const uint32_t want : kPreferred) {
    // A driver that enumerates nothing still gets asked; S_FMT says what it really took.
    if (!offered.empty() && std::find(offered.begin(), offered.end(), want) == offered.end()) {
      continue;
    }
    v4l2_format fmt{};
    fmt.type = kCapture;
    fmt.fmt.pix.width = static_cast<uint32_t>(std::max(width, 0));
    fmt.fmt.pix.height = static_cast<uint32_t>(std::max(height, 0));
    fmt.fmt.pix.pixelformat = want;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (Xioctl(fd, VIDIOC_S_FMT, &fmt) < 0) {
      if (errno == EBUSY) {
        return Status::Unavailable("cannot set a format on " + who +
                                   ": device busy (another program is using the camera; close it)");
      }
      continue;
    }
    if (fmt.fmt.pix.pixelformat == want) return fmt.fmt.pix;
  }
  return v4l2_pix_format{};
}

}  // namespace

V4l2Source::V4l2Source(const CameraOptions& options)
    : options_(options),
      path_(options.device.empty() ? kDefaultDevice : options.device),
      controls_(std::make_unique<V4l2Controls>()) {}

std::string V4l2Source::ControlsReport() const { return controls_->Notes(fd_); }
bool V4l2Source::controls_locked() const { return controls_->locked(); }

V4l2Source::~V4l2Source() { Teardown(); }


Result<std::unique_ptr<V4l2Source>> V4l2Source::Open(const CameraOptions& options) {
  auto source = std::unique_ptr<V4l2Source>(new V4l2Source(options));
  FS_TRY(source->Setup());  // on error the destructor unmaps and closes what Setup got to
  return source;
}

std::string V4l2Source::Who() const { return path_ + " (" + card_ + ")"; }

Status V4l2Source::Setup() {
  FS_TRY(OpenDevice());
  FS_TRY(NegotiateFormat());
  const double fps = NegotiateRate();
  controls_->Apply(fd_, options_.controls, fps);
  frames_at_setup_ = frames_;
  FS_TRY(MapBuffers());
  FS_TRY(StartStreaming());
  info_.name = "v4l2 " + Who();
  info_.controls = controls_->Notes();
  info_.width = width_;
  info_.height = height_;
  info_.fps = fps;
  info_.frame_count = -1;
  return {};
}

Status V4l2Source::OpenDevice() {
  const std::string& dev = path_;
  fd_ = ::open(dev.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENXIO || err == ENODEV) {
      return Status::NotFound("no camera at " + dev +
                              " (plug in a USB camera or set camera.device; `fingersight "
                              "list-cameras` lists what is there)");
    }
    if (err == EACCES || err == EPERM) {
      return Status::PermissionDenied("cannot open " + dev +
                                      ": permission denied (add the user to group video)");
    }
    if (err == EBUSY) {
      return Status::Unavailable("cannot open " + dev +
                                 ": device busy (another program is using the camera; close it)");
    }
    return Status::FromErrno(err, "cannot open " + dev + ": " + std::strerror(err) +
                                      " (check the camera and its cable)");
  }

  v4l2_capability cap{};
  if (Xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) {
    return Status::InvalidArgument(
        dev + " is not a V4L2 device (" + std::strerror(errno) +
        "; set camera.device to a camera, `fingersight list-cameras` lists them)");
  }
  card_ = FromKernel(cap.card, sizeof(cap.card));
  const std::string who = Who();
  const uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) {
    if ((caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0) {
      return Status::Unimplemented(
          who +
          " is a multi-planar capture device, which the v4l2 backend does not take (use the "
          "libcamera backend)");
    }
    return Status::InvalidArgument(
        who +
        " is not a video capture device (set camera.device to a capture node; `fingersight "
        "list-cameras` lists them)");
  }
  if ((caps & V4L2_CAP_STREAMING) == 0) {
    return Status::Unimplemented(
        who + " cannot stream (no streaming I/O; set camera.device to another camera)");
  }
  return {};
}

Status V4l2Source::NegotiateFormat() {
  // What the device offers, for choosing and for the error when nothing fits.
  const std::vector<uint32_t> offered = OfferedFormats(fd_);
  FS_TRY_ASSIGN(const v4l2_pix_format pix,
                SetPreferredFormat(fd_, options_.width, options_.height, offered, Who()));
  if (pix.pixelformat == 0) {
    std::string has;
    for (const uint32_t f : offered) has += (has.empty() ? "" : " ") + FourccName(f);
    if (has.empty()) has = "nothing listed";
    return Status::InvalidArgument(path_ + " offers none of " + kPreferredNames + " (it has: " +
                                   has + "; use a camera with uncompressed YUV output)");
  }
  return TakeFormat(pix.pixelformat, static_cast<int>(pix.width), static_cast<int>(pix.height),
                    static_cast<int>(pix.bytesperline));
}

Status V4l2Source::TakeFormat(uint32_t fourcc, int width, int height, int bytes_per_line) {
  const std::string& dev = path_;
  fourcc_ = fourcc;
  width_ = width;
  height_ = height;
  if (width_ > kMaxFrameWidth || height_ > kMaxFrameHeight) {
    return Status::OutOfRange(dev + ": frame size " + Size(width_, height_) + " is above the " +
                              Size(kMaxFrameWidth, kMaxFrameHeight) +
                              " maximum (set camera.width/height)");
  }
  if (width_ <= 0 || height_ <= 0 || width_ % 2 != 0 || height_ % 2 != 0) {
    return Status::InvalidArgument(dev + ": frame size " + Size(width_, height_) +
                                   " is not even; 4:2:0 needs an even width and height (set "
                                   "camera.width/height)");
  }
  const int min_line = fourcc_ == V4L2_PIX_FMT_YUYV ? 2 * width_ : width_;
  bytes_per_line_ = bytes_per_line == 0 ? min_line : bytes_per_line;
  if (bytes_per_line_ < min_line) {
    return Status::Internal(Who() + ": the driver reports " + std::to_string(bytes_per_line_) +
                            " bytes per line for " + std::to_string(width_) +
                            " pixels (driver bug; try another camera.width/height)");
  }
  const size_t line = static_cast<size_t>(bytes_per_line_);
  const size_t rows = static_cast<size_t>(height_);
  switch (fourcc_) {
    case V4L2_PIX_FMT_NV12:
      frame_bytes_ = line * rows + line * (rows / 2);
      break;
    case V4L2_PIX_FMT_YUV420:
      frame_bytes_ = line * rows + 2 * (line / 2) * (rows / 2);
      break;
    default:  // YUYV, GREY: one plane
      frame_bytes_ = line * rows;
      break;
  }
  const size_t pixels = static_cast<size_t>(width_) * rows;
  if (fourcc_ == V4L2_PIX_FMT_YUYV) {
    converted_.assign(pixels * 3 / 2, 0);
  } else if (fourcc_ == V4L2_PIX_FMT_GREY) {
    converted_.assign(pixels / 4, 128);
  } else {
    converted_.clear();
  }
  return {};
}

// Frame rate: drivers round to a mode they have, and G_PARM says which. Not every driver lets
// the rate be set; then it runs at its own, and the requested rate is what info() reports.
double V4l2Source::NegotiateRate() {
  double fps = options_.fps;
  v4l2_streamparm parm{};
  parm.type = kCapture;
  if (Xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 &&
      (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0 && options_.fps > 0) {
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator =
        static_cast<uint32_t>(std::lround(options_.fps * 1000));
    (void)Xioctl(fd_, VIDIOC_S_PARM, &parm);
  }
  parm = {};
  parm.type = kCapture;
  if (Xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0 &&
      parm.parm.capture.timeperframe.denominator > 0) {
    fps = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
          parm.parm.capture.timeperframe.numerator;
  }
  return fps;
}

Status V4l2Source::MapBuffers() {
  const std::string who = Who();
  v4l2_requestbuffers req{};
  req.count = static_cast<uint32_t>(std::clamp(options_.buffers, kMinBuffers, kMaxBuffers));
  req.type = kCapture;
  req.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(fd_, VIDIOC_REQBUFS, &req) < 0) {
    const int err = errno;
    if (err == EINVAL) {
      return Status::Unimplemented(
          who + " does not support mmap streaming (set camera.device to another camera)");
    }
    if (err == EBUSY) {
      return Status::Unavailable("cannot get buffers from " + who +
                                 ": device busy (another program is using the camera; close it)");
    }
    return Status::ResourceExhausted(who + ": cannot get buffers: " + std::strerror(err) +
                                     " (lower camera.buffers or camera.width/height)");
  }
  if (req.count < static_cast<uint32_t>(kMinBuffers)) {
    return Status::ResourceExhausted(who + ": the driver gave " + std::to_string(req.count) +
                                     " buffers, at least 2 are needed (free memory or lower "
                                     "camera.width/height)");
  }
  buffers_.resize(req.count);  // every buffer the driver made belongs to the stream: map them all
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b = MmapBuffer(i);
    if (Xioctl(fd_, VIDIOC_QUERYBUF, &b) < 0) {
      return Status::FromErrno(errno, who + ": cannot query buffer " + std::to_string(i) + ": " +
                                          std::strerror(errno) + " (replug the camera)");
    }
    if (b.length < frame_bytes_) {
      return Status::Internal(who + ": the driver's buffers hold " + std::to_string(b.length) +
                              " bytes, a " + Size(width_, height_) + " " + FourccName(fourcc_) +
                              " frame needs " + std::to_string(frame_bytes_) +
                              " (driver bug; try another camera.width/height)");
    }
    void* data = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (data == MAP_FAILED) {
      return Status::ResourceExhausted(who + ": cannot map buffer " + std::to_string(i) + ": " +
                                       std::strerror(errno) + " (lower camera.buffers)");
    }
    buffers_[i] = {static_cast<uint8_t*>(data), b.length};
  }
  return {};
}

Status V4l2Source::StartStreaming() {
  FS_TRY(QueueAll());
  int type = kCapture;
  if (Xioctl(fd_, VIDIOC_STREAMON, &type) < 0) {
    const int err = errno;
    if (err == ENOSPC) {
      return Status::ResourceExhausted(
          Who() + ": not enough USB bandwidth for " + Size(width_, height_) +
          " (lower camera.width/height or camera.fps, or use another USB port)");
    }
    return Status::FromErrno(
        err, Who() + ": cannot start streaming: " + std::strerror(err) + " (replug the camera)");
  }
  streaming_ = true;
  return {};
}

void V4l2Source::Teardown() {
  if (fd_ >= 0 && streaming_) {
    int type = kCapture;
    (void)Xioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  lent_ = -1;
  for (const Buffer& b : buffers_) {
    if (b.data != nullptr) ::munmap(b.data, b.length);
  }
  buffers_.clear();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status V4l2Source::QueueAll() {
  for (size_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer b = MmapBuffer(static_cast<uint32_t>(i));
    if (Xioctl(fd_, VIDIOC_QBUF, &b) < 0) {
      return Status::FromErrno(errno, Who() + ": cannot queue buffer " + std::to_string(i) + ": " +
                                          std::strerror(errno) + " (replug the camera)");
    }
  }
  return {};
}

ReadResult V4l2Source::Read(Frame& frame) {
  if (fd_ < 0 || !streaming_) {
    if (error_.empty()) error_ = info_.name + " is not streaming (restart it)";
    return ReadResult::kError;
  }
  if (lent_ >= 0) {
    v4l2_buffer b = MmapBuffer(static_cast<uint32_t>(lent_));
    lent_ = -1;
    if (Xioctl(fd_, VIDIOC_QBUF, &b) < 0) return Fail("VIDIOC_QBUF", errno);
  }
  const int64_t deadline = MonotonicMs() + options_.timeout_ms;
  int wait_ms = options_.timeout_ms;
  for (;;) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, wait_ms);
    if (r < 0) {
      if (errno == EINTR) return ReadResult::kTimeout;
      return Fail("poll", errno);
    }
    if (r == 0) return ReadResult::kTimeout;

    // Take everything the driver has finished; keep the newest, give the rest straight back.
    int newest = -1;
    v4l2_buffer kept{};
    for (;;) {
      v4l2_buffer b = MmapBuffer(0);
      if (Xioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
        if (errno == EAGAIN) break;
        return Fail("VIDIOC_DQBUF", errno);
      }
      if (b.index >= buffers_.size()) return Fail("VIDIOC_DQBUF", EINVAL);
      const bool bad =
          (b.flags & V4L2_BUF_FLAG_ERROR) != 0 || (b.bytesused != 0 && b.bytesused < frame_bytes_);
      int give_back = static_cast<int>(b.index);
      if (bad) {
        ++corrupt_;
      } else {
        if (newest >= 0) ++dropped_;
        std::swap(give_back, newest);
        kept = b;
      }
      if (give_back >= 0) {
        v4l2_buffer q = MmapBuffer(static_cast<uint32_t>(give_back));
        if (Xioctl(fd_, VIDIOC_QBUF, &q) < 0) return Fail("VIDIOC_QBUF", errno);
      }
    }
    if (newest >= 0) {
      lent_ = newest;
      const int64_t t_us = static_cast<int64_t>(kept.timestamp.tv_sec) * 1000000 +
                           static_cast<int64_t>(kept.timestamp.tv_usec);
      Lend(newest, t_us, kept.sequence, frame);
      ++frames_;
      controls_->OnFrame(fd_, frames_ - frames_at_setup_);
      return ReadResult::kFrame;
    }
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) return Fail("poll", EIO);
    // Woken with nothing usable (only corrupt buffers): wait out the rest of the timeout.
    wait_ms = static_cast<int>(std::max<int64_t>(0, deadline - MonotonicMs()));
    if (wait_ms == 0) return ReadResult::kTimeout;
  }
}

ReadResult V4l2Source::Fail(const char* what, int err) {
  const std::string who = path_ + " (" + card_ + ")";
  if (err == ENODEV || err == ENXIO) {
    error_ = who + " was unplugged or lost power (reconnect the camera)";
  } else if (err == EIO) {
    error_ = who + ": capture failed with an I/O error (check the camera's cable and power)";
  } else {
    error_ = who + ": " + what + " failed: " + std::strerror(err) + " (replug the camera)";
  }
  return ReadResult::kError;
}

void V4l2Source::Lend(int index, int64_t timestamp_us, uint32_t sequence, Frame& frame) {
  const uint8_t* base = buffers_[static_cast<size_t>(index)].data;
  const size_t line = static_cast<size_t>(bytes_per_line_);
  const size_t rows = static_cast<size_t>(height_);
  frame.width = width_;
  frame.height = height_;
  frame.timestamp_us = timestamp_us;
  frame.sequence = sequence;
  switch (fourcc_) {
    case V4L2_PIX_FMT_NV12:
      frame.format = PixelFormat::kNv12;
      frame.y = base;
      frame.y_stride = bytes_per_line_;
      frame.u = base + line * rows;
      frame.v = frame.u + 1;
      frame.chroma_stride = bytes_per_line_;
      break;
    case V4L2_PIX_FMT_YUV420:
      // Single-plane YU12: the chroma planes have half the luma line length (V4L2 spec).
      frame.format = PixelFormat::kI420;
      frame.y = base;
      frame.y_stride = bytes_per_line_;
      frame.u = base + line * rows;
      frame.v = frame.u + (line / 2) * (rows / 2);
      frame.chroma_stride = bytes_per_line_ / 2;
      break;
    case V4L2_PIX_FMT_YUYV: {
      ConvertYuyv(base);
      const size_t pixels = static_cast<size_t>(width_) * rows;
      frame.format = PixelFormat::kI420;
      frame.y = converted_.data();
      frame.y_stride = width_;
      frame.u = converted_.data() + pixels;
      frame.v = frame.u + pixels / 4;
      frame.chroma_stride = width_ / 2;
      break;
    }
    default:  // GREY: no colour, so both chroma planes are the one constant-128 plane
      frame.format = PixelFormat::kI420;
      frame.y = base;
      frame.y_stride = bytes_per_line_;
      frame.u = converted_.data();
      frame.v = converted_.data();
      frame.chroma_stride = width_ / 2;
      break;
  }
}

// YUYV (4:2:2, Y0 U Y1 V per pixel pair) to I420 in one pass over each pair of rows: luma is
// copied, chroma is the rounded average of the two rows' samples, (top + bottom + 1) / 2.
void V4l2Source::ConvertYuyv(const uint8_t* src) {
  const size_t w = static_cast<size_t>(width_);
  const size_t h = static_cast<size_t>(height_);
  const size_t line = static_cast<size_t>(bytes_per_line_);
  uint8_t* y_out = converted_.data();
  uint8_t* u_out = y_out + w * h;
  uint8_t* v_out = u_out + (w / 2) * (h / 2);
  for (size_t row = 0; row < h; row += 2) {
    const uint8_t* top = src + row * line;
    const uint8_t* bottom = top + line;
    uint8_t* y_top = y_out + row * w;
    uint8_t* y_bottom = y_top + w;
    uint8_t* u_row = u_out + (row / 2) * (w / 2);
    uint8_t* v_row = v_out + (row / 2) * (w / 2);
    for (size_t pair = 0; pair < w / 2; ++pair) {
      const uint8_t* t = top + 4 * pair;
      const uint8_t* b = bottom + 4 * pair;
      y_top[2 * pair] = t[0];
      y_top[2 * pair + 1] = t[2];
      y_bottom[2 * pair] = b[0];
      y_bottom[2 * pair + 1] = b[2];
      u_row[pair] = static_cast<uint8_t>((t[1] + b[1] + 1) >> 1);
      v_row[pair] = static_cast<uint8_t>((t[3] + b[3] + 1) >> 1);
    }
  }
}

Status V4l2Source::Restart() {
  lent_ = -1;
  if (fd_ >= 0) {
    // STREAMOFF returns every buffer to the application, so all can be queued again.
    int type = kCapture;
    if (Xioctl(fd_, VIDIOC_STREAMOFF, &type) == 0) {
      streaming_ = false;
      if (QueueAll().ok() && Xioctl(fd_, VIDIOC_STREAMON, &type) == 0) {
        streaming_ = true;
        error_.clear();
        return {};
      }
    }
  }
  // The device went away (or will not restart in place): open the path again, as at Open().
  const int width = info_.width;
  const int height = info_.height;
  Teardown();
  Status status = Setup();
  if (status.ok() && (width_ != width || height_ != height)) {
    status = Status::InvalidArgument(
        info_.name + " came back at " + Size(width_, height_) + ", not the " + Size(width, height) +
        " the run started with (set camera.width/height to a size it offers)");
  }
  if (!status.ok()) {
    Teardown();
    error_ = status.message();
    return status;
  }
  error_.clear();
  return {};
}

std::vector<CameraDescription> V4l2Source::List() { return List(kDeviceDir); }

std::vector<CameraDescription> V4l2Source::List(const std::string& dir) {
  // video0, video1, ..., video10 in numeric order.
  std::vector<std::pair<long, std::string>> nodes;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("video", 0) != 0) continue;
    const std::string digits = name.substr(5);
    const bool numbered =
        !digits.empty() && digits.size() < 9 &&
        std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
    nodes.emplace_back(numbered ? std::stol(digits) : LONG_MAX, entry.path().string());
  }
  std::sort(nodes.begin(), nodes.end());

  std::vector<CameraDescription> cameras;
  for (const auto& [number, path] : nodes) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;
    v4l2_capability cap{};
    const bool queried = Xioctl(fd, VIDIOC_QUERYCAP, &cap) == 0;
    const std::string controls = queried ? V4l2Controls::Offered(fd) : "";
    ::close(fd);
    if (!queried) continue;
    const uint32_t caps =
        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
    if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) continue;
    cameras.push_back({"v4l2", path,
                       FromKernel(cap.card, sizeof(cap.card)) + " (" +
                           FromKernel(cap.driver, sizeof(cap.driver)) + ", " +
                           FromKernel(cap.bus_info, sizeof(cap.bus_info)) + ")",
                       controls});
  }
  return cameras;
}

}  // namespace fs::drivers
