// libgpiod 1.6 backend: one of the two files that include <gpiod.h> (the other,
// gpiod_v2_tactors.cc, is libgpiod 2.x's; drivers/CMakeLists.txt builds the one that matches the
// installed libgpiod). Both implement gpiod_tactors.h.
//
// What libgpiod 1.6 does underneath (v1 uAPI, linux/gpio.h), and why the code looks as it does:
//   - gpiod_chip_open_lookup(descr): all digits -> /dev/gpiochip<N>; otherwise it first opens
//     EVERY /dev/gpiochip* (scandir) looking for a chip with that label, then falls back to
//     /dev/<descr> (or descr itself when it starts with "/dev/"). Each open checks the node is a
//     GPIO chardev (lstat, stat, access + read of /sys/bus/gpio/devices/<name>/dev) and asks
//     GPIO_GET_CHIPINFO_IOCTL.
//   - gpiod_line_request_bulk(): ONE GPIO_GET_LINEHANDLE_IOCTL for all lines, with one flags word
//     for the whole request (hence one request per polarity) and default_values as LOGICAL
//     values: with the active-low flag the kernel drives 0 as high.
//   - A write is GPIOHANDLE_SET_LINE_VALUES_IOCTL on the request's fd and sets EVERY line of the
//     request. gpiod_line_set_value() on one line of a bulk request therefore writes that value
//     to the request's FIRST line and 0 to all others. So Set() always writes the whole request
//     from the values it keeps.
//   - On release (closing the request fd, also when a process dies), gpiolib leaves an output
//     line's direction and last value alone on most drivers, so a motor that was on stays on:
//     hence SafeOff(). A few pinctrl drivers return a freed pin to input, where the board's
//     pull resistor decides the level.
#include "fs/drivers/gpiod_tactors.h"

#include <gpiod.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <string>
#include <system_error>
#include <utility>

