// The fake GPIO character device (see fake_gpio_uapi.h): the chips' model, and the interposers
// that route libgpiod's libc calls for /dev/gpiochip* and /sys/bus/gpio to it.
#include "support/fake_gpio_uapi.h"

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <linux/gpio.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <climits>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fs::testing::fake_gpio {

void Kernel::Reset() {
  chips.clear();
  chips.push_back({"pinctrl-bcm2711", std::vector<Line>(58), false});
  links.clear();
  requests.clear();
  writes.clear();
  changes.clear();
  // Reserved so that recording a write allocates nothing (the heap test).
  writes.reserve(1 << 14);
  changes.reserve(1 << 14);
  now_us = 0;
  fail_writes = false;
  fail_event_reads = false;
  write_attempts = 0;
  max_active = 0;
  chip_opens = 0;
  polls = 0;
  event_reads = 0;
}

void Kernel::SetLevel(unsigned chip, unsigned offset, int level) {
  Line& line = chips[chip].lines[offset];
  if (line.level == level) return;
  line.level = level;
  if (chip == 0) changes.push_back({now_us, offset, level});
}

int Kernel::ActiveLines() const {
  int n = 0;
  for (const Chip& c : chips) {
    for (const Line& l : c.lines) n += l.requested && l.output && (l.level ^ l.active_low) == 1;
  }
  return n;
}

namespace {

// The line's edge as the holding request sees it: 0 when no request with edge detection holds
// it or it did not ask for this edge; else GPIOEVENT_EVENT_* / GPIO_V2_LINE_EVENT_* (the same
// numbers), LOGICAL, as the kernel reads the value through active-low.
uint32_t EdgeId(const Request& r, size_t i, int old_level, int new_level, bool active_low) {
  if (!r.edge_events || old_level == new_level) return 0;
  const bool rising = (new_level ^ static_cast<int>(active_low)) == 1;
  if (r.uapi == 1) {
    const uint32_t want = rising ? GPIOEVENT_REQUEST_RISING_EDGE : GPIOEVENT_REQUEST_FALLING_EDGE;
    if ((r.event_flags & want) == 0) return 0;
  } else {
    const uint64_t want = rising ? GPIO_V2_LINE_FLAG_EDGE_RISING : GPIO_V2_LINE_FLAG_EDGE_FALLING;
    if ((r.line_flags[i] & want) == 0) return 0;
  }
  return rising ? GPIOEVENT_EVENT_RISING_EDGE : GPIOEVENT_EVENT_FALLING_EDGE;
}

}  // namespace

void Kernel::PullInput(unsigned chip, unsigned offset, int level, int64_t t_us) {
  Line& line = chips[chip].lines[offset];
  const int old_level = line.level;
  if (old_level == level) return;
  line.level = level;
  if (chip == 0) changes.push_back({t_us, offset, level});
  if (!line.requested || line.output) return;
  Request& r = requests[line.request];
  const auto at = std::find(r.offsets.begin(), r.offsets.end(), offset);
  if (at == r.offsets.end()) return;
  const auto i = static_cast<size_t>(at - r.offsets.begin());
  const uint32_t id = EdgeId(r, i, old_level, level, line.active_low);
  if (id == 0) return;
  uint64_t ns = static_cast<uint64_t>(t_us) * 1000;
  if (r.uapi == 2 && (r.line_flags[i] & GPIO_V2_LINE_FLAG_EVENT_CLOCK_REALTIME) != 0) {
    ns += kRealtimeOffsetNs;
  }
  r.events.push_back({ns, id, offset, static_cast<uint32_t>(r.events.size() + 1)});
}

size_t Kernel::PendingEvents(size_t request) const {
  const Request& r = requests[request];
  return r.events.size() - r.next_event;
}

Kernel& K() {
  static Kernel* kernel = new Kernel;  // never destroyed: libc calls go on until exit
  return *kernel;
}

void PrintTo(const LevelChange& c, std::ostream* os) {
  *os << "{" << c.t_us << "us GPIO" << c.offset << (c.level ? " high}" : " low}");
}

namespace {

constexpr unsigned kGpioMajor = 254;

template <typename Fn>
Fn Real(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

using OpenFn = int (*)(const char*, int, ...);
using CloseFn = int (*)(int);
using ReadFn = ssize_t (*)(int, void*, size_t);
using IoctlFn = int (*)(int, unsigned long, ...);
using StatFn = int (*)(const char*, struct stat*);
using AccessFn = int (*)(const char*, int);
using Selector = int (*)(const struct dirent*);
using Compare = int (*)(const struct dirent**, const struct dirent**);
using ScandirFn = int (*)(const char*, struct dirent***, Selector, Compare);
using RealpathFn = char* (*)(const char*, char*);

int Fail(int err) {
  errno = err;
  return -1;
}
char* FailNull(int err) {
  errno = err;
  return nullptr;
}

// "/dev/gpiochip<N>" -> N when chip N exists; -1 for any other /dev/gpiochip* path.
int DevChip(std::string_view path) {
  constexpr std::string_view kPrefix = "/dev/gpiochip";
  if (!path.starts_with(kPrefix)) return -1;
  const std::string_view digits = path.substr(kPrefix.size());
  if (digits.empty() ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return -1;
  }
  const unsigned long n = std::strtoul(std::string(digits).c_str(), nullptr, 10);
  return n < K().chips.size() ? static_cast<int>(n) : -1;
}

// "/sys/bus/gpio/devices/gpiochip<N>/dev" -> N; -1 for anything else under /sys/bus/gpio.
int SysfsChip(std::string_view path) {
  constexpr std::string_view kPrefix = "/sys/bus/gpio/devices/";
  constexpr std::string_view kSuffix = "/dev";
  if (!path.starts_with(kPrefix) || !path.ends_with(kSuffix)) return -1;
  const std::string_view name = path.substr(kPrefix.size(), path.size() - kPrefix.size() - 4);
  return DevChip(std::string("/dev/") + std::string(name));
}

// A symlink of K().links resolved to its chip node; any other path as it is.
std::string_view Resolved(std::string_view path) {
  const auto it = K().links.find(std::string(path));
  return it != K().links.end() ? std::string_view(it->second) : path;
}

bool IsLink(std::string_view path) { return K().links.contains(std::string(path)); }
bool IsDevPath(std::string_view path) { return path.starts_with("/dev/gpiochip") || IsLink(path); }
bool IsSysfsPath(std::string_view path) { return path.starts_with("/sys/bus/gpio/"); }

// libgpiod 2 asks sysfs which subsystem a character device is in:
// "/sys/dev/char/<major>:<minor>/subsystem". The fake answers for its own major; the rest is the
// real system's.
constexpr std::string_view kSysCharPrefix = "/sys/dev/char/";
bool IsFakeSysChar(std::string_view path) {
  return path.starts_with(std::string(kSysCharPrefix) + std::to_string(kGpioMajor) + ":");
}
// "/sys/dev/char/<kGpioMajor>:<N>/subsystem" -> N when chip N exists; -1 otherwise.
int SysCharChip(std::string_view path) {
  const std::string prefix = std::string(kSysCharPrefix) + std::to_string(kGpioMajor) + ":";
  constexpr std::string_view kSuffix = "/subsystem";
  if (!path.starts_with(prefix) || !path.ends_with(kSuffix)) return -1;
  const std::string_view minor =
      path.substr(prefix.size(), path.size() - prefix.size() - kSuffix.size());
  return DevChip(std::string("/dev/gpiochip") + std::string(minor));
}

int NewFile(File file) {
  static const auto real_open = Real<OpenFn>("open");
  const int fd = real_open("/dev/null", O_RDWR | O_CLOEXEC);  // a unique, real fd number
  if (fd < 0) return -1;
  K().files[fd] = std::move(file);
  return fd;
}

int Open(const char* path, int flags, mode_t mode, OpenFn real) {
  const std::string_view p(path);
  if (IsDevPath(p)) {
    const int chip = DevChip(Resolved(p));
    if (chip < 0) return Fail(ENOENT);
    if (K().chips[static_cast<size_t>(chip)].deny_open) return Fail(EACCES);
    ++K().chip_opens;
    return NewFile({Kind::kChip, static_cast<unsigned>(chip), 0, "", 0});
  }
  if (IsSysfsPath(p)) {
    const int chip = SysfsChip(p);
    if (chip < 0) return Fail(ENOENT);
    return NewFile({Kind::kSysfsDev, static_cast<unsigned>(chip), 0,
                    std::to_string(kGpioMajor) + ":" + std::to_string(chip) + "\n", 0});
  }
  return real(path, flags, mode);
}

// 1 when `path` is the fake's (result in *rc), 0 to forward. `follow`: stat, else lstat (which
// says a link is a link).
bool Stat(const char* path, struct stat* st, bool follow, int* rc) {
  const std::string_view p(path);
  if (!follow && IsLink(p) && DevChip(Resolved(p)) >= 0) {
    std::memset(st, 0, sizeof(*st));
    st->st_mode = S_IFLNK | 0777;
    *rc = 0;
    return true;
  }
  if (IsDevPath(p)) {
    const int chip = DevChip(Resolved(p));
    if (chip < 0) {
      *rc = Fail(ENOENT);
    } else {
      std::memset(st, 0, sizeof(*st));
      st->st_mode = S_IFCHR | 0660;
      st->st_rdev = makedev(kGpioMajor, static_cast<unsigned>(chip));
      *rc = 0;
    }
    return true;
  }
  if (IsSysfsPath(p)) {
    *rc = Fail(ENOENT);  // libgpiod only access()es and reads these
    return true;
  }
  return false;
}

void ReleaseHandle(const File& file) {
  Request& r = K().requests[file.request];
  r.released = true;
  for (unsigned offset : r.offsets) {
    Line& line = K().chips[r.chip].lines[offset];
    // Like gpiolib: the line is free again and forgets its flags; direction and level stay.
    line.requested = false;
    line.active_low = false;
    line.consumer.clear();
  }
}

bool Busy(const Line& line) { return line.requested || line.held_elsewhere; }

// A request granted: the lines are held, with their direction, polarity and (for an output)
// starting level, and a fd for it is handed out. Returns the fd or -1.
// `bias` per line: +1 pull-up, -1 pull-down, 0 none (an input then keeps its level).
int Grant(Request r, std::vector<bool> output, std::vector<bool> active_low,
          std::vector<int> bias) {
  for (size_t i = 0; i < r.offsets.size(); ++i) {
    Line& line = K().chips[r.chip].lines[r.offsets[i]];
    line.requested = true;
    line.output = output[i];
    line.active_low = active_low[i];
    line.consumer = r.consumer.empty() ? "?" : r.consumer;
    line.request = K().requests.size();
    if (output[i]) {
      K().SetLevel(r.chip, r.offsets[i], (r.default_values[i] != 0) ^ active_low[i]);
    } else if (bias[i] != 0) {
      K().SetLevel(r.chip, r.offsets[i], bias[i] > 0 ? 1 : 0);  // nothing else drives the pin
    }
  }
  const unsigned chip = r.chip;
  K().requests.push_back(std::move(r));
  K().max_active = std::max(K().max_active, K().ActiveLines());
  return NewFile({Kind::kHandle, chip, K().requests.size() - 1, "", 0});
}

std::string Consumer(const char* label, size_t size) { return {label, strnlen(label, size)}; }

// ---- v1 uAPI (libgpiod 1.x) ----

int V1LineInfo(const Chip& chip, gpioline_info* info) {
  const unsigned offset = info->line_offset;
  if (offset >= chip.lines.size()) return Fail(EINVAL);
  const Line& line = chip.lines[offset];
  std::memset(info, 0, sizeof(*info));
  info->line_offset = offset;
  if (Busy(line)) info->flags |= GPIOLINE_FLAG_KERNEL;
  if (line.output) info->flags |= GPIOLINE_FLAG_IS_OUT;
  if (line.active_low) info->flags |= GPIOLINE_FLAG_ACTIVE_LOW;
  std::snprintf(info->name, sizeof(info->name), "GPIO%u", offset);
  const std::string& consumer = line.requested ? line.consumer : line.other_consumer;
  std::snprintf(info->consumer, sizeof(info->consumer), "%s", consumer.c_str());
  return 0;
}

int V1Request(unsigned chip_index, gpiohandle_request* req) {
  const Chip& chip = K().chips[chip_index];
  if (req->lines == 0 || req->lines > GPIOHANDLES_MAX) return Fail(EINVAL);
  const bool out = (req->flags & GPIOHANDLE_REQUEST_OUTPUT) != 0;
  if (out && (req->flags & GPIOHANDLE_REQUEST_INPUT) != 0) return Fail(EINVAL);
  for (unsigned i = 0; i < req->lines; ++i) {
    if (req->lineoffsets[i] >= chip.lines.size()) return Fail(EINVAL);
    if (Busy(chip.lines[req->lineoffsets[i]])) return Fail(EBUSY);
  }
  Request r;
  r.uapi = 1;
  r.chip = chip_index;
  r.consumer = Consumer(req->consumer_label, sizeof(req->consumer_label));
  const bool active_low = (req->flags & GPIOHANDLE_REQUEST_ACTIVE_LOW) != 0;
  for (unsigned i = 0; i < req->lines; ++i) {
    r.offsets.push_back(req->lineoffsets[i]);
    r.line_flags.push_back(req->flags);
    r.default_values.push_back(req->default_values[i] != 0 ? 1 : 0);
  }
  const size_t n = r.offsets.size();
  const int fd = Grant(std::move(r), std::vector<bool>(n, out), std::vector<bool>(n, active_low),
                       std::vector<int>(n, 0));
  if (fd < 0) return -1;
  req->fd = fd;
  return 0;
}

// What the kernel's lineevent_create() accepts (gpiolib-cdev.c's GPIOHANDLE_REQUEST_VALID).
constexpr uint32_t kV1Bias = GPIOHANDLE_REQUEST_BIAS_PULL_UP | GPIOHANDLE_REQUEST_BIAS_PULL_DOWN |
                             GPIOHANDLE_REQUEST_BIAS_DISABLE;
constexpr uint32_t kV1Valid = GPIOHANDLE_REQUEST_INPUT | GPIOHANDLE_REQUEST_OUTPUT |
                              GPIOHANDLE_REQUEST_ACTIVE_LOW | GPIOHANDLE_REQUEST_OPEN_DRAIN |
                              GPIOHANDLE_REQUEST_OPEN_SOURCE | kV1Bias;

int V1EventRequest(unsigned chip_index, gpioevent_request* req) {
  const Chip& chip = K().chips[chip_index];
  const uint32_t flags = req->handleflags;
  if (req->lineoffset >= chip.lines.size()) return Fail(EINVAL);
  if ((flags & ~kV1Valid) != 0 || (req->eventflags & ~GPIOEVENT_REQUEST_BOTH_EDGES) != 0) {
    return Fail(EINVAL);
  }
  // "We don't look for events on output lines", and a bias needs a direction, at most one.
  if ((flags & (GPIOHANDLE_REQUEST_OUTPUT | GPIOHANDLE_REQUEST_OPEN_DRAIN |
                GPIOHANDLE_REQUEST_OPEN_SOURCE)) != 0) {
    return Fail(EINVAL);
  }
  const uint32_t bias = flags & kV1Bias;
  if ((bias & (bias - 1)) != 0) return Fail(EINVAL);
  if (bias != 0 && (flags & GPIOHANDLE_REQUEST_INPUT) == 0) return Fail(EINVAL);
  if (Busy(chip.lines[req->lineoffset])) return Fail(EBUSY);
  Request r;
  r.uapi = 1;
  r.chip = chip_index;
  r.consumer = Consumer(req->consumer_label, sizeof(req->consumer_label));
  r.offsets = {req->lineoffset};
  r.line_flags = {flags};
  r.default_values = {0};
  r.edge_events = true;
  r.event_flags = req->eventflags;
  r.debounce_us = {0};
  const int pull = (bias & GPIOHANDLE_REQUEST_BIAS_PULL_UP) != 0     ? 1
                   : (bias & GPIOHANDLE_REQUEST_BIAS_PULL_DOWN) != 0 ? -1
                                                                     : 0;
  const int fd =
      Grant(std::move(r), {false}, {(flags & GPIOHANDLE_REQUEST_ACTIVE_LOW) != 0}, {pull});
  if (fd < 0) return -1;
  req->fd = fd;
  return 0;
}

int V1HandleIoctl(const File& file, unsigned int request, void* arg) {
  const Request& r = K().requests[file.request];
  auto* data = static_cast<gpiohandle_data*>(arg);
  switch (request) {
    case GPIOHANDLE_SET_LINE_VALUES_IOCTL: {
      ++K().write_attempts;
      if (K().fail_writes) return Fail(EIO);
      if ((r.line_flags[0] & GPIOHANDLE_REQUEST_OUTPUT) == 0) return Fail(EPERM);
      Write w;
      w.request = file.request;
      w.count = static_cast<unsigned>(r.offsets.size());
      w.mask = w.count == 64 ? ~uint64_t{0} : (uint64_t{1} << w.count) - 1;
      for (unsigned i = 0; i < w.count; ++i) {
        const Line& line = K().chips[r.chip].lines[r.offsets[i]];
        w.values[i] = data->values[i] != 0 ? 1 : 0;
        K().SetLevel(r.chip, r.offsets[i], w.values[i] ^ line.active_low);
      }
      K().writes.push_back(w);
      K().max_active = std::max(K().max_active, K().ActiveLines());
      return 0;
    }
    case GPIOHANDLE_GET_LINE_VALUES_IOCTL: {
      std::memset(data, 0, sizeof(*data));
      for (size_t i = 0; i < r.offsets.size(); ++i) {
        const Line& line = K().chips[r.chip].lines[r.offsets[i]];
        data->values[i] = static_cast<uint8_t>(line.level ^ line.active_low);
      }
      return 0;
    }
    default:
      return Fail(EINVAL);
  }
}

// ---- v2 uAPI (libgpiod 2.x) ----

constexpr uint64_t kV2Edge = GPIO_V2_LINE_FLAG_EDGE_RISING | GPIO_V2_LINE_FLAG_EDGE_FALLING;
constexpr uint64_t kV2Drive = GPIO_V2_LINE_FLAG_OPEN_DRAIN | GPIO_V2_LINE_FLAG_OPEN_SOURCE;
constexpr uint64_t kV2Bias = GPIO_V2_LINE_FLAG_BIAS_PULL_UP | GPIO_V2_LINE_FLAG_BIAS_PULL_DOWN |
                             GPIO_V2_LINE_FLAG_BIAS_DISABLED;
constexpr uint64_t kV2Direction = GPIO_V2_LINE_FLAG_INPUT | GPIO_V2_LINE_FLAG_OUTPUT;
constexpr uint64_t kV2Valid = GPIO_V2_LINE_FLAG_ACTIVE_LOW | kV2Direction | kV2Edge | kV2Drive |
                              kV2Bias | GPIO_V2_LINE_FLAG_EVENT_CLOCK_REALTIME |
                              GPIO_V2_LINE_FLAG_EVENT_CLOCK_HTE;

bool AllZero(const uint32_t* words, size_t n) {
  return std::all_of(words, words + n, [](uint32_t w) { return w == 0; });
}

// The kernel's gpio_v2_line_flags_validate(): what a line may be asked for.
bool V2FlagsValid(uint64_t flags) {
  if ((flags & ~kV2Valid) != 0) return false;  // unknown, or USED (info only)
  if ((flags & kV2Direction) == kV2Direction) return false;
  if ((flags & kV2Edge) != 0 && (flags & GPIO_V2_LINE_FLAG_INPUT) == 0) return false;
  if ((flags & kV2Drive) == kV2Drive) return false;
  if ((flags & kV2Drive) != 0 && (flags & GPIO_V2_LINE_FLAG_OUTPUT) == 0) return false;
  if ((flags & kV2Bias) != 0 && (flags & kV2Direction) == 0) return false;
  const uint64_t bias = flags & kV2Bias;
  return (bias & (bias - 1)) == 0;  // at most one bias
}

// As the kernel reads a config: a line's flags are those of the first flags attribute whose
// mask holds it, else the config's; its output value the first output-values attribute's, else 0.
uint64_t V2LineFlags(const gpio_v2_line_config& c, unsigned i) {
  for (unsigned a = 0; a < c.num_attrs; ++a) {
    if (c.attrs[a].attr.id == GPIO_V2_LINE_ATTR_ID_FLAGS && ((c.attrs[a].mask >> i) & 1) != 0) {
      return c.attrs[a].attr.flags;
    }
  }
  return c.flags;
}
int V2OutputValue(const gpio_v2_line_config& c, unsigned i) {
  for (unsigned a = 0; a < c.num_attrs; ++a) {
    if (c.attrs[a].attr.id == GPIO_V2_LINE_ATTR_ID_OUTPUT_VALUES &&
        ((c.attrs[a].mask >> i) & 1) != 0) {
      return static_cast<int>((c.attrs[a].attr.values >> i) & 1);
    }
  }
  return 0;
}

// The first debounce attribute whose mask holds line i, else 0 (not debounced).
uint32_t V2Debounce(const gpio_v2_line_config& c, unsigned i) {
  for (unsigned a = 0; a < c.num_attrs; ++a) {
    if (c.attrs[a].attr.id == GPIO_V2_LINE_ATTR_ID_DEBOUNCE && ((c.attrs[a].mask >> i) & 1) != 0) {
      return c.attrs[a].attr.debounce_period_us;
    }
  }
  return 0;
}

// The kernel's gpio_v2_line_config_validate() for `lines` lines.
bool V2ConfigValid(const gpio_v2_line_config& c, unsigned lines) {
  if (c.num_attrs > GPIO_V2_LINE_NUM_ATTRS_MAX) return false;
  if (!AllZero(c.padding, sizeof(c.padding) / sizeof(c.padding[0]))) return false;
  for (unsigned i = 0; i < lines; ++i) {
    if (!V2FlagsValid(V2LineFlags(c, i))) return false;
  }
  return true;
}

int V2LineInfo(const Chip& chip, gpio_v2_line_info* info) {
  if (!AllZero(info->padding, sizeof(info->padding) / sizeof(info->padding[0]))) {
    return Fail(EINVAL);
  }
  const unsigned offset = info->offset;
  if (offset >= chip.lines.size()) return Fail(EINVAL);
  const Line& line = chip.lines[offset];
  std::memset(info, 0, sizeof(*info));
  info->offset = offset;
  if (Busy(line)) info->flags |= GPIO_V2_LINE_FLAG_USED;
  info->flags |= line.output ? GPIO_V2_LINE_FLAG_OUTPUT : GPIO_V2_LINE_FLAG_INPUT;
  if (line.active_low) info->flags |= GPIO_V2_LINE_FLAG_ACTIVE_LOW;
  std::snprintf(info->name, sizeof(info->name), "GPIO%u", offset);
  const std::string& consumer = line.requested ? line.consumer : line.other_consumer;
  std::snprintf(info->consumer, sizeof(info->consumer), "%s", consumer.c_str());
  return 0;
}

int V2Request(unsigned chip_index, gpio_v2_line_request* req) {
  const Chip& chip = K().chips[chip_index];
  if (req->num_lines == 0 || req->num_lines > GPIO_V2_LINES_MAX) return Fail(EINVAL);
  if (!AllZero(req->padding, sizeof(req->padding) / sizeof(req->padding[0]))) return Fail(EINVAL);
  if (!V2ConfigValid(req->config, req->num_lines)) return Fail(EINVAL);
  for (unsigned i = 0; i < req->num_lines; ++i) {
    if (req->offsets[i] >= chip.lines.size()) return Fail(EINVAL);
    if (Busy(chip.lines[req->offsets[i]])) return Fail(EBUSY);
    for (unsigned j = 0; j < i; ++j) {
      if (req->offsets[j] == req->offsets[i]) return Fail(EBUSY);  // the kernel's second take
    }
  }
  Request r;
  r.uapi = 2;
  r.chip = chip_index;
  r.consumer = Consumer(req->consumer, sizeof(req->consumer));
  std::vector<bool> output, active_low;
  std::vector<int> bias;
  for (unsigned i = 0; i < req->num_lines; ++i) {
    const uint64_t flags = V2LineFlags(req->config, i);
    r.offsets.push_back(req->offsets[i]);
    r.line_flags.push_back(flags);
    r.default_values.push_back(V2OutputValue(req->config, i));
    r.debounce_us.push_back(V2Debounce(req->config, i));
    r.edge_events = r.edge_events || (flags & kV2Edge) != 0;
    output.push_back((flags & GPIO_V2_LINE_FLAG_OUTPUT) != 0);
    active_low.push_back((flags & GPIO_V2_LINE_FLAG_ACTIVE_LOW) != 0);
    bias.push_back((flags & GPIO_V2_LINE_FLAG_BIAS_PULL_UP) != 0     ? 1
                   : (flags & GPIO_V2_LINE_FLAG_BIAS_PULL_DOWN) != 0 ? -1
                                                                     : 0);
  }
  const int fd = Grant(std::move(r), std::move(output), std::move(active_low), std::move(bias));
  if (fd < 0) return -1;
  req->fd = fd;
  return 0;
}

int V2RequestIoctl(const File& file, unsigned int request, void* arg) {
  Request& r = K().requests[file.request];
  const auto count = static_cast<unsigned>(r.offsets.size());
  switch (request) {
    case GPIO_V2_LINE_SET_VALUES_IOCTL: {
      const auto* values = static_cast<const gpio_v2_line_values*>(arg);
      ++K().write_attempts;
      if (K().fail_writes) return Fail(EIO);
      if (values->mask == 0) return Fail(EINVAL);
      Write w;
      w.request = file.request;
      w.count = count;
      w.mask = values->mask & (count == 64 ? ~uint64_t{0} : (uint64_t{1} << count) - 1);
      for (unsigned i = 0; i < count; ++i) {
        const Line& line = K().chips[r.chip].lines[r.offsets[i]];
        if (((w.mask >> i) & 1) != 0 && !line.output) return Fail(EPERM);
      }
      for (unsigned i = 0; i < count; ++i) {
        const Line& line = K().chips[r.chip].lines[r.offsets[i]];
        if (((w.mask >> i) & 1) != 0) {
          K().SetLevel(
              r.chip, r.offsets[i],
              static_cast<int>((values->bits >> i) & 1) ^ static_cast<int>(line.active_low));
        }
        w.values[i] = static_cast<uint8_t>(line.level ^ line.active_low);
      }
      K().writes.push_back(w);
      K().max_active = std::max(K().max_active, K().ActiveLines());
      return 0;
    }
    case GPIO_V2_LINE_GET_VALUES_IOCTL: {
      auto* values = static_cast<gpio_v2_line_values*>(arg);
      uint64_t bits = 0;
      for (unsigned i = 0; i < count; ++i) {
        const Line& line = K().chips[r.chip].lines[r.offsets[i]];
        if (((values->mask >> i) & 1) != 0 && (line.level ^ line.active_low) != 0) {
          bits |= uint64_t{1} << i;
        }
      }
      values->bits = bits;
      return 0;
    }
    case GPIO_V2_LINE_SET_CONFIG_IOCTL: {
      // Direction, polarity and (for an output) the value, per line, as in the request.
      const auto* config = static_cast<const gpio_v2_line_config*>(arg);
      if (!V2ConfigValid(*config, count)) return Fail(EINVAL);
      ++r.reconfigurations;
      for (unsigned i = 0; i < count; ++i) {
        const uint64_t flags = V2LineFlags(*config, i);
        Line& line = K().chips[r.chip].lines[r.offsets[i]];
        r.line_flags[i] = flags;
        line.output = (flags & GPIO_V2_LINE_FLAG_OUTPUT) != 0;
        line.active_low = (flags & GPIO_V2_LINE_FLAG_ACTIVE_LOW) != 0;
        if (line.output) {
          K().SetLevel(r.chip, r.offsets[i], V2OutputValue(*config, i) ^ line.active_low);
        }
      }
      K().max_active = std::max(K().max_active, K().ActiveLines());
      return 0;
    }
    default:
      return Fail(ENOTTY);
  }
}

// ---- the chip fd: both halves, as a kernel offers them ----

int ChipIoctl(const File& file, unsigned int request, void* arg) {
  Chip& chip = K().chips[file.chip];
  switch (request) {
    case GPIO_GET_CHIPINFO_IOCTL: {
      auto* info = static_cast<gpiochip_info*>(arg);
      std::memset(info, 0, sizeof(*info));
      std::snprintf(info->name, sizeof(info->name), "gpiochip%u", file.chip);
      std::snprintf(info->label, sizeof(info->label), "%s", chip.label.c_str());
      info->lines = static_cast<unsigned>(chip.lines.size());
      return 0;
    }
    case GPIO_GET_LINEINFO_IOCTL:
      return V1LineInfo(chip, static_cast<gpioline_info*>(arg));
    case GPIO_GET_LINEHANDLE_IOCTL:
      return V1Request(file.chip, static_cast<gpiohandle_request*>(arg));
    case GPIO_GET_LINEEVENT_IOCTL:
      return V1EventRequest(file.chip, static_cast<gpioevent_request*>(arg));
    case GPIO_V2_GET_LINEINFO_IOCTL:
      return V2LineInfo(chip, static_cast<gpio_v2_line_info*>(arg));
    case GPIO_V2_GET_LINE_IOCTL:
      return V2Request(file.chip, static_cast<gpio_v2_line_request*>(arg));
    default:
      return Fail(ENOTTY);
  }
}

int HandleIoctl(const File& file, unsigned int request, void* arg) {
  return K().requests[file.request].uapi == 2 ? V2RequestIoctl(file, request, arg)
                                              : V1HandleIoctl(file, request, arg);
}

// read() of a request's fd: whole events, as many as fit (v1 struct gpioevent_data, v2 struct
// gpio_v2_line_event); EINVAL for a buffer smaller than one or a request without edge events,
// EAGAIN when none is queued (the fake cannot block: nothing else would queue one).
ssize_t ReadEvents(const File& file, void* buf, size_t count) {
  Request& r = K().requests[file.request];
  const size_t size = r.uapi == 1 ? sizeof(gpioevent_data) : sizeof(gpio_v2_line_event);
  if (!r.edge_events || count < size) return Fail(EINVAL);
  if (K().fail_event_reads) return Fail(EIO);
  if (r.next_event == r.events.size()) return Fail(EAGAIN);
  size_t n = 0;
  auto* out = static_cast<unsigned char*>(buf);
  for (; n < count / size && r.next_event < r.events.size(); ++n) {
    const Event& e = r.events[r.next_event++];
    if (r.uapi == 1) {
      gpioevent_data data{};
      data.timestamp = e.timestamp_ns;
      data.id = e.id;
      std::memcpy(out + n * size, &data, size);
    } else {
      gpio_v2_line_event data{};
      data.timestamp_ns = e.timestamp_ns;
      data.id = e.id;
      data.offset = e.offset;
      data.seqno = e.seqno;
      data.line_seqno = e.seqno;
      std::memcpy(out + n * size, &data, size);
    }
  }
  ++K().event_reads;
  return static_cast<ssize_t>(n * size);
}

// poll() and ppoll() over fds some of which are the fake's: the fake's say at once whether an
// event is queued (POLLIN | POLLRDNORM, as the kernel's linereq_poll); the rest go to the real
// call with the fake's masked out (a negative fd is ignored), never sleeping when a fake fd is
// ready or when there are only fake fds. No allocation: the heap test waits through here.
// Returns -2 when no fd is the fake's (the caller forwards the whole call).
template <typename RealCall>
int FakePoll(pollfd* fds, nfds_t n, bool wait, RealCall real) {
  int fake = 0, ready = 0;
  for (nfds_t i = 0; i < n; ++i) {
    const auto it = K().files.find(fds[i].fd);
    if (it == K().files.end()) continue;
    ++fake;
    fds[i].revents = 0;
    if (it->second.kind == Kind::kHandle && K().PendingEvents(it->second.request) > 0) {
      fds[i].revents = static_cast<short>(fds[i].events & (POLLIN | POLLRDNORM));
    }
    ready += fds[i].revents != 0;
  }
  if (fake == 0) return -2;
  ++K().polls;
  if (static_cast<nfds_t>(fake) == n) return ready;
  // The fake fds of a call with real ones too, by position (enough for any test).
  std::array<std::pair<nfds_t, int>, 16> saved{};
  size_t masked = 0;
  for (nfds_t i = 0; i < n && masked < saved.size(); ++i) {
    if (!K().files.contains(fds[i].fd)) continue;
    saved[masked++] = {i, fds[i].fd};
    fds[i].fd = -1;
  }
  const int rc = real(wait && ready == 0);
  for (size_t m = 0; m < masked; ++m) fds[saved[m].first].fd = saved[m].second;
  if (rc < 0) return rc;
  // The real call zeroed the masked entries' revents: fill the fake's in again.
  for (nfds_t i = 0; i < n; ++i) {
    const auto it = K().files.find(fds[i].fd);
    if (it == K().files.end() || it->second.kind != Kind::kHandle) continue;
    if (K().PendingEvents(it->second.request) > 0) {
      fds[i].revents = static_cast<short>(fds[i].events & (POLLIN | POLLRDNORM));
    }
  }
  return rc + ready;
}

int DevScandir(struct dirent*** out, Selector selector, Compare compare) {
  std::vector<struct dirent*> picked;
  for (size_t i = 0; i < K().chips.size(); ++i) {
    auto* entry = static_cast<struct dirent*>(std::calloc(1, sizeof(struct dirent)));
    std::snprintf(entry->d_name, sizeof(entry->d_name), "gpiochip%zu", i);
    entry->d_type = DT_CHR;
    if (selector != nullptr && selector(entry) == 0) {
      std::free(entry);
      continue;
    }
    picked.push_back(entry);
  }
  if (compare != nullptr) {
    std::sort(picked.begin(), picked.end(),
              [compare](const dirent* a, const dirent* b) { return compare(&a, &b) < 0; });
  }
  auto* list =
      static_cast<struct dirent**>(std::malloc(std::max<size_t>(1, picked.size()) * sizeof(void*)));
  std::copy(picked.begin(), picked.end(), list);
  *out = list;
  return static_cast<int>(picked.size());
}

}  // namespace
}  // namespace fs::testing::fake_gpio

namespace fake = fs::testing::fake_gpio;

// ---------------------------------------------------------------------------------------------
// The interposers: the fake's paths and fds go to the fake, everything else to libc.
extern "C" {

int open(const char* path, int flags, ...) {
  static const auto real = fake::Real<fake::OpenFn>("open");
  mode_t mode = 0;
  if ((flags & O_CREAT) != 0 || (flags & O_TMPFILE) == O_TMPFILE) {
    va_list ap;
    va_start(ap, flags);
    mode = static_cast<mode_t>(va_arg(ap, int));
    va_end(ap);
  }
  return fake::Open(path, flags, mode, real);
}

int open64(const char* path, int flags, ...) {
  static const auto real = fake::Real<fake::OpenFn>("open64");
  mode_t mode = 0;
  if ((flags & O_CREAT) != 0 || (flags & O_TMPFILE) == O_TMPFILE) {
    va_list ap;
    va_start(ap, flags);
    mode = static_cast<mode_t>(va_arg(ap, int));
    va_end(ap);
  }
  return fake::Open(path, flags, mode, real);
}

int close(int fd) {
  static const auto real = fake::Real<fake::CloseFn>("close");
  auto it = fake::K().files.find(fd);
  if (it != fake::K().files.end()) {
    if (it->second.kind == fake::Kind::kHandle) fake::ReleaseHandle(it->second);
    fake::K().files.erase(it);
  }
  return real(fd);
}

ssize_t read(int fd, void* buf, size_t count) {
  static const auto real = fake::Real<fake::ReadFn>("read");
  auto it = fake::K().files.find(fd);
  if (it == fake::K().files.end()) return real(fd, buf, count);
  fake::File& file = it->second;
  if (file.kind == fake::Kind::kHandle) return fake::ReadEvents(file, buf, count);
  if (file.kind != fake::Kind::kSysfsDev) return fake::Fail(EINVAL);
  const size_t n = std::min(count, file.content.size() - file.pos);
  std::memcpy(buf, file.content.data() + file.pos, n);
  file.pos += n;
  return static_cast<ssize_t>(n);
}

int ioctl(int fd, unsigned long request, ...) noexcept {
  static const auto real = fake::Real<fake::IoctlFn>("ioctl");
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  auto it = fake::K().files.find(fd);
  if (it == fake::K().files.end()) return real(fd, request, arg);
  // The kernel takes the command as an unsigned int: libgpiod 2 passes GPIO_V2_GET_LINEINFO_IOCTL
  // through an int, which arrives here sign-extended (0xffffffffc100b405).
  const auto cmd = static_cast<unsigned int>(request);
  switch (it->second.kind) {
    case fake::Kind::kChip:
      return fake::ChipIoctl(it->second, cmd, arg);
    case fake::Kind::kHandle:
      return fake::HandleIoctl(it->second, cmd, arg);
    case fake::Kind::kSysfsDev:
      break;
  }
  return fake::Fail(ENOTTY);
}

int poll(struct pollfd* fds, nfds_t n, int timeout_ms) {
  static const auto real = fake::Real<int (*)(pollfd*, nfds_t, int)>("poll");
  const int rc = fake::FakePoll(fds, n, timeout_ms != 0,
                                [&](bool wait) { return real(fds, n, wait ? timeout_ms : 0); });
  return rc == -2 ? real(fds, n, timeout_ms) : rc;
}

int ppoll(struct pollfd* fds, nfds_t n, const struct timespec* timeout, const sigset_t* sigmask) {
  static const auto real =
      fake::Real<int (*)(pollfd*, nfds_t, const timespec*, const sigset_t*)>("ppoll");
  const timespec zero{0, 0};
  const bool blocks = timeout == nullptr || timeout->tv_sec != 0 || timeout->tv_nsec != 0;
  const int rc = fake::FakePoll(
      fds, n, blocks, [&](bool wait) { return real(fds, n, wait ? timeout : &zero, sigmask); });
  return rc == -2 ? real(fds, n, timeout, sigmask) : rc;
}

int stat(const char* __restrict path, struct stat* __restrict st) noexcept {
  static const auto real = fake::Real<fake::StatFn>("stat");
  int rc = 0;
  return fake::Stat(path, st, /*follow=*/true, &rc) ? rc : real(path, st);
}

int lstat(const char* __restrict path, struct stat* __restrict st) noexcept {
  static const auto real = fake::Real<fake::StatFn>("lstat");
  int rc = 0;
  return fake::Stat(path, st, /*follow=*/false, &rc) ? rc : real(path, st);
}

int access(const char* path, int mode) noexcept {
  static const auto real = fake::Real<fake::AccessFn>("access");
  const std::string_view p(path);
  if (fake::IsDevPath(p)) {
    const int chip = fake::DevChip(fake::Resolved(p));
    if (chip < 0) return fake::Fail(ENOENT);
    const bool wants_rw = (mode & (R_OK | W_OK)) != 0;
    if (wants_rw && fake::K().chips[static_cast<size_t>(chip)].deny_open) {
      return fake::Fail(EACCES);
    }
    return 0;
  }
  if (fake::IsSysfsPath(p)) return fake::SysfsChip(p) < 0 ? fake::Fail(ENOENT) : 0;
  return real(path, mode);
}

int scandir(const char* __restrict dir, struct dirent*** __restrict out, fake::Selector selector,
            fake::Compare compare) {
  static const auto real = fake::Real<fake::ScandirFn>("scandir");
  if (std::strcmp(dir, "/dev") == 0) return fake::DevScandir(out, selector, compare);
  return real(dir, out, selector, compare);
}

// libgpiod resolves a symlinked chip node (both versions), and libgpiod 2 asks sysfs for a
// chip's subsystem through it. The result is malloc()ed when `resolved` is null, as libc's.
char* realpath(const char* __restrict path, char* __restrict resolved) noexcept {
  static const auto real = fake::Real<fake::RealpathFn>("realpath");
  const std::string_view p(path);
  std::string answer;
  if (fake::IsDevPath(p)) {
    if (fake::DevChip(fake::Resolved(p)) < 0) return fake::FailNull(ENOENT);
    answer = fake::Resolved(p);
  } else if (fake::IsFakeSysChar(p)) {
    if (fake::SysCharChip(p) < 0) return fake::FailNull(ENOENT);
    answer = "/sys/bus/gpio";
  } else {
    return real(path, resolved);
  }
  if (resolved == nullptr) return strdup(answer.c_str());
  std::snprintf(resolved, PATH_MAX, "%s", answer.c_str());
  return resolved;
}

}  // extern "C"
