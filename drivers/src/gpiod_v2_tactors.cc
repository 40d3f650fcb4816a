// libgpiod 2.x backend (Debian 13, Raspberry Pi OS trixie): one of the two files that include
// <gpiod.h> (the other, gpiod_tactors.cc, is libgpiod 1.6's; drivers/CMakeLists.txt builds the
// one that matches the installed libgpiod). Same class, same behaviour and errors.
//
// What libgpiod 2.2 does underneath (the kernel's v2 uAPI, linux/gpio.h), and why the code looks
// as it does:
//   - gpiod_chip_open(path) takes a path only: no lookup by name, number or label. It checks the
//     node first (lstat; realpath when it is a symlink; stat: a character device, else ENOTTY;
//     realpath of /sys/dev/char/<major>:<minor>/subsystem must be /sys/bus/gpio, else ENODEV),
//     then opens it. So this file maps a number or a name to /dev/..., and finds a label by
//     opening every /dev/gpiochip* and reading GPIO_GET_CHIPINFO_IOCTL, as libgpiod 1.6 did.
//   - gpiod_chip_request_lines(): ONE GPIO_V2_GET_LINE_IOCTL. The v2 uAPI takes flags and output
//     values per line (a default plus attributes with a line mask), so all four lines are one
//     request even with mixed polarities; the output values are LOGICAL: the kernel drives an
//     active-low line's 0 as high.
//   - gpiod_line_request_set_values() is one GPIO_V2_LINE_SET_VALUES_IOCTL with a bit and a mask
//     per line, built on the stack (no allocation); it writes every line of the request, in the
//     request's order.
//   - gpiod_line_request_release() closes the request fd; as with v1, gpiolib leaves an output
//     line's direction and last value alone on most drivers: hence SafeOff().
#include "fs/drivers/gpiod_tactors.h"

#include <gpiod.h>

#include <array>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <system_error>
#include <utility>