namespace fs::drivers {
namespace {

constexpr const char* kConsumer = "fingersight";
constexpr const char* kChipHint = "(check tactors.chip; `gpiodetect` lists the chips)";
constexpr const char* kPermissionHint =
    "(add the user to group gpio and install board/rpi4/99-fingersight.rules)";

// One bulk request: the lines of one polarity, and the logical value of each as last written.
struct Request {
  gpiod_line_bulk bulk{};
  std::array<int, kTactorCount> values{};
  std::array<int, kTactorCount> tactor{};  // ring-order line at each position of the request
  bool active_low = false;
  bool requested = false;
};

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// The node gpiod_chip_open_lookup() ends up opening for a number, a path or a name.
std::string DevicePath(const std::string& chip) {
  if (IsNumber(chip)) {
    return "/dev/gpiochip" + std::to_string(std::strtoul(chip.c_str(), nullptr, 10));
  }
  if (chip.rfind("/dev/", 0) == 0) return chip;
  return "/dev/" + chip;
}

// libgpiod 1.6 looks a label up by opening every /dev/gpiochip*; when it may not open one it
// gives up and the errno left over is the by-name fallback's ENOENT. Finds the chip we may not
// open, so the message says "permission denied" rather than "not found". Empty when none.
std::string FirstChipWeMayNotOpen() {
  for (const std::string& path : GpioChipPaths()) {
    if (access(path.c_str(), R_OK | W_OK) != 0 && errno == EACCES) return path;
  }
  return {};
}

// The code says what the message says: a chip we may not open is kPermissionDenied even when
// libgpiod's errno is the by-name fallback's ENOENT (see FirstChipWeMayNotOpen).
Status OpenChipError(const std::string& chip, int err) {
  if (err == EACCES || err == EPERM) {
    return Status::PermissionDenied("cannot open " + DevicePath(chip) + ": permission denied " +
                                    kPermissionHint);
  }
  if (err == ENOENT) {
    const bool label_like =
        !IsNumber(chip) && chip.rfind("/dev/", 0) != 0 && chip.rfind("gpiochip", 0) != 0;
    if (label_like) {
      const std::string denied = FirstChipWeMayNotOpen();
      if (!denied.empty()) {
        return Status::PermissionDenied("cannot open " + denied + ": permission denied " +
                                        kPermissionHint);
      }
    }
    return Status::NotFound("gpio chip '" + chip + "' not found " + kChipHint);
  }
  if (err == ENOTTY || err == ENODEV) {
    return Status::FromErrno(err, "'" + DevicePath(chip) + "' is not a gpio chip " + kChipHint);
  }
  return Status::FromErrno(err, "cannot open gpio chip '" + chip +
                                    "': " + std::generic_category().message(err) + " " + kChipHint);
}

std::string LineName(int offset, int tactor) {
  return "gpio line " + std::to_string(offset) + " (" + TactorName(tactor) + ")";
}

std::string OffsetList(const Request& r, const GpioLinesConfig& config) {
  std::string list;
  for (unsigned i = 0; i < r.bulk.num_lines; ++i) {
    if (i > 0) list += ", ";
    list += std::to_string(config.offsets[static_cast<size_t>(r.tactor[i])]);
  }
  return list;
}

// After GPIO_GET_LINEHANDLE_IOCTL failed with `err`: which line, and who holds it.
std::string RequestError(Request& r, const GpioLinesConfig& config, const std::string& chip,
                         int err) {
  if (err == EBUSY) {
    for (unsigned i = 0; i < r.bulk.num_lines; ++i) {
      gpiod_line* line = r.bulk.lines[i];
      if (gpiod_line_update(line) != 0 || !gpiod_line_is_used(line)) continue;
      const int tactor = r.tactor[i];
      const std::string name =
          LineName(config.offsets[static_cast<size_t>(tactor)], tactor) + " on " + chip;
      const char* consumer = gpiod_line_consumer(line);
      if (consumer == nullptr) {
        return name +
               " is busy: in use by the kernel, e.g. muxed to I2C, SPI or UART (disable that "
               "function or pick another pin)";
      }
      return name + " is busy: held by '" + consumer + "' (stop that program or pick another pin)";
    }
    return "gpio lines " + OffsetList(r, config) + " on " + chip +
           " are busy (another program holds one of them; stop it or pick other pins)";
  }
  return "cannot request gpio lines " + OffsetList(r, config) + " on " + chip +
         " as outputs: " + std::generic_category().message(err);
}

bool Write(Request& r) { return gpiod_line_set_value_bulk(&r.bulk, r.values.data()) == 0; }

// tactors.chip = "auto": the first chip, in number order, whose label is a Pi header chip's
// (gpio_lines.h). Every chip is opened to read its label, as a label lookup does; one we may not
// open could be the one, so it is named in the error rather than "not found".
Result<gpiod_chip*> OpenPiHeaderChip() {
  std::string denied;
  for (const std::string& path : GpioChipPaths()) {
    errno = 0;
    gpiod_chip* chip = gpiod_chip_open(path.c_str());
    if (chip == nullptr) {
      if ((errno == EACCES || errno == EPERM) && denied.empty()) denied = path;
      continue;
    }
    if (IsPiHeaderChipLabel(gpiod_chip_label(chip))) return chip;
    gpiod_chip_close(chip);
  }
  if (!denied.empty()) {
    return Status::PermissionDenied("cannot open " + denied + ": permission denied " +
                                    kPermissionHint);
  }
  return NoPiHeaderChip();
}

}  // namespace

struct GpiodTactors::Impl {
  gpiod_chip* chip = nullptr;
  std::string chip_name;
  std::array<Request, 2> requests{};  // at most one per polarity
  int request_count = 0;
  std::array<uint8_t, kTactorCount> request_of{};  // per ring-order line
  std::array<uint8_t, kTactorCount> position_of{};

