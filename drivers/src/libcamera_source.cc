// fs_camera_libcamera.so: the libcamera camera source, loaded by libcamera_loader.cc.
//
// Written once for Debian 12's libcamera 0.0.3 and Raspberry Pi OS's 0.5 to 0.7, in the forms
// that compile on all of them: generateConfiguration() given a list of StreamRole (StreamRoles
// is gone since 0.1), FrameBuffer::planes() walked through `auto` (a vector, later a Span),
// Request::metadata() bound to a const ControlList& (const since 0.7), addBuffer() with two
// arguments, FrameDurationLimits as two int64_t, and a `default:` in every status switch.
//
// Buffers are allocated, mapped and attached to requests once at open. libcamera completes
// requests on its own thread; the callback keeps only the newest completed one and re-queues any
// older one the loop has not taken (a live camera should show the loop the latest frame, not a
// backlog). Read() takes the newest, re-queues the one it lent last time and returns a Frame that
// points into the mapped buffer.
//
// Cameras that offer no 4:2:0 (vimc gives only BGR888 / RGB888) are taken in packed RGB: Read()
// converts each frame into one I420 buffer allocated at configure time (rgb_to_i420.h),
// re-queues the camera's buffer at once and lends the I420 one.
#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/control_ids.h>
#include <libcamera/controls.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer.h>
#include <libcamera/framebuffer_allocator.h>
#include <ostream>  // before logging.h, which in 0.0.3 uses std::ostream without including it
#include <libcamera/logging.h>
#include <libcamera/property_ids.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <libcamera/version.h>
#include <linux/dma-buf.h>
#include <sys/ioctl.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "fs/base/frame_size.h"
#include "fs/base/status.h"
#include "fs/drivers/libcamera_module.h"
#include "libcamera_controls.h"
#include "log_tail.h"
#include "rgb_to_i420.h"

namespace fs::drivers {
namespace {

namespace lc = libcamera;

constexpr int kMinBuffers = 2;  // one lent to the loop, one being filled
constexpr int kMaxBuffers = 16;
constexpr const char* kNoCamera =
    "libcamera sees no camera (connect the camera ribbon and enable it, or use camera.source = "
    "\"v4l2\"; `fingersight list-cameras` lists what is there)";

std::string Errno(int negative_errno) { return std::strerror(-negative_errno); }

// libcamera logs INFO and WARN lines to stderr as it starts (version, missing IPA modules), and
// on some systems ERROR lines about things the ring does not use (0.4 without /dev/dma_heap);
// the ring's own one-line error is what the user should read. So only ERROR lines are logged,
// into a tail that PrintLibcameraLog() shows when opening a camera fails. A user who set
// LIBCAMERA_LOG_LEVELS or LIBCAMERA_LOG_FILE gets libcamera's own logging, as asked.
// Must run before the first CameraManager: libcamera reads the levels once, when it first logs.
LogTail& LibcameraLog() {
  static LogTail* const tail = new LogTail(4096);  // never freed: libcamera may log until exit
  return *tail;
}

void QuietLibcameraLogs() {
  if (std::getenv("LIBCAMERA_LOG_LEVELS") != nullptr ||
      std::getenv("LIBCAMERA_LOG_FILE") != nullptr) {
    return;
  }
  setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", /*overwrite=*/1);
  static std::ostream* const stream = new std::ostream(&LibcameraLog());
  lc::logSetStream(stream);
}

// What libcamera logged since the last failure, to stderr, before the ring's own error.
void PrintLibcameraLog() {
  const std::string text = LibcameraLog().Take();
  if (!text.empty()) std::fprintf(stderr, "libcamera logged:\n%s", text.c_str());
}

// libcamera allows one CameraManager per process; sources and listings share it, and the last
// user stops it.
class ManagerLease {
 public:
  static Result<std::unique_ptr<ManagerLease>> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (users_ == 0) {
      QuietLibcameraLogs();
      auto manager = std::make_unique<lc::CameraManager>();
      const int ret = manager->start();
      if (ret < 0) {
        return Status::Unavailable(
            "cannot start libcamera: " + Errno(ret) +
            " (check that libcamera is installed whole, or use camera.source = \"v4l2\")");
      }
      manager_ = manager.release();
    }
    ++users_;
    return std::unique_ptr<ManagerLease>(new ManagerLease());
  }
  ~ManagerLease() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (--users_ == 0) {
      manager_->stop();
      delete manager_;
      manager_ = nullptr;
    }
  }
  ManagerLease(const ManagerLease&) = delete;
  ManagerLease& operator=(const ManagerLease&) = delete;