namespace fs::drivers {
namespace {

constexpr const char* kConsumer = "fingersight";
constexpr const char* kChipHint = "(check tactors.chip; `gpiodetect` lists the chips)";
constexpr const char* kPermissionHint =
    "(add the user to group gpio and install board/rpi4/99-fingersight.rules)";

// Start-up only: the library's config objects, freed on every path out.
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

// The node a number, a path or a name stands for (a label has none of its own).
std::string DevicePath(const std::string& chip) {
  if (IsNumber(chip)) {
    return "/dev/gpiochip" + std::to_string(std::strtoul(chip.c_str(), nullptr, 10));
  }
  if (IsPath(chip)) return chip;
  return "/dev/" + chip;
}

// The chip's label, "" when the kernel would not say.
std::string Label(gpiod_chip* chip) {
  ChipInfo info(gpiod_chip_get_info(chip));
  if (info == nullptr) return {};
  const char* label = gpiod_chip_info_get_label(info.get());
  return label != nullptr ? label : "";
}

// Every /dev/gpiochip* opened in turn: the first whose label `matches`. `denied` is the first
// node we may not open (it could be the one the person meant), "" when none.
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

// The same codes and messages as the libgpiod 1.6 backend for the same failures. `denied` is a
// chip the label search may not open: when the label was not found it may be that chip's, so
// the message says "permission denied" rather than "not found".
Status OpenChipError(const std::string& chip, int err, const std::string& denied) {
  if (err == EACCES || err == EPERM) return PermissionDenied(DevicePath(chip));
  if (err == ENOENT) {
    const bool label_like = !IsNumber(chip) && !IsPath(chip) && chip.rfind("gpiochip", 0) != 0;
    if (label_like && !denied.empty()) return PermissionDenied(denied);
    return Status::NotFound("gpio chip '" + chip + "' not found " + kChipHint);
  }
  // libgpiod 2 says ENOTTY for a node that is no character device and ENODEV for one that is
  // not GPIO's; both are "not a gpio chip", whose code the header promises.
  if (err == ENOTTY || err == ENODEV) {
    return Status::Unimplemented("'" + DevicePath(chip) + "' is not a gpio chip " + kChipHint);
  }
  return Status::FromErrno(err, "cannot open gpio chip '" + chip +
                                    "': " + std::generic_category().message(err) + " " + kChipHint);
}

// A number, a path or a name opens that node. Anything else is first a label (as
// gpiod_chip_open_lookup did in libgpiod 1.6), then /dev/<chip> (a udev symlink, say).
Result<Chip> OpenChip(const std::string& chip) {
  if (chip == kAutoChip) {
    std::string denied;
    Chip found = FindChipByLabel(IsPiHeaderChipLabel, &denied);
    if (found != nullptr) return found;
    if (!denied.empty()) return PermissionDenied(denied);
    return NoPiHeaderChip();
  }
  std::string denied;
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

std::string LineName(int offset, int tactor) {
  return "gpio line " + std::to_string(offset) + " (" + TactorName(tactor) + ")";
}

std::string OffsetList(const GpioLinesConfig& config) {
  std::string list;
  for (int i = 0; i < kTactorCount; ++i) {
    if (i > 0) list += ", ";
    list += std::to_string(config.offsets[static_cast<size_t>(i)]);
  }
  return list;
}

// After GPIO_V2_GET_LINE_IOCTL failed with `err`: which line, and who holds it.
std::string RequestError(gpiod_chip* chip, const GpioLinesConfig& config,
                         const std::string& chip_name, int err) {
  if (err == EBUSY) {
    for (int i = 0; i < kTactorCount; ++i) {
      const int offset = config.offsets[static_cast<size_t>(i)];
      LineInfo info(gpiod_chip_get_line_info(chip, static_cast<unsigned>(offset)));
      if (info == nullptr || !gpiod_line_info_is_used(info.get())) continue;
      const std::string name = LineName(offset, i) + " on " + chip_name;
      const char* consumer = gpiod_line_info_get_consumer(info.get());
      if (consumer == nullptr || consumer[0] == '\0') {
        return name +
               " is busy: in use by the kernel, e.g. muxed to I2C, SPI or UART (disable that "
               "function or pick another pin)";
      }
      return name + " is busy: held by '" + consumer + "' (stop that program or pick another pin)";
    }
    return "gpio lines " + OffsetList(config) + " on " + chip_name +
           " are busy (another program holds one of them; stop it or pick other pins)";
  }
  return "cannot request gpio lines " + OffsetList(config) + " on " + chip_name +
         " as outputs: " + std::generic_category().message(err);
}

// Output, starting inactive; active-low per line (v2 takes it per line, not per request).
Settings OutputSettings(bool active_low) {
  Settings settings(gpiod_line_settings_new());
  if (settings == nullptr) return nullptr;
  if (gpiod_line_settings_set_direction(settings.get(), GPIOD_LINE_DIRECTION_OUTPUT) != 0 ||
      gpiod_line_settings_set_output_value(settings.get(), GPIOD_LINE_VALUE_INACTIVE) != 0) {
    return nullptr;
  }
  gpiod_line_settings_set_active_low(settings.get(), active_low);
  return settings;
}

Status OutOfMemory(const std::string& what) {
  return Status::ResourceExhausted("cannot build the gpio line request: out of memory (" + what +
                                   ")");
}

}  // namespace

struct GpiodTactors::Impl {
  gpiod_chip* chip = nullptr;
  gpiod_line_request* request = nullptr;  // all four lines
  std::string chip_name;
  // The logical value of each line as last written, in the request's line order: Set() writes
  // them all from here, so it is one ioctl with nothing to allocate or look up.
  std::array<gpiod_line_value, kTactorCount> values{};
  std::array<uint8_t, kTactorCount> position_of{};  // per ring-order line