  ~Impl() {
    for (Request& r : requests) {
      if (r.requested) gpiod_line_release_bulk(&r.bulk);
    }
    if (chip != nullptr) gpiod_chip_close(chip);
  }
};

GpiodTactors::GpiodTactors(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

GpiodTactors::~GpiodTactors() { AllOff(0); }  // then ~Impl releases the lines, closes the chip

const std::string& GpiodTactors::chip_name() const { return impl_->chip_name; }

Result<std::unique_ptr<GpiodTactors>> GpiodTactors::Open(const GpioLinesConfig& config) {
  FS_TRY(CheckGpioLines(config));

  auto impl = std::make_unique<Impl>();
  if (config.chip == kAutoChip) {
    FS_TRY_ASSIGN(impl->chip, OpenPiHeaderChip());
  } else {
    errno = 0;
    impl->chip = gpiod_chip_open_lookup(config.chip.c_str());
    if (impl->chip == nullptr) return OpenChipError(config.chip, errno);
  }
  impl->chip_name = gpiod_chip_name(impl->chip);

  const unsigned chip_lines = gpiod_chip_num_lines(impl->chip);
  std::array<gpiod_line*, kTactorCount> lines{};
  for (int i = 0; i < kTactorCount; ++i) {
    const int offset = config.offsets[static_cast<size_t>(i)];
    if (static_cast<unsigned>(offset) >= chip_lines) {
      return Status::OutOfRange(LineName(offset, i) + " is out of range: " + impl->chip_name +
                                " has " + std::to_string(chip_lines) + " lines, offsets 0-" +
                                std::to_string(chip_lines - 1) +
                                " (check tactors.pins and tactors.chip)");
    }
    lines[static_cast<size_t>(i)] = gpiod_chip_get_line(impl->chip, static_cast<unsigned>(offset));
    if (lines[static_cast<size_t>(i)] == nullptr) {
      const int err = errno;
      return Status::FromErrno(err, "cannot read " + LineName(offset, i) + " on " +
                                        impl->chip_name + ": " +
                                        std::generic_category().message(err));
    }
  }

  for (bool active_low : {false, true}) {
    Request& r = impl->requests[static_cast<size_t>(impl->request_count)];
    gpiod_line_bulk_init(&r.bulk);
    for (int i = 0; i < kTactorCount; ++i) {
      if (config.active_low[static_cast<size_t>(i)] != active_low) continue;
      impl->request_of[static_cast<size_t>(i)] = static_cast<uint8_t>(impl->request_count);
      impl->position_of[static_cast<size_t>(i)] = static_cast<uint8_t>(r.bulk.num_lines);
      r.tactor[r.bulk.num_lines] = i;
      gpiod_line_bulk_add(&r.bulk, lines[static_cast<size_t>(i)]);
    }
    if (r.bulk.num_lines == 0) continue;
    r.active_low = active_low;
    const gpiod_line_request_config request_config = {
        kConsumer, GPIOD_LINE_REQUEST_DIRECTION_OUTPUT,
        active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0};
    // r.values are all 0, i.e. inactive: the kernel turns a logical 0 into high on an
    // active-low line, so the lines never start on, not even for the time of a second write.
    if (gpiod_line_request_bulk(&r.bulk, &request_config, r.values.data()) != 0) {
      const int err = errno;
      return Status::FromErrno(err, RequestError(r, config, impl->chip_name, err));
    }
    r.requested = true;
    ++impl->request_count;
  }

  return std::unique_ptr<GpiodTactors>(new GpiodTactors(std::move(impl)));
}

Status GpiodTactors::SafeOff(const GpioLinesConfig& config) {
  // The request itself drives the lines inactive (default values); the destructor writes them
  // off once more and releases them. After the release the kernel keeps that inactive level.
  Result<std::unique_ptr<GpiodTactors>> tactors = Open(config);
  if (!tactors.ok()) return tactors.status();
  tactors.value().reset();
  return {};
}

bool GpiodTactors::Set(int line, bool on, int64_t /*t_us*/) {
  if (line < 0 || line >= kTactorCount) return false;
  Request& r = impl_->requests[impl_->request_of[static_cast<size_t>(line)]];
  int& value = r.values[impl_->position_of[static_cast<size_t>(line)]];
  value = on ? 1 : 0;
  if (Write(r)) return true;
  value = 0;
  return false;
}

bool GpiodTactors::AllOff(int64_t /*t_us*/) {
  bool all = true;
  for (int i = 0; i < impl_->request_count; ++i) {
    Request& r = impl_->requests[static_cast<size_t>(i)];
    r.values.fill(0);
    all = Write(r) && all;  // carry on: the other request may still be writable
  }
  return all;
}

}  // namespace fs::drivers