  lc::CameraManager& manager() const { return *manager_; }

 private:
  ManagerLease() = default;
  static inline std::mutex mutex_;
  static inline int users_ = 0;
  static inline lc::CameraManager* manager_ = nullptr;
};

std::string CameraModel(const lc::Camera& camera) {
  const auto model = camera.properties().get(lc::properties::Model);
  return model ? std::string(*model) : std::string();
}

std::string CameraDescriptionText(const lc::Camera& camera) {
  std::string text = CameraModel(camera);
  if (text.empty()) text = "unknown sensor";
  const auto location = camera.properties().get(lc::properties::Location);
  if (location) {
    switch (*location) {
      case lc::properties::CameraLocationFront:
        text += ", front";
        break;
      case lc::properties::CameraLocationBack:
        text += ", back";
        break;
      case lc::properties::CameraLocationExternal:
        text += ", external";
        break;
      default:
        break;
    }
  }
  return text;
}

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Picks the camera options.device names; "" or "0" is the first.
Result<std::shared_ptr<lc::Camera>> PickCamera(lc::CameraManager& manager,
                                               const std::string& device) {
  const std::vector<std::shared_ptr<lc::Camera>> cameras = manager.cameras();
  if (cameras.empty()) return Status::NotFound(kNoCamera);
  if (device.empty()) return cameras.front();
  if (AllDigits(device) && device.size() <= 3) {
    const size_t index = std::stoul(device);
    if (index < cameras.size()) return cameras[index];
  }
  for (const auto& camera : cameras) {
    if (camera->id() == device) return camera;
  }
  std::string known;
  for (size_t i = 0; i < cameras.size(); ++i) {
    known += (i == 0 ? "" : ", ") + std::to_string(i) + " = " + cameras[i]->id() + " (" +
             CameraDescriptionText(*cameras[i]) + ")";
  }
  return Status::NotFound("no libcamera camera '" + device + "' (cameras: " + known +
                          "; set camera.device to an index or an id)");
}

struct Mapping {
  int fd = -1;
  size_t length = 0;
  uint8_t* data = nullptr;
};

// One buffer and the request that carries it, with the pointers Read() hands out.
struct Slot {
  std::unique_ptr<lc::Request> request;
  lc::FrameBuffer* buffer = nullptr;
  std::array<const uint8_t*, 3> planes = {};  // y, u (or uv), v
  std::array<int, 3> sync_fds = {-1, -1, -1};
  int sync_fd_count = 0;
};

void SyncBuffer(const Slot& slot, uint64_t flags) {
  // Best effort: makes CPU reads coherent where the kernel needs it; harmless where not.
  for (int i = 0; i < slot.sync_fd_count; ++i) {
    dma_buf_sync sync = {};
    sync.flags = flags | DMA_BUF_SYNC_READ;
    ioctl(slot.sync_fds[static_cast<size_t>(i)], DMA_BUF_IOCTL_SYNC, &sync);
  }
}

class LibcameraSource final : public CameraModuleSource {
 public:
  static Result<std::unique_ptr<LibcameraSource>> Open(const CameraOptions& options);
  ~LibcameraSource() override;

