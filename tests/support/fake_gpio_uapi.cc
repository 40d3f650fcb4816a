// The fake GPIO character device (see fake_gpio_uapi.h): the chips' model, and the interposers
// that route libgpiod's libc calls for /dev/gpiochip* and /sys/bus/gpio to it.
#include "support/fake_gpio_uapi.h"

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <linux/gpio.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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
  requests.clear();
  writes.clear();
  changes.clear();
  // Reserved so that recording a write allocates nothing (the heap test).
  writes.reserve(1 << 14);
  changes.reserve(1 << 14);
  now_us = 0;
  fail_writes = false;
  write_attempts = 0;
  max_active = 0;
  chip_opens = 0;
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

int Fail(int err) {
  errno = err;
  return -1;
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

bool IsDevPath(std::string_view path) { return path.starts_with("/dev/gpiochip"); }
bool IsSysfsPath(std::string_view path) { return path.starts_with("/sys/bus/gpio/"); }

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
    const int chip = DevChip(p);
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

// 1 when `path` is the fake's (result in *rc), 0 to forward.
bool Stat(const char* path, struct stat* st, int* rc) {
  const std::string_view p(path);
  if (IsDevPath(p)) {
    const int chip = DevChip(p);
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

int ChipIoctl(const File& file, unsigned long request, void* arg) {
  Chip& chip = K().chips[file.chip];
  const auto lines = static_cast<unsigned>(chip.lines.size());
  switch (request) {
    case GPIO_GET_CHIPINFO_IOCTL: {
      auto* info = static_cast<gpiochip_info*>(arg);
      std::memset(info, 0, sizeof(*info));
      std::snprintf(info->name, sizeof(info->name), "gpiochip%u", file.chip);
      std::snprintf(info->label, sizeof(info->label), "%s", chip.label.c_str());
      info->lines = lines;
      return 0;
    }
    case GPIO_GET_LINEINFO_IOCTL: {
      auto* info = static_cast<gpioline_info*>(arg);
      const unsigned offset = info->line_offset;
      if (offset >= lines) return Fail(EINVAL);
      const Line& line = chip.lines[offset];
      std::memset(info, 0, sizeof(*info));
      info->line_offset = offset;
      if (line.requested || line.held_elsewhere) info->flags |= GPIOLINE_FLAG_KERNEL;
      if (line.output) info->flags |= GPIOLINE_FLAG_IS_OUT;
      if (line.active_low) info->flags |= GPIOLINE_FLAG_ACTIVE_LOW;
      std::snprintf(info->name, sizeof(info->name), "GPIO%u", offset);
      const std::string& consumer = line.requested ? line.consumer : line.other_consumer;
      std::snprintf(info->consumer, sizeof(info->consumer), "%s", consumer.c_str());
      return 0;
    }
    case GPIO_GET_LINEHANDLE_IOCTL: {
      auto* req = static_cast<gpiohandle_request*>(arg);
      if (req->lines == 0 || req->lines > GPIOHANDLES_MAX) return Fail(EINVAL);
      const bool out = (req->flags & GPIOHANDLE_REQUEST_OUTPUT) != 0;
      if (out && (req->flags & GPIOHANDLE_REQUEST_INPUT) != 0) return Fail(EINVAL);
      for (unsigned i = 0; i < req->lines; ++i) {
        if (req->lineoffsets[i] >= lines) return Fail(EINVAL);
        const Line& line = chip.lines[req->lineoffsets[i]];
        if (line.requested || line.held_elsewhere) return Fail(EBUSY);
      }
      Request r;
      r.chip = file.chip;
      r.flags = req->flags;
      r.consumer.assign(req->consumer_label,
                        strnlen(req->consumer_label, sizeof(req->consumer_label)));
      const bool active_low = (req->flags & GPIOHANDLE_REQUEST_ACTIVE_LOW) != 0;
      for (unsigned i = 0; i < req->lines; ++i) {
        const unsigned offset = req->lineoffsets[i];
        r.offsets.push_back(offset);
        r.default_values.push_back(req->default_values[i]);
        Line& line = chip.lines[offset];
        line.requested = true;
        line.output = out;
        line.active_low = active_low;
        line.consumer = r.consumer.empty() ? "?" : r.consumer;
        if (out) K().SetLevel(file.chip, offset, (req->default_values[i] != 0) ^ active_low);
      }
      K().requests.push_back(std::move(r));
      K().max_active = std::max(K().max_active, K().ActiveLines());
      const int fd = NewFile({Kind::kHandle, file.chip, K().requests.size() - 1, "", 0});
      if (fd < 0) return -1;
      req->fd = fd;
      return 0;
    }
    default:
      return Fail(ENOTTY);
  }
}

int HandleIoctl(const File& file, unsigned long request, void* arg) {
  const Request& r = K().requests[file.request];
  const bool active_low = (r.flags & GPIOHANDLE_REQUEST_ACTIVE_LOW) != 0;
  auto* data = static_cast<gpiohandle_data*>(arg);
  switch (request) {
    case GPIOHANDLE_SET_LINE_VALUES_IOCTL: {
      ++K().write_attempts;
      if (K().fail_writes) return Fail(EIO);
      if ((r.flags & GPIOHANDLE_REQUEST_OUTPUT) == 0) return Fail(EPERM);
      Write w;
      w.request = file.request;
      w.count = static_cast<unsigned>(r.offsets.size());
      for (unsigned i = 0; i < w.count; ++i) {
        w.values[i] = data->values[i] != 0 ? 1 : 0;
        K().SetLevel(r.chip, r.offsets[i], w.values[i] ^ active_low);
      }
      K().writes.push_back(w);
      K().max_active = std::max(K().max_active, K().ActiveLines());
      return 0;
    }
    case GPIOHANDLE_GET_LINE_VALUES_IOCTL: {
      std::memset(data, 0, sizeof(*data));
      for (size_t i = 0; i < r.offsets.size(); ++i) {
        data->values[i] =
            static_cast<uint8_t>(K().chips[r.chip].lines[r.offsets[i]].level ^ active_low);
      }
      return 0;
    }
    default:
      return Fail(EINVAL);
  }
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
  switch (it->second.kind) {
    case fake::Kind::kChip:
      return fake::ChipIoctl(it->second, request, arg);
    case fake::Kind::kHandle:
      return fake::HandleIoctl(it->second, request, arg);
    case fake::Kind::kSysfsDev:
      break;
  }
  return fake::Fail(ENOTTY);
}

int stat(const char* __restrict path, struct stat* __restrict st) noexcept {
  static const auto real = fake::Real<fake::StatFn>("stat");
  int rc = 0;
  return fake::Stat(path, st, &rc) ? rc : real(path, st);
}

int lstat(const char* __restrict path, struct stat* __restrict st) noexcept {
  static const auto real = fake::Real<fake::StatFn>("lstat");
  int rc = 0;
  return fake::Stat(path, st, &rc) ? rc : real(path, st);
}

int access(const char* path, int mode) noexcept {
  static const auto real = fake::Real<fake::AccessFn>("access");
  const std::string_view p(path);
  if (fake::IsDevPath(p)) {
    const int chip = fake::DevChip(p);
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

}  // extern "C"
