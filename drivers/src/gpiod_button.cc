// libgpiod 1.6 backend of GpioButton (button.h); gpiod_v2_button.cc is libgpiod 2.x's and
// drivers/CMakeLists.txt builds the one that matches the installed libgpiod, as for the tactors.
// A file of its own beside gpiod_tactors.cc rather than inside it: the two share only the chip
// lookup, whose messages must name button.chip here and tactors.chip there, and the tactors'
// file stays as it is for the branches that change it.
//
// What libgpiod 1.6 does underneath (v1 uAPI, linux/gpio.h):
//   - gpiod_chip_open_lookup(): as for the tactors (gpiod_tactors.cc): digits, a label (every
//     /dev/gpiochip* opened), then /dev/<descr>.
//   - gpiod_line_request() of type EVENT_BOTH_EDGES: ONE GPIO_GET_LINEEVENT_IOCTL with handleflags
//     GPIOHANDLE_REQUEST_INPUT | the bias and active-low flags, eventflags BOTH_EDGES; the event
//     fd it returns is the request. Then GPIO_GET_LINEINFO_IOCTL (gpiod_line_update).
//   - The v1 uAPI has no debounce: ButtonGestures debounces in software.
//   - gpiod_line_event_wait() is ppoll() on that fd; gpiod_line_event_read_multiple() is one
//     read() of up to 16 struct gpioevent_data into the library's stack, converted to
//     gpiod_line_event (timespec, rising/falling): no allocation. The id is LOGICAL (the kernel
//     reads the value through active-low), the timestamp CLOCK_MONOTONIC (kernels since 5.7).
#include <gpiod.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <system_error>
#include <utility>

#include "button_errors.h"
#include "fs/drivers/button.h"
#include "fs/drivers/gpio_lines.h"

namespace fs::drivers {
namespace {

constexpr const char* kConsumer = "fingersight-button";
constexpr const char* kChipHint = "(check button.chip; `gpiodetect` lists the chips)";
constexpr const char* kPermissionHint =
    "(add the user to group gpio and install board/rpi4/99-fingersight.rules)";

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

std::string DevicePath(const std::string& chip) {
  if (IsNumber(chip)) {
    return "/dev/gpiochip" + std::to_string(std::strtoul(chip.c_str(), nullptr, 10));
  }
  if (chip.rfind("/dev/", 0) == 0) return chip;
  return "/dev/" + chip;
}

Status PermissionDenied(const std::string& path) {
  return Status::PermissionDenied("cannot open " + path + ": permission denied " + kPermissionHint);
}

// As gpiod_tactors.cc: a label lookup that may not open a chip ends in the by-name fallback's
// ENOENT, so the chip we may not open is named rather than "not found".
Status OpenChipError(const std::string& chip, int err) {
  if (err == EACCES || err == EPERM) return PermissionDenied(DevicePath(chip));
  if (err == ENOENT) {
    const bool label_like =
        !IsNumber(chip) && chip.rfind("/dev/", 0) != 0 && chip.rfind("gpiochip", 0) != 0;
    if (label_like) {
      for (const std::string& path : GpioChipPaths()) {
        if (access(path.c_str(), R_OK | W_OK) != 0 && errno == EACCES) {
          return PermissionDenied(path);
        }
      }
    }
    return Status::NotFound("gpio chip '" + chip + "' not found " + kChipHint);
  }
  if (err == ENOTTY || err == ENODEV) {
    return Status::Unimplemented("'" + DevicePath(chip) + "' is not a gpio chip " + kChipHint);
  }
  return Status::FromErrno(err, "cannot open gpio chip '" + chip +
                                    "': " + std::generic_category().message(err) + " " + kChipHint);
}

Result<gpiod_chip*> OpenChip(const std::string& chip) {
  if (chip == kAutoChip) {
    std::string denied;
    for (const std::string& path : GpioChipPaths()) {
      errno = 0;
      gpiod_chip* c = gpiod_chip_open(path.c_str());
      if (c == nullptr) {
        if ((errno == EACCES || errno == EPERM) && denied.empty()) denied = path;
        continue;
      }
      if (IsPiHeaderChipLabel(gpiod_chip_label(c))) return c;
      gpiod_chip_close(c);
    }
    if (!denied.empty()) return PermissionDenied(denied);
    return NoPiHeaderChip();
  }
  errno = 0;
  gpiod_chip* c = gpiod_chip_open_lookup(chip.c_str());
  if (c == nullptr) return OpenChipError(chip, errno);
  return c;
}

int BiasFlag(ButtonConfig::Bias bias) {
  switch (bias) {
    case ButtonConfig::kPullUp:
      return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
    case ButtonConfig::kPullDown:
      return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
    case ButtonConfig::kDisabled:
      return GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
    case ButtonConfig::kAsIs:
      break;
  }
  return 0;
}

// After GPIO_GET_LINEEVENT_IOCTL failed with `err`: who holds the line, or what the kernel said.
std::string RequestError(gpiod_line* line, int offset, const std::string& chip_name, int err) {
  const bool used = err == EBUSY && gpiod_line_update(line) == 0 && gpiod_line_is_used(line);
  return ButtonRequestError(offset, chip_name, err, used,
                            used ? gpiod_line_consumer(line) : nullptr);
}

}  // namespace

struct GpioButton::Impl {
  gpiod_chip* chip = nullptr;
  gpiod_line* line = nullptr;  // the chip's; requested when `requested`
  bool requested = false;
  std::string chip_name;
  std::array<gpiod_line_event, kEdgeBuffer> events{};
  int buffered = 0;  // events[next..buffered) not yet handed out
  int next = 0;
  int64_t errors = 0;