  const SourceInfo& info() const override { return info_; }
  ReadResult Read(Frame& frame) override;
  const std::string& last_error() const override { return *error_; }
  Status Restart() override;
  uint64_t dropped() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }
  std::string ControlsReport() const override;

 private:
  LibcameraSource() = default;
  Status Configure(const CameraOptions& options);
  // Configure()'s steps: the first of YUV420, NV12, BGR888, RGB888 the camera takes at the size
  // asked (sets format_, convert_, rgb_order_), and the controls for start(): the frame rate
  // and camera.* (libcamera_controls.h).
  Status ChooseFormat(lc::StreamConfiguration& stream, const CameraOptions& options);
  void SetStartControls(const CameraOptions& options);
  // The lock (camera.exposure / white_balance = lock): the callback watches the frames until
  // settle_ms has gone by and reads what the automatics chose; the next request re-queued carries
  // the automatics off and those values.
  void WatchSettling(lc::Request& request);
  void ApplyLockTo(lc::ControlList& controls);
  Status MapBuffers();
  // MapBuffers()'s steps: every dmabuf mapped once, then each slot's planes and request.
  Status MapDmabufs(const std::vector<std::unique_ptr<lc::FrameBuffer>>& buffers);
  Status SetUpSlot(size_t index, lc::FrameBuffer* buffer);
  Status StartAndQueue();
  void StopCamera();
  // Callback (with mutex_ held) or loop thread; a no-op once the loop has begun stopping.
  void Requeue(lc::Request* request);
  void OnRequestCompleted(lc::Request* request);
  void OnDisconnected();

  std::unique_ptr<ManagerLease> lease_;
  std::shared_ptr<lc::Camera> camera_;
  bool acquired_ = false;
  bool started_ = false;
  std::unique_ptr<lc::CameraConfiguration> config_;
  lc::Stream* stream_ = nullptr;
  std::unique_ptr<lc::FrameBufferAllocator> allocator_;
  std::vector<Mapping> mappings_;
  std::vector<Slot> slots_;
  std::unique_ptr<lc::ControlList> controls_;
  std::chrono::milliseconds timeout_{1000};
  // What Read() hands out, and the camera's bytes per row (first plane; chroma for 4:2:0).
  PixelFormat format_ = PixelFormat::kI420;
  int y_stride_ = 0;
  int chroma_stride_ = 0;
  // Packed RGB from the camera: converted into converted_ (I420, sized once in Configure()).
  bool convert_ = false;
  RgbOrder rgb_order_ = RgbOrder::kBgr;
  std::vector<uint8_t> converted_;
  SourceInfo info_;
  std::string id_;

  // Read() must not allocate: its messages are made at open and pointed to.
  const std::string no_error_;
  std::string disconnected_error_;
  const std::string* error_ = &no_error_;

  Slot* lent_ = nullptr;  // loop thread only

  mutable std::mutex mutex_;  // guards what the callback and the loop share
  std::condition_variable completed_;
  bool running_ = false;  // requests may be re-queued from the callback
  bool disconnected_ = false;
  lc::Request* newest_ = nullptr;
  uint64_t dropped_ = 0;

  enum LockState : int { kNoLock, kSettling, kChosen, kHeld };
  LibcameraLockPlan lock_plan_;
  int64_t settle_ns_ = 0;
  int64_t first_frame_ns_ = -1;  // callback thread (or the loop thread while stopped)
  LibcameraHeld held_;           // written by the callback before lock_state_ becomes kChosen
  std::atomic<int> lock_state_{kNoLock};
};

Status Error(const std::string& message) { return Status::Unavailable(message); }

Result<std::unique_ptr<LibcameraSource>> LibcameraSource::Open(const CameraOptions& options) {
  if (options.width <= 0 || options.height <= 0 || options.width % 2 != 0 ||
      options.height % 2 != 0 || options.width > kMaxFrameWidth ||
      options.height > kMaxFrameHeight) {
    return Status::InvalidArgument(
        "camera size " + SizeText(options.width, options.height) +
        " is not supported by the libcamera source (camera.width and camera.height must be "
        "even and at most " +
        SizeText(kMaxFrameWidth, kMaxFrameHeight) + ")");
  }
  // On any failure below, the destructor undoes what was done so far.
  std::unique_ptr<LibcameraSource> source(new LibcameraSource());
  FS_TRY_ASSIGN(source->lease_, ManagerLease::Take());
  FS_TRY_ASSIGN(source->camera_, PickCamera(source->lease_->manager(), options.device));
  source->id_ = source->camera_->id();

  const int ret = source->camera_->acquire();
  if (ret < 0) {
    if (ret == -EBUSY) {
      return Status::Unavailable("libcamera camera " + source->id_ +
                                 " is busy: another program holds it (stop it, e.g. rpicam-hello "
                                 "or another fingersight)");
    }
    return Status::FromErrno(-ret, "cannot acquire libcamera camera " + source->id_ + ": " +
                                       Errno(ret) + " (reconnect the camera and try again)");
  }
  source->acquired_ = true;
  source->camera_->requestCompleted.connect(source.get(), &LibcameraSource::OnRequestCompleted);
  source->camera_->disconnected.connect(source.get(), &LibcameraSource::OnDisconnected);
  source->disconnected_error_ = "libcamera camera " + source->id_ +
                                " disconnected (check the ribbon cable, then restart fingersight)";
  source->timeout_ = std::chrono::milliseconds(std::max(1, options.timeout_ms));

  FS_TRY(source->Configure(options));
  FS_TRY(source->MapBuffers());
  FS_TRY(source->StartAndQueue());
  return source;
}

