// libgpiod 2.x backend of GpioButton (button.h); gpiod_button.cc is libgpiod 1.6's and
// drivers/CMakeLists.txt builds the one that matches the installed libgpiod, as for the tactors.
// A file of its own beside gpiod_v2_tactors.cc for the reason gpiod_button.cc gives.
//
// What libgpiod 2.2 does underneath (the kernel's v2 uAPI, linux/gpio.h):
//   - gpiod_chip_open() takes a path only: this file maps a number, a name or a label (every
//     /dev/gpiochip* opened) to one, as gpiod_v2_tactors.cc does.
//   - gpiod_chip_request_lines(): ONE GPIO_V2_GET_LINE_IOCTL. The line's flags are INPUT |
//     EDGE_RISING | EDGE_FALLING | the bias | ACTIVE_LOW; the monotonic event clock is the
//     uAPI's default (no EVENT_CLOCK_* flag), set explicitly here so a library default can never
//     change it; a debounce period becomes a GPIO_V2_LINE_ATTR_ID_DEBOUNCE attribute. The kernel
//     debounces in hardware or in gpiolib-cdev (a line must be stable for the period before an
//     edge is reported, stamped when it settled), so edges arrive more than the period apart.
//   - gpiod_line_request_wait_edge_events() is ppoll() on the request fd;
//     gpiod_line_request_read_edge_events() is one read() of up to the buffer's capacity of
//     struct gpio_v2_line_event into the buffer made once at Open: no allocation per event. The
//     id is LOGICAL (active-low applied by the kernel).
#include <gpiod.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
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

struct FreeSettings {
  void operator()(gpiod_line_settings* s) const { gpiod_line_settings_free(s); }
};
struct FreeLineConfig {
  void operator()(gpiod_line_config* c) const { gpiod_line_config_free(c); }
};
struct FreeRequestConfig {
  void operator()(gpiod_request_config* c) const { gpiod_request_config_free(c); }
};
struct FreeChipInfo {
  void operator()(gpiod_chip_info* i) const { gpiod_chip_info_free(i); }
};
struct FreeLineInfo {
  void operator()(gpiod_line_info* i) const { gpiod_line_info_free(i); }
};
struct CloseChip {
  void operator()(gpiod_chip* c) const { gpiod_chip_close(c); }
};
using Settings = std::unique_ptr<gpiod_line_settings, FreeSettings>;
using LineConfig = std::unique_ptr<gpiod_line_config, FreeLineConfig>;
using RequestConfig = std::unique_ptr<gpiod_request_config, FreeRequestConfig>;
using ChipInfo = std::unique_ptr<gpiod_chip_info, FreeChipInfo>;
using LineInfo = std::unique_ptr<gpiod_line_info, FreeLineInfo>;
using Chip = std::unique_ptr<gpiod_chip, CloseChip>;

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

bool IsPath(const std::string& chip) { return chip.rfind("/dev/", 0) == 0; }

std::string DevicePath(const std::string& chip) {
  if (IsNumber(chip)) {
    return "/dev/gpiochip" + std::to_string(std::strtoul(chip.c_str(), nullptr, 10));
  }
  if (IsPath(chip)) return chip;
  return "/dev/" + chip;
}

std::string Label(gpiod_chip* chip) {
  ChipInfo info(gpiod_chip_get_info(chip));
  if (info == nullptr) return {};
  const char* label = gpiod_chip_info_get_label(info.get());
  return label != nullptr ? label : "";
}

template <typename Match>
Chip FindChipByLabel(Match matches, std::string* denied) {
  for (const std::string& path : GpioChipPaths()) {
    errno = 0;
    Chip chip(gpiod_chip_open(path.c_str()));
    if (chip == nullptr) {
      if ((errno == EACCES || errno == EPERM) && denied->empty()) *denied = path;
      continue;
    }
    if (matches(Label(chip.get()))) return chip;
  }
  return nullptr;
}

Status PermissionDenied(const std::string& path) {
  return Status::PermissionDenied("cannot open " + path + ": permission denied " + kPermissionHint);
}