  ~Impl() {
    if (request != nullptr) gpiod_line_request_release(request);
    if (chip != nullptr) gpiod_chip_close(chip);
  }
};

GpiodTactors::GpiodTactors(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

GpiodTactors::~GpiodTactors() { AllOff(0); }  // then ~Impl releases the lines, closes the chip

const std::string& GpiodTactors::chip_name() const { return impl_->chip_name; }

Result<std::unique_ptr<GpiodTactors>> GpiodTactors::Open(const GpioLinesConfig& config) {
  FS_TRY(CheckGpioLines(config));

  auto impl = std::make_unique<Impl>();
  impl->values.fill(GPIOD_LINE_VALUE_INACTIVE);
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
  for (int i = 0; i < kTactorCount; ++i) {
    const int offset = config.offsets[static_cast<size_t>(i)];
    if (static_cast<unsigned>(offset) >= chip_lines) {
      return Status::OutOfRange(LineName(offset, i) + " is out of range: " + impl->chip_name +
                                " has " + std::to_string(chip_lines) + " lines, offsets 0-" +
                                std::to_string(chip_lines - 1) +
                                " (check tactors.pins and tactors.chip)");
    }
  }

  const Settings active_high = OutputSettings(false);
  const Settings active_low = OutputSettings(true);
  const LineConfig line_config(gpiod_line_config_new());
  const RequestConfig request_config(gpiod_request_config_new());
  if (active_high == nullptr || active_low == nullptr || line_config == nullptr ||
      request_config == nullptr) {
    return OutOfMemory("line settings");
  }
  for (int i = 0; i < kTactorCount; ++i) {
    const auto offset = static_cast<unsigned>(config.offsets[static_cast<size_t>(i)]);
    gpiod_line_settings* settings =
        config.active_low[static_cast<size_t>(i)] ? active_low.get() : active_high.get();
    if (gpiod_line_config_add_line_settings(line_config.get(), &offset, 1, settings) != 0) {
      return OutOfMemory("line config");
    }
  }
  gpiod_request_config_set_consumer(request_config.get(), kConsumer);

  // The settings' output value is INACTIVE, so no line starts on, not even for the time of a
  // second write.
  errno = 0;
  impl->request = gpiod_chip_request_lines(impl->chip, request_config.get(), line_config.get());
  if (impl->request == nullptr) {
    const int err = errno;
    return Status::FromErrno(err, RequestError(impl->chip, config, impl->chip_name, err));
  }

  // The order set_values takes is the request's; find each ring-order line in it rather than
  // rely on the order the lines were added.
  std::array<unsigned, kTactorCount> requested{};
  const size_t count =
      gpiod_line_request_get_requested_offsets(impl->request, requested.data(), requested.size());
  for (int i = 0; i < kTactorCount; ++i) {
    const auto offset = static_cast<unsigned>(config.offsets[static_cast<size_t>(i)]);
    size_t position = 0;
    while (position < count && requested[position] != offset) ++position;
    if (position == count) {
      return Status::Internal("the request for gpio lines " + OffsetList(config) + " on " +
                              impl->chip_name + " does not hold " + LineName(offset, i));
    }
    impl->position_of[static_cast<size_t>(i)] = static_cast<uint8_t>(position);
  }

  return std::unique_ptr<GpiodTactors>(new GpiodTactors(std::move(impl)));
}

Status GpiodTactors::SafeOff(const GpioLinesConfig& config) {
  // The request itself drives the lines inactive (output value INACTIVE); the destructor writes
  // them off once more and releases them. After the release the kernel keeps that level.
  Result<std::unique_ptr<GpiodTactors>> tactors = Open(config);
  if (!tactors.ok()) return tactors.status();
  tactors.value().reset();
  return {};
}

bool GpiodTactors::Set(int line, bool on, int64_t /*t_us*/) {
  if (line < 0 || line >= kTactorCount) return false;
  gpiod_line_value& value = impl_->values[impl_->position_of[static_cast<size_t>(line)]];
  value = on ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE;
  if (gpiod_line_request_set_values(impl_->request, impl_->values.data()) == 0) return true;
  value = GPIOD_LINE_VALUE_INACTIVE;  // so the next write drives it off, not the failed "on"
  return false;
}

bool GpiodTactors::AllOff(int64_t /*t_us*/) {
  impl_->values.fill(GPIOD_LINE_VALUE_INACTIVE);
  return gpiod_line_request_set_values(impl_->request, impl_->values.data()) == 0;
}

}  // namespace fs::drivers