Status LibcameraSource::Configure(const CameraOptions& options) {
  const std::string camera = "libcamera camera " + id_;
  const std::string wanted = SizeText(options.width, options.height);
  const std::vector<lc::StreamRole> roles{lc::StreamRole::VideoRecording};
  config_ = camera_->generateConfiguration(roles);
  if (!config_ || config_->size() != 1) {
    return Error(camera +
                 " offers no video stream configuration (update libcamera, or use camera.source "
                 "= \"v4l2\")");
  }
  lc::StreamConfiguration& stream = config_->at(0);
  FS_TRY(ChooseFormat(stream, options));
  const int width = static_cast<int>(stream.size.width);
  const int height = static_cast<int>(stream.size.height);
  const std::string got = SizeText(width, height);
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0 || width > kMaxFrameWidth ||
      height > kMaxFrameHeight) {
    return Error(camera + " gives " + got + " when asked for " + wanted +
                 ", not an even size up to " + SizeText(kMaxFrameWidth, kMaxFrameHeight) +
                 " (set camera.width and camera.height to a mode it offers, e.g. 640x480)");
  }
  const int ret = camera_->configure(config_.get());
  if (ret < 0) {
    return Error("cannot configure " + camera + " for " + got + " " +
                 stream.pixelFormat.toString() + ": " + Errno(ret) +
                 " (try camera.width = 640, camera.height = 480)");
  }
  // The stride is only known now: rows may be padded beyond the width.
  stream_ = stream.stream();
  y_stride_ = static_cast<int>(stream.stride);
  chroma_stride_ = format_ == PixelFormat::kI420 ? y_stride_ / 2 : y_stride_;
  if (y_stride_ < (convert_ ? 3 * width : width)) {
    return Error(camera + " reports a stride of " + std::to_string(y_stride_) + " for " + got +
                 " (update libcamera, or use camera.source = \"v4l2\")");
  }
  info_.name = "libcamera " + (CameraModel(*camera_).empty() ? id_ : CameraModel(*camera_));
  if (convert_) {
    info_.name += " (" + stream.pixelFormat.toString() + " converted to I420)";
    // The one buffer Read() converts into, for the life of the source.
    converted_.assign(static_cast<size_t>(width) * static_cast<size_t>(height) * 3 / 2, 0);
  }
  info_.width = width;
  info_.height = height;
  info_.fps = options.fps;
  info_.frame_count = -1;
  SetStartControls(options);
  return {};
}