// The same codes and messages as gpiod_button.cc for the same failures.
Status OpenChipError(const std::string& chip, int err, const std::string& denied) {
  if (err == EACCES || err == EPERM) return PermissionDenied(DevicePath(chip));
  if (err == ENOENT) {
    const bool label_like = !IsNumber(chip) && !IsPath(chip) && chip.rfind("gpiochip", 0) != 0;
    if (label_like && !denied.empty()) return PermissionDenied(denied);
    return Status::NotFound("gpio chip '" + chip + "' not found " + kChipHint);
  }
  if (err == ENOTTY || err == ENODEV) {
    return Status::Unimplemented("'" + DevicePath(chip) + "' is not a gpio chip " + kChipHint);
  }
  return Status::FromErrno(err, "cannot open gpio chip '" + chip +
                                    "': " + std::generic_category().message(err) + " " + kChipHint);
}

Result<Chip> OpenChip(const std::string& chip) {
  std::string denied;
  if (chip == kAutoChip) {
    Chip found = FindChipByLabel(IsPiHeaderChipLabel, &denied);
    if (found != nullptr) return found;
    if (!denied.empty()) return PermissionDenied(denied);
    return NoPiHeaderChip();
  }
  if (!IsNumber(chip) && !IsPath(chip)) {
    Chip found =
        FindChipByLabel([&chip](const std::string& label) { return label == chip; }, &denied);
    if (found != nullptr) return found;
  }
  errno = 0;
  Chip opened(gpiod_chip_open(DevicePath(chip).c_str()));
  if (opened == nullptr) return OpenChipError(chip, errno, denied);
  return opened;
}

gpiod_line_bias Bias(ButtonConfig::Bias bias) {
  switch (bias) {
    case ButtonConfig::kPullUp:
      return GPIOD_LINE_BIAS_PULL_UP;
    case ButtonConfig::kPullDown:
      return GPIOD_LINE_BIAS_PULL_DOWN;
    case ButtonConfig::kDisabled:
      return GPIOD_LINE_BIAS_DISABLED;
    case ButtonConfig::kAsIs:
      break;
  }
  return GPIOD_LINE_BIAS_AS_IS;
}

// After the request failed with `err`: who holds the line, or what the kernel said.
std::string RequestError(gpiod_chip* chip, int offset, const std::string& chip_name, int err) {
  bool used = false;
  const char* consumer = nullptr;
  LineInfo info(err == EBUSY ? gpiod_chip_get_line_info(chip, static_cast<unsigned>(offset))
                             : nullptr);
  if (info != nullptr && gpiod_line_info_is_used(info.get())) {
    used = true;
    consumer = gpiod_line_info_get_consumer(info.get());
  }
  return ButtonRequestError(offset, chip_name, err, used, consumer);
}

Status OutOfMemory(const std::string& what) {
  return Status::ResourceExhausted("cannot build the button's gpio line request: out of memory (" +
                                   what + ")");
}

}  // namespace

struct GpioButton::Impl {
  gpiod_chip* chip = nullptr;
  gpiod_line_request* request = nullptr;
  gpiod_edge_event_buffer* events = nullptr;  // made once: reading an edge allocates nothing
  std::string chip_name;
  bool kernel_debounce = false;
  int buffered = 0;  // events [next, buffered) not yet handed out
  int next = 0;
  int64_t errors = 0;

  ~Impl() {
    if (events != nullptr) gpiod_edge_event_buffer_free(events);
    if (request != nullptr) gpiod_line_request_release(request);
    if (chip != nullptr) gpiod_chip_close(chip);
  }
};