  ~Impl() {
    if (requested) gpiod_line_release(line);
    if (chip != nullptr) gpiod_chip_close(chip);
  }
};

GpioButton::GpioButton(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpioButton::~GpioButton() = default;

int GpioButton::fd() const { return gpiod_line_event_get_fd(impl_->line); }
bool GpioButton::kernel_debounce() const { return false; }
int64_t GpioButton::errors() const { return impl_->errors; }
const std::string& GpioButton::chip_name() const { return impl_->chip_name; }

Result<std::unique_ptr<GpioButton>> GpioButton::Open(const ButtonConfig& config) {
  FS_TRY(CheckButton(config));
  if (config.line < 0) {
    return Status::InvalidArgument(
        "button.line = -1: no button to open (set button.line to the GPIO the button is wired "
        "to, e.g. 26)");
  }
  auto impl = std::make_unique<Impl>();
  FS_TRY_ASSIGN(impl->chip, OpenChip(config.chip));
  impl->chip_name = gpiod_chip_name(impl->chip);

  const unsigned chip_lines = gpiod_chip_num_lines(impl->chip);
  if (static_cast<unsigned>(config.line) >= chip_lines) {
    return Status::OutOfRange(
        ButtonLineName(config.line, impl->chip_name) + " is out of range: " + impl->chip_name +
        " has " + std::to_string(chip_lines) + " lines, offsets 0-" +
        std::to_string(chip_lines - 1) + " (check button.line and button.chip)");
  }
  impl->line = gpiod_chip_get_line(impl->chip, static_cast<unsigned>(config.line));
  if (impl->line == nullptr) {
    const int err = errno;
    return Status::FromErrno(err, "cannot read " + ButtonLineName(config.line, impl->chip_name) +
                                      ": " + std::generic_category().message(err));
  }
  const gpiod_line_request_config request = {
      kConsumer, GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES,
      BiasFlag(config.bias) | (config.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0)};
  errno = 0;
  if (gpiod_line_request(impl->line, &request, 0) != 0) {
    const int err = errno;
    return Status::FromErrno(err, RequestError(impl->line, config.line, impl->chip_name, err));
  }
  impl->requested = true;
  return std::unique_ptr<GpioButton>(new GpioButton(std::move(impl)));
}

GpioButton::Wait GpioButton::WaitEvent(int timeout_ms, ButtonEdge& out) {
  Impl& s = *impl_;
  if (s.next == s.buffered) {
    timespec timeout{timeout_ms / 1000, static_cast<long>(timeout_ms % 1000) * 1'000'000};
    const int ready = gpiod_line_event_wait(s.line, timeout_ms < 0 ? nullptr : &timeout);
    if (ready == 0) return Wait::kTimeout;
    const int n =
        ready < 0 ? -1 : gpiod_line_event_read_multiple(s.line, s.events.data(), kEdgeBuffer);
    if (n <= 0) {
      ++s.errors;
      return Wait::kError;
    }
    s.buffered = n;
    s.next = 0;
  }
  const gpiod_line_event& e = s.events[static_cast<size_t>(s.next++)];
  out.pressed = e.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
  out.t_us = static_cast<int64_t>(e.ts.tv_sec) * 1'000'000 + e.ts.tv_nsec / 1000;
  return Wait::kEdge;
}

}  // namespace fs::drivers