Status LibcameraSource::ChooseFormat(lc::StreamConfiguration& stream,
                                     const CameraOptions& options) {
  const std::string camera = "libcamera camera " + id_;
  const std::string wanted = SizeText(options.width, options.height);
  lc::CameraConfiguration::Status status = lc::CameraConfiguration::Invalid;
  // 4:2:0 as it comes (the Pi camera); packed RGB, converted, only when there is none. BGR888
  // before RGB888: it is vimc's own default and streams on every kernel, while libcamera 0.4
  // validates RGB888 on Debian 13's kernel 6.12 and then fails to start it ("Broken pipe": the
  // debayer there gives RGB888_1X24 only, and RGB888 asks it for BGR888_1X24).
  for (const lc::PixelFormat& format :
       {lc::formats::YUV420, lc::formats::NV12, lc::formats::BGR888, lc::formats::RGB888}) {
    stream.pixelFormat = format;
    stream.size =
        lc::Size(static_cast<unsigned>(options.width), static_cast<unsigned>(options.height));
    stream.bufferCount =
        static_cast<unsigned>(std::clamp(options.buffers, kMinBuffers, kMaxBuffers));
    status = config_->validate();
    if (status != lc::CameraConfiguration::Invalid && stream.pixelFormat == format) break;
  }
  if (status == lc::CameraConfiguration::Invalid) {
    return Error(camera + " rejects " + wanted +
                 " in YUV420, NV12, BGR888 and RGB888 (set camera.width and camera.height to a "
                 "size it offers, e.g. 640x480)");
  }
  // Adjusted: validate() may have changed the format, the size or the buffer count; re-read all.
  convert_ = false;
  if (stream.pixelFormat == lc::formats::YUV420) {
    format_ = PixelFormat::kI420;
  } else if (stream.pixelFormat == lc::formats::NV12) {
    format_ = PixelFormat::kNv12;
  } else if (stream.pixelFormat == lc::formats::RGB888 ||
             stream.pixelFormat == lc::formats::BGR888) {
    // DRM names: RGB888 is B, G, R in memory, BGR888 is R, G, B.
    format_ = PixelFormat::kI420;
    convert_ = true;
    rgb_order_ = stream.pixelFormat == lc::formats::RGB888 ? RgbOrder::kBgr : RgbOrder::kRgb;
  } else {
    return Error(camera + " offers " + stream.pixelFormat.toString() + " at " + wanted +
                 ", none of YUV420, NV12, BGR888 and RGB888 (use camera.source = \"v4l2\")");
  }
  return {};
}

void LibcameraSource::SetStartControls(const CameraOptions& options) {
  controls_ = std::make_unique<lc::ControlList>(lc::controls::controls);
  info_.controls =
      BuildStartControls(options.controls, camera_->controls(), *controls_, lock_plan_);
  settle_ns_ = int64_t{std::max(0, options.controls.settle_ms)} * 1000000;
  first_frame_ns_ = -1;
  lock_state_.store(lock_plan_.any() ? kSettling : kNoLock, std::memory_order_release);
  const double fps = options.fps;
  if (fps > 0 && camera_->controls().count(&lc::controls::FrameDurationLimits) > 0) {
    // int64_t values: plain int literals would store Integer32, which the pipeline ignores.
    const int64_t frame_us = static_cast<int64_t>(1e6 / fps + 0.5);
    const std::array<int64_t, 2> limits = {frame_us, frame_us};
    controls_->set(lc::controls::FrameDurationLimits, lc::Span<const int64_t, 2>(limits));
  }
}

Status LibcameraSource::MapBuffers() {
  const std::string camera = "libcamera camera " + id_;
  allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
  const int allocated = allocator_->allocate(stream_);
  if (allocated <= 0) {
    return Error("cannot allocate buffers for " + camera + ": " +
                 (allocated < 0 ? Errno(allocated) : std::string("none allocated")) +
                 " (close other camera programs, or lower camera.buffers)");
  }
  const auto& buffers = allocator_->buffers(stream_);
  FS_TRY(MapDmabufs(buffers));
  slots_.resize(buffers.size());
  for (size_t i = 0; i < buffers.size(); ++i) FS_TRY(SetUpSlot(i, buffers[i].get()));
  return {};
}

// Planes usually share one dmabuf at different offsets: map each fd once, over all its planes.
Status LibcameraSource::MapDmabufs(const std::vector<std::unique_ptr<lc::FrameBuffer>>& buffers) {
  for (const auto& buffer : buffers) {
    for (const auto& plane : buffer->planes()) {
      const int fd = plane.fd.get();
      const size_t end = static_cast<size_t>(plane.offset) + plane.length;
      auto it = std::find_if(mappings_.begin(), mappings_.end(),
                             [fd](const Mapping& m) { return m.fd == fd; });
      if (it == mappings_.end()) {
        mappings_.push_back({fd, end, nullptr});
      } else {
        it->length = std::max(it->length, end);
      }
    }
  }
  for (Mapping& m : mappings_) {
    void* data = mmap(nullptr, m.length, PROT_READ, MAP_SHARED, m.fd, 0);
    if (data == MAP_FAILED) {
      return Error("cannot map the buffers of libcamera camera " + id_ + ": " +
                   std::strerror(errno) +
                   " (lower camera.buffers, or use camera.source = \"v4l2\")");
    }
    m.data = static_cast<uint8_t*>(data);
  }
  return {};
}