GpioButton::GpioButton(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpioButton::~GpioButton() = default;

int GpioButton::fd() const { return gpiod_line_request_get_fd(impl_->request); }
bool GpioButton::kernel_debounce() const { return impl_->kernel_debounce; }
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
  {
    FS_TRY_ASSIGN(Chip chip, OpenChip(config.chip));
    impl->chip = chip.release();
  }
  unsigned chip_lines = 0;
  {
    ChipInfo info(gpiod_chip_get_info(impl->chip));
    if (info == nullptr) {
      const int err = errno;
      return Status::FromErrno(err, "cannot read gpio chip '" + config.chip + "': " +
                                        std::generic_category().message(err) + " " + kChipHint);
    }
    impl->chip_name = gpiod_chip_info_get_name(info.get());
    chip_lines = static_cast<unsigned>(gpiod_chip_info_get_num_lines(info.get()));
  }
  if (static_cast<unsigned>(config.line) >= chip_lines) {
    return Status::OutOfRange(
        ButtonLineName(config.line, impl->chip_name) + " is out of range: " + impl->chip_name +
        " has " + std::to_string(chip_lines) + " lines, offsets 0-" +
        std::to_string(chip_lines - 1) + " (check button.line and button.chip)");
  }

  const Settings settings(gpiod_line_settings_new());
  const LineConfig line_config(gpiod_line_config_new());
  const RequestConfig request_config(gpiod_request_config_new());
  if (settings == nullptr || line_config == nullptr || request_config == nullptr) {
    return OutOfMemory("line settings");
  }
  const auto debounce_us = static_cast<unsigned long>(config.debounce_ms) * 1000;
  if (gpiod_line_settings_set_direction(settings.get(), GPIOD_LINE_DIRECTION_INPUT) != 0 ||
      gpiod_line_settings_set_edge_detection(settings.get(), GPIOD_LINE_EDGE_BOTH) != 0 ||
      gpiod_line_settings_set_bias(settings.get(), Bias(config.bias)) != 0 ||
      gpiod_line_settings_set_event_clock(settings.get(), GPIOD_LINE_CLOCK_MONOTONIC) != 0) {
    return Status::Internal("libgpiod refused the button's line settings for " +
                            ButtonLineName(config.line, impl->chip_name));
  }
  gpiod_line_settings_set_active_low(settings.get(), config.active_low);
  gpiod_line_settings_set_debounce_period_us(settings.get(), debounce_us);
  const auto offset = static_cast<unsigned>(config.line);
  if (gpiod_line_config_add_line_settings(line_config.get(), &offset, 1, settings.get()) != 0) {
    return OutOfMemory("line config");
  }
  gpiod_request_config_set_consumer(request_config.get(), kConsumer);
  gpiod_request_config_set_event_buffer_size(request_config.get(), kEdgeBuffer);

  impl->events = gpiod_edge_event_buffer_new(kEdgeBuffer);
  if (impl->events == nullptr) return OutOfMemory("edge event buffer");
  errno = 0;
  impl->request = gpiod_chip_request_lines(impl->chip, request_config.get(), line_config.get());
  if (impl->request == nullptr) {
    const int err = errno;
    return Status::FromErrno(err, RequestError(impl->chip, config.line, impl->chip_name, err));
  }
  impl->kernel_debounce = debounce_us > 0;
  return std::unique_ptr<GpioButton>(new GpioButton(std::move(impl)));
}

GpioButton::Wait GpioButton::WaitEvent(int timeout_ms, ButtonEdge& out) {
  Impl& s = *impl_;
  if (s.next == s.buffered) {
    const int64_t timeout_ns = timeout_ms < 0 ? -1 : int64_t{timeout_ms} * 1'000'000;
    const int ready = gpiod_line_request_wait_edge_events(s.request, timeout_ns);
    if (ready == 0) return Wait::kTimeout;
    const int n =
        ready < 0 ? -1 : gpiod_line_request_read_edge_events(s.request, s.events, kEdgeBuffer);
    if (n <= 0) {
      ++s.errors;
      return Wait::kError;
    }
    s.buffered = n;
    s.next = 0;
  }
  gpiod_edge_event* e =
      gpiod_edge_event_buffer_get_event(s.events, static_cast<unsigned long>(s.next++));
  out.pressed = gpiod_edge_event_get_event_type(e) == GPIOD_EDGE_EVENT_RISING_EDGE;
  out.t_us = static_cast<int64_t>(gpiod_edge_event_get_timestamp_ns(e) / 1000);
  return Wait::kEdge;
}

}  // namespace fs::drivers