// Points slot `index` at its planes in the mappings, checks they hold the frame, and makes the
// request that carries the buffer.
Status LibcameraSource::SetUpSlot(size_t index, lc::FrameBuffer* buffer) {
  const std::string camera = "libcamera camera " + id_;
  const size_t w = static_cast<size_t>(info_.width);
  const size_t h = static_cast<size_t>(info_.height);
  const size_t ys = static_cast<size_t>(y_stride_);
  const size_t cs = static_cast<size_t>(chroma_stride_);
  const size_t chroma_row = format_ == PixelFormat::kI420 ? w / 2 : w;
  // Bytes each plane needs from its start: the last row need not be padded. Packed RGB is one
  // plane of 3 bytes a pixel.
  const std::array<size_t, 3> needed =
      convert_ ? std::array<size_t, 3>{(h - 1) * ys + 3 * w, 0, 0}
               : std::array<size_t, 3>{(h - 1) * ys + w, (h / 2 - 1) * cs + chroma_row,
                                       (h / 2 - 1) * cs + chroma_row};
  Slot& slot = slots_[index];
  slot.buffer = buffer;
  const auto& planes = slot.buffer->planes();
  std::array<const Mapping*, 3> mapping = {};
  for (size_t p = 0; p < planes.size() && p < 3; ++p) {
    const int fd = planes[p].fd.get();
    mapping[p] = &*std::find_if(mappings_.begin(), mappings_.end(),
                                [fd](const Mapping& m) { return m.fd == fd; });
    slot.planes[p] = mapping[p]->data + planes[p].offset;
    if (std::find(slot.sync_fds.begin(), slot.sync_fds.begin() + slot.sync_fd_count, fd) ==
        slot.sync_fds.begin() + slot.sync_fd_count) {
      slot.sync_fds[static_cast<size_t>(slot.sync_fd_count++)] = fd;
    }
  }
  // One plane holding the whole frame: the chroma planes follow the luma rows.
  const size_t chroma_planes = convert_ ? 0 : (format_ == PixelFormat::kI420 ? 2 : 1);
  for (size_t p = planes.size(); p <= chroma_planes; ++p) {
    mapping[p] = mapping[p - 1];
    slot.planes[p] = slot.planes[p - 1] + (p == 1 ? ys * h : cs * (h / 2));
  }
  if (format_ == PixelFormat::kNv12) {
    slot.planes[2] = slot.planes[1] + 1;
    mapping[2] = nullptr;
  }
  for (size_t p = 0; p < 3; ++p) {
    if (mapping[p] == nullptr) continue;
    if (slot.planes[p] + needed[p] > mapping[p]->data + mapping[p]->length) {
      return Error(camera + " gives buffers too small for " + SizeText(info_.width, info_.height) +
                   " with stride " + std::to_string(y_stride_) +
                   " (update libcamera, or use camera.source = \"v4l2\")");
    }
  }
  slot.request = camera_->createRequest(index);
  if (!slot.request) {
    return Error("cannot create requests for " + camera + " (restart fingersight)");
  }
  const int ret = slot.request->addBuffer(stream_, slot.buffer);
  if (ret < 0) {
    return Error("cannot attach a buffer to a request of " + camera + ": " + Errno(ret) +
                 " (restart fingersight)");
  }
  return {};
}

Status LibcameraSource::StartAndQueue() {
  const int ret = camera_->start(controls_.get());
  if (ret < 0) {
    return Error("cannot start libcamera camera " + id_ + ": " + Errno(ret) +
                 " (check the ribbon cable and that no other program uses the camera)");
  }
  started_ = true;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = true;
    newest_ = nullptr;
  }
  for (Slot& slot : slots_) {
    const int queued = camera_->queueRequest(slot.request.get());
    if (queued < 0) {
      return Error("cannot queue requests to libcamera camera " + id_ + ": " + Errno(queued) +
                   " (restart fingersight)");
    }
  }
  return {};
}

void LibcameraSource::StopCamera() {
  {
    // After this the callback re-queues nothing, so stop() leaves every request idle.
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  if (started_) {
    camera_->stop();  // cancels what is queued; those come back RequestCancelled
    started_ = false;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    newest_ = nullptr;
  }
  if (lent_ != nullptr) {
    SyncBuffer(*lent_, DMA_BUF_SYNC_END);
    lent_ = nullptr;
  }
}

LibcameraSource::~LibcameraSource() {
  StopCamera();
  if (camera_) {
    camera_->requestCompleted.disconnect(this);
    camera_->disconnected.disconnect(this);
  }
  slots_.clear();  // the requests go before the buffers they point to
  for (const Mapping& m : mappings_) {
    if (m.data != nullptr) munmap(m.data, m.length);
  }
  if (allocator_ && stream_ != nullptr) allocator_->free(stream_);
  allocator_.reset();
  config_.reset();
  if (acquired_) camera_->release();
  camera_.reset();
  lease_.reset();  // the last user stops the CameraManager
}

void LibcameraSource::Requeue(lc::Request* request) {
  if (!running_) return;
  request->reuse(lc::Request::ReuseBuffers);  // clears the request's controls
  // Both threads re-queue: the one that moves the lock from chosen to held sets it, once. The
  // controls stay with the camera after that request (the ControlList's one-off allocation).
  int chosen = kChosen;
  if (lock_state_.load(std::memory_order_acquire) == kChosen &&
      lock_state_.compare_exchange_strong(chosen, kHeld, std::memory_order_acq_rel)) {
    ApplyLockTo(request->controls());
  }
  camera_->queueRequest(request);
}

void LibcameraSource::WatchSettling(lc::Request& request) {
  const int64_t t = static_cast<int64_t>(slots_[request.cookie()].buffer->metadata().timestamp);
  if (first_frame_ns_ < 0) first_frame_ns_ = t;
  if (t - first_frame_ns_ < settle_ns_) return;
  const lc::ControlList& metadata = request.metadata();  // const since 0.7
  held_ = ReadChosen(metadata, lock_plan_);
  lock_state_.store(kChosen, std::memory_order_release);
}

void LibcameraSource::ApplyLockTo(lc::ControlList& controls) {
  SetHeld(held_, lock_plan_, camera_->controls(), controls);
}

std::string LibcameraSource::ControlsReport() const {
  if (lock_state_.load(std::memory_order_acquire) != kHeld) return info_.controls;
  return info_.controls + "; " + DescribeHeld(held_);
}

// libcamera's thread: must not block. Keeps the newest frame, sends older ones straight back.
void LibcameraSource::OnRequestCompleted(lc::Request* request) {
  if (request->status() == lc::Request::RequestCancelled) return;  // stop() is under way
  bool good = request->status() == lc::Request::RequestComplete;
  if (good) {
    switch (slots_[request->cookie()].buffer->metadata().status) {
      case lc::FrameMetadata::FrameError:
      case lc::FrameMetadata::FrameCancelled:
        good = false;
        break;
      default:  // FrameSuccess, and FrameStartup (0.5 and later): a usable image
        break;
    }
  }
  if (good && lock_state_.load(std::memory_order_acquire) == kSettling) WatchSettling(*request);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!good) {
    ++dropped_;
    Requeue(request);
    return;
  }
  lc::Request* older = newest_;
  newest_ = request;
  if (older != nullptr) {
    ++dropped_;
    Requeue(older);
  }
  completed_.notify_one();
}

void LibcameraSource::OnDisconnected() {
  std::lock_guard<std::mutex> lock(mutex_);
  disconnected_ = true;
  completed_.notify_one();
}

ReadResult LibcameraSource::Read(Frame& frame) {
  // The frame lent last time goes back to the camera now; its pointers are no longer valid.
  if (lent_ != nullptr) {
    SyncBuffer(*lent_, DMA_BUF_SYNC_END);
    lc::Request* request = lent_->request.get();
    lent_ = nullptr;
    Requeue(request);  // running_ only changes on this thread
  }
  lc::Request* request = nullptr;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!completed_.wait_for(lock, timeout_,
                             [this] { return newest_ != nullptr || disconnected_; })) {
      return ReadResult::kTimeout;
    }
    if (newest_ == nullptr) {
      error_ = &disconnected_error_;
      return ReadResult::kError;
    }
    request = newest_;
    newest_ = nullptr;
  }
  Slot& slot = slots_[request->cookie()];
  SyncBuffer(slot, DMA_BUF_SYNC_START);
  const lc::FrameMetadata& metadata = slot.buffer->metadata();
  frame.timestamp_us = static_cast<int64_t>(metadata.timestamp / 1000);
  frame.sequence = metadata.sequence;
  error_ = &no_error_;
  if (convert_) {
    // Into the I420 buffer; the camera's buffer goes straight back.
    const int w = info_.width;
    const int h = info_.height;
    uint8_t* y = converted_.data();
    uint8_t* u = y + static_cast<size_t>(w) * h;
    uint8_t* v = u + static_cast<size_t>(w / 2) * (h / 2);
    RgbToI420(slot.planes[0], y_stride_, w, h, rgb_order_, y, w, u, v, w / 2);
    SyncBuffer(slot, DMA_BUF_SYNC_END);
    Requeue(request);
    frame.y = y;
    frame.u = u;
    frame.v = v;
    frame.y_stride = w;
    frame.chroma_stride = w / 2;
    frame.width = w;
    frame.height = h;
    frame.format = PixelFormat::kI420;
    return ReadResult::kFrame;
  }
  frame.y = slot.planes[0];
  frame.u = slot.planes[1];
  frame.v = slot.planes[2];
  frame.y_stride = y_stride_;
  frame.chroma_stride = chroma_stride_;
  frame.width = info_.width;
  frame.height = info_.height;
  frame.format = format_;
  lent_ = &slot;
  return ReadResult::kFrame;
}

Status LibcameraSource::Restart() {
  StopCamera();
  for (Slot& slot : slots_) slot.request->reuse(lc::Request::ReuseBuffers);
  // A lock taken stays taken: the camera starts again with the held values. One still settling
  // starts its settling again (no callbacks run while stopped).
  const int state = lock_state_.load(std::memory_order_acquire);
  if (state == kHeld || state == kChosen) {
    ApplyLockTo(*controls_);
    lock_state_.store(kHeld, std::memory_order_release);
  } else {
    first_frame_ns_ = -1;
  }
  Status started = StartAndQueue();
  if (!started.ok()) PrintLibcameraLog();
  return started;
}

void CopyError(const std::string& message, char* error, size_t error_size) {
  if (error != nullptr && error_size > 0) std::snprintf(error, error_size, "%s", message.c_str());
}

}  // namespace
}  // namespace fs::drivers

extern "C" {

int fs_camera_module_abi() { return fs::drivers::kCameraModuleAbi; }

uint32_t fs_camera_module_layout() { return fs::drivers::kCameraModuleLayout; }

fs::drivers::CameraModuleSource* fs_camera_module_open(const fs::drivers::CameraOptions* options,
                                                       char* error, size_t error_size) {
  if (options == nullptr) {
    fs::drivers::CopyError("libcamera camera module: no camera options given (a fingersight bug)",
                           error, error_size);
    return nullptr;
  }
  auto source = fs::drivers::LibcameraSource::Open(*options);
  if (!source.ok()) {
    fs::drivers::PrintLibcameraLog();
    fs::drivers::CopyError(source.status().message(), error, error_size);
    return nullptr;
  }
  return source.value().release();
}

void fs_camera_module_close(fs::drivers::CameraModuleSource* source) { delete source; }

int fs_camera_module_list(fs::drivers::CameraDescription* out, int capacity, char* error,
                          size_t error_size) {
  auto lease = fs::drivers::ManagerLease::Take();
  if (!lease.ok()) {
    fs::drivers::PrintLibcameraLog();
    fs::drivers::CopyError(lease.status().message(), error, error_size);
    return -1;
  }
  const auto cameras = lease.value()->manager().cameras();
  for (size_t i = 0; i < cameras.size() && static_cast<int>(i) < capacity && out != nullptr; ++i) {
    out[i].backend = "libcamera";
    out[i].id = cameras[i]->id();
    out[i].description = fs::drivers::CameraDescriptionText(*cameras[i]);
    out[i].controls = fs::drivers::OfferedControls(cameras[i]->controls());
  }
  return static_cast<int>(cameras.size());
}

}  // extern "C"
