// GpiodTactors through the real libgpiod 1.6 library, tested at the kernel boundary.
//
// The host has no /dev/gpiochip*, so this executable fakes the GPIO character device (v1 uAPI,
// linux/gpio.h). It defines open, open64, close, read, ioctl, stat, lstat, access and scandir;
// being in the executable, they interpose over libc for libgpiod.so too (ELF symbol
// interposition), and forward every path and fd that is not the fake's to libc
// (dlsym(RTLD_NEXT)). These are exactly the libc calls libgpiod 1.6 makes to find, check and
// drive a chip (see the top of drivers/src/gpiod_tactors.cc). The fake chips record every
// request and every value write and each change of a line's level, stamped with a fake clock;
// they can refuse an open (EACCES), a request (EBUSY, with the holder in the line info) and a
// write (EIO). heap_guard.cc interposes malloc as well, to show Set() never allocates.
#include "fs/drivers/gpiod_tactors.h"

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/gpio.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "fs/drivers/gpio_lines.h"
#include "fs/firmware/scheduler.h"
#include "support/heap_guard.h"

// ---------------------------------------------------------------------------------------------
// The fake kernel.
namespace fake {

constexpr unsigned kGpioMajor = 254;

struct Line {
  bool requested = false;  // held by a line handle of the fake
  bool output = false;
  bool active_low = false;  // the handle's GPIOHANDLE_REQUEST_ACTIVE_LOW (cleared on release)
  int level = 0;            // physical: 1 = pin high
  std::string consumer;
  bool held_elsewhere = false;  // another program (or the kernel) holds the line
  std::string other_consumer;   // its consumer label, "" for a kernel user without one
};

struct Chip {
  std::string label;
  std::vector<Line> lines;
  bool deny_open = false;  // open() and access(R_OK|W_OK) fail with EACCES
};

// One GPIO_GET_LINEHANDLE_IOCTL as the kernel received it.
struct Request {
  unsigned chip = 0;
  std::vector<unsigned> offsets;
  uint32_t flags = 0;
  std::vector<int> default_values;
  std::string consumer;
  bool released = false;
};

// One GPIOHANDLE_SET_LINE_VALUES_IOCTL: the logical value for each line of the request.
struct Write {
  size_t request = 0;
  unsigned count = 0;
  std::array<uint8_t, GPIOHANDLES_MAX> values{};
  std::vector<int> Values() const { return {values.begin(), values.begin() + count}; }
};

// A line's physical level changed (by a request's default value or by a write).
struct LevelChange {
  int64_t t_us = 0;
  unsigned offset = 0;
  int level = 0;
  friend bool operator==(const LevelChange&, const LevelChange&) = default;
};

enum class Kind { kChip, kHandle, kSysfsDev };

struct File {
  Kind kind = Kind::kChip;
  unsigned chip = 0;
  size_t request = 0;
  std::string content;
  size_t pos = 0;
};

struct Kernel {
  std::vector<Chip> chips;
  std::vector<Request> requests;
  std::vector<Write> writes;
  std::vector<LevelChange> changes;  // chip 0 only
  std::map<int, File> files;         // fake fds (each backed by a real /dev/null fd)
  int64_t now_us = 0;                // the fake clock the changes are stamped with
  bool fail_writes = false;          // SET_LINE_VALUES fails with EIO
  int write_attempts = 0;
  int max_active = 0;  // most lines active (motor on) at once, after any request or write
  int chip_opens = 0;

  void Reset() {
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

  void SetLevel(unsigned chip, unsigned offset, int level) {
    Line& line = chips[chip].lines[offset];
    if (line.level == level) return;
    line.level = level;
    if (chip == 0) changes.push_back({now_us, offset, level});
  }

  int ActiveLines() const {
    int n = 0;
    for (const Chip& c : chips) {
      for (const Line& l : c.lines) n += l.requested && l.output && (l.level ^ l.active_low) == 1;
    }
    return n;
  }
};

Kernel& K() {
  static Kernel* kernel = new Kernel;  // never destroyed: libc calls go on until exit
  return *kernel;
}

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

}  // namespace fake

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

// ---------------------------------------------------------------------------------------------
// The tests.
namespace fake {
void PrintTo(const LevelChange& c, std::ostream* os) {
  *os << "{" << c.t_us << "us GPIO" << c.offset << (c.level ? " high}" : " low}");
}
}  // namespace fake

namespace fs::drivers {
namespace {

using Tactors = GpiodTactors;
using fake::K;
using fake::LevelChange;

constexpr int kUp = 0, kRight = 1, kDown = 2, kLeft = 3;
constexpr unsigned kUpPin = 17, kRightPin = 27, kDownPin = 22, kLeftPin = 23;
constexpr uint32_t kPulseUs = 90'000;
constexpr uint32_t kGapUs = 50'000;
constexpr int64_t kMaxOnUs = 250'000;
constexpr uint32_t kOutput = GPIOHANDLE_REQUEST_OUTPUT;
constexpr uint32_t kActiveLow = GPIOHANDLE_REQUEST_ACTIVE_LOW;

GpioLinesConfig ActiveHigh() {
  GpioLinesConfig config;
  config.chip = "gpiochip0";
  config.offsets = {kUpPin, kRightPin, kDownPin, kLeftPin};
  return config;
}

GpioLinesConfig DownActiveLow() {
  GpioLinesConfig config = ActiveHigh();
  config.active_low = {false, false, true, false};
  return config;
}

GpioLinesConfig AllActiveLow() {
  GpioLinesConfig config = ActiveHigh();
  config.active_low = {true, true, true, true};
  return config;
}

const fake::Line& Line(unsigned offset, unsigned chip = 0) { return K().chips[chip].lines[offset]; }
int Level(unsigned offset) { return Line(offset).level; }
std::vector<int> Levels() {
  return {Level(kUpPin), Level(kRightPin), Level(kDownPin), Level(kLeftPin)};
}

std::unique_ptr<Tactors> OpenOrDie(const GpioLinesConfig& config) {
  Result<std::unique_ptr<Tactors>> tactors = Tactors::Open(config);
  EXPECT_TRUE(tactors.ok()) << tactors.status().message();
  return tactors.ok() ? std::move(tactors.value()) : nullptr;
}

std::string OpenError(const GpioLinesConfig& config) {
  Result<std::unique_ptr<Tactors>> tactors = Tactors::Open(config);
  EXPECT_FALSE(tactors.ok()) << "opened";
  return tactors.ok() ? "(opened)" : tactors.status().message();
}

// What the tactor thread does: wake at every deadline up to `until`, on the fake clock the
// kernel stamps its level changes with.
void RunTo(firmware::Scheduler& scheduler, int64_t now, int64_t until) {
  for (int64_t t = now; t <= until;) {
    K().now_us = t;
    const int64_t next = scheduler.Advance(t, /*stamp_due_time=*/true);
    if (next == firmware::Scheduler::kIdle || next > until) break;
    t = next;
  }
  K().now_us = until;
  (void)scheduler.Advance(until, true);
}

class GpiodTactorsTest : public ::testing::Test {
 protected:
  void SetUp() override { K().Reset(); }
  void TearDown() override {
    // Every path out, including every error, closed what it opened.
    EXPECT_TRUE(K().files.empty()) << K().files.size() << " fake fds left open";
  }
};

TEST_F(GpiodTactorsTest, RequestsTheFourLinesAsOutputsInOneRequestStartingInactive) {
  auto tactors = OpenOrDie(ActiveHigh());
  ASSERT_NE(tactors, nullptr);
  ASSERT_EQ(K().requests.size(), 1u);
  const fake::Request& r = K().requests[0];
  EXPECT_EQ(r.offsets, (std::vector<unsigned>{kUpPin, kRightPin, kDownPin, kLeftPin}));
  EXPECT_EQ(r.flags, kOutput);
  EXPECT_EQ(r.default_values, (std::vector<int>{0, 0, 0, 0}));
  EXPECT_EQ(r.consumer, "fingersight");
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 0, 0}));
  EXPECT_TRUE(K().writes.empty()) << "the request alone sets the initial level";
  EXPECT_EQ(tactors->chip_name(), "gpiochip0");
}

TEST_F(GpiodTactorsTest, ActiveLowLinesAreRequestedWithTheKernelFlagAndStartHigh) {
  auto tactors = OpenOrDie(AllActiveLow());
  ASSERT_EQ(K().requests.size(), 1u);
  EXPECT_EQ(K().requests[0].flags, kOutput | kActiveLow);
  EXPECT_EQ(K().requests[0].default_values, (std::vector<int>{0, 0, 0, 0}));  // logical: off
  EXPECT_EQ(Levels(), (std::vector<int>{1, 1, 1, 1}));                        // physical: high
  // The pin never went low on the way: the only change per line is to high.
  EXPECT_EQ(K().changes,
            (std::vector<LevelChange>{
                {0, kUpPin, 1}, {0, kRightPin, 1}, {0, kDownPin, 1}, {0, kLeftPin, 1}}));
}

TEST_F(GpiodTactorsTest, MixedPolaritiesNeedOneRequestPerPolarityBecauseV1FlagsArePerRequest) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_EQ(K().requests.size(), 2u);
  EXPECT_EQ(K().requests[0].offsets, (std::vector<unsigned>{kUpPin, kRightPin, kLeftPin}));
  EXPECT_EQ(K().requests[0].flags, kOutput);
  EXPECT_EQ(K().requests[0].default_values, (std::vector<int>{0, 0, 0}));
  EXPECT_EQ(K().requests[1].offsets, (std::vector<unsigned>{kDownPin}));
  EXPECT_EQ(K().requests[1].flags, kOutput | kActiveLow);
  EXPECT_EQ(K().requests[1].default_values, (std::vector<int>{0}));
  for (const fake::Request& r : K().requests) EXPECT_EQ(r.consumer, "fingersight");
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  EXPECT_EQ(Line(kDownPin).consumer, "fingersight");
  EXPECT_TRUE(Line(kDownPin).output);
}

TEST_F(GpiodTactorsTest, ClockwiseCueDrivesEachLineOnThenOffInRingOrderAtTheKernel) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_NE(tactors, nullptr);
  K().changes.clear();  // the request's initial levels are the test above
  firmware::Scheduler scheduler(*tactors, kMaxOnUs);
  const firmware::Pattern cw = firmware::Pattern::Sequence(
      {kUp, kRight, kDown, kLeft}, kPulseUs, kGapUs, firmware::CuePriority::kCorrective, 0);
  ASSERT_TRUE(scheduler.Submit(cw, 1'000));
  RunTo(scheduler, 0, 1'000'000);

  // Down is active-low: on is the pin going low.
  EXPECT_EQ(K().changes, (std::vector<LevelChange>{{1'000, kUpPin, 1},
                                                   {91'000, kUpPin, 0},
                                                   {141'000, kRightPin, 1},
                                                   {231'000, kRightPin, 0},
                                                   {281'000, kDownPin, 0},
                                                   {371'000, kDownPin, 1},
                                                   {421'000, kLeftPin, 1},
                                                   {511'000, kLeftPin, 0}}));
  // One write per edge, each covering its whole request, logical values.
  ASSERT_EQ(K().writes.size(), 8u);
  EXPECT_EQ(K().writes[0].Values(), (std::vector<int>{1, 0, 0}));  // up, right, left
  EXPECT_EQ(K().writes[4].request, 1u);
  EXPECT_EQ(K().writes[4].Values(), (std::vector<int>{1}));  // down on, pin low
  EXPECT_EQ(K().writes[6].Values(), (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(scheduler.counters().write_failures, 0u);
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
}

TEST_F(GpiodTactorsTest, SetRewritesTheOtherLinesOfItsRequestWithTheirCurrentValues) {
  // A v1 write sets every line of the request; writing one line alone would force the rest low.
  auto tactors = OpenOrDie(ActiveHigh());
  ASSERT_TRUE(tactors->Set(kRight, true, 0));
  ASSERT_TRUE(tactors->Set(kLeft, true, 0));
  EXPECT_EQ(K().writes.back().Values(), (std::vector<int>{0, 1, 0, 1}));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 1, 0, 1}));
  ASSERT_TRUE(tactors->Set(kRight, false, 0));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 0, 1}));
}

TEST_F(GpiodTactorsTest, NeverTwoLinesActiveAtOnceAtTheKernelUnderPreemptingCues) {
  auto tactors = OpenOrDie(DownActiveLow());
  firmware::Scheduler scheduler(*tactors, kMaxOnUs);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> line(0, 3), priority(0, 2), gap_us(0, 200'000);
  int64_t t = 0;
  for (int i = 0; i < 300; ++i) {
    const auto p = static_cast<firmware::CuePriority>(priority(rng));
    const firmware::Pattern pattern =
        p == firmware::CuePriority::kGuidance
            ? firmware::Pattern::Sequence({line(rng)}, kPulseUs, kGapUs, p, 1)
            : firmware::Pattern::Sequence({line(rng), line(rng), line(rng)}, kPulseUs, kGapUs, p,
                                          2);
    const int64_t start = t + gap_us(rng);
    RunTo(scheduler, t, start);
    ASSERT_TRUE(scheduler.Submit(pattern, start));
    t = start;
  }
  RunTo(scheduler, t, t + 2'000'000);
  EXPECT_GT(K().changes.size(), 300u);
  EXPECT_EQ(K().max_active, 1) << "two motors were on at once";
  EXPECT_EQ(K().ActiveLines(), 0);
}

TEST_F(GpiodTactorsTest, AllOffLeavesEveryLineInactiveAndIsSafeToCallTwice) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_TRUE(tactors->Set(kDown, true, 0));
  ASSERT_EQ(Level(kDownPin), 0);
  EXPECT_TRUE(tactors->AllOff(0));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  EXPECT_TRUE(tactors->AllOff(0));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  EXPECT_EQ(K().writes.size(), 1u + 2u * 2u);  // Set, then both requests twice
  EXPECT_EQ(K().ActiveLines(), 0);
}

TEST_F(GpiodTactorsTest, DestructorTurnsEveryLineOffThenReleasesTheLinesAndClosesTheChip) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_TRUE(tactors->Set(kUp, true, 0));
  ASSERT_EQ(Level(kUpPin), 1);
  tactors.reset();
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));  // off, and the kernel keeps it so
  for (const fake::Request& r : K().requests) EXPECT_TRUE(r.released);
  for (unsigned pin : {kUpPin, kRightPin, kDownPin, kLeftPin}) {
    EXPECT_FALSE(Line(pin).requested) << "GPIO" << pin;
  }
  EXPECT_TRUE(K().files.empty());
}

TEST_F(GpiodTactorsTest, SafeOffFromAFreshProcessDrivesEveryLineInactiveAndReleasesThem) {
  // What a kill -9 leaves: the lines free again, but up (active-high) and down (active-low)
  // still driven on.
  K().chips[0].lines[kUpPin].output = true;
  K().chips[0].lines[kUpPin].level = 1;
  K().chips[0].lines[kDownPin].output = true;
  K().chips[0].lines[kDownPin].level = 0;
  const Status status = Tactors::SafeOff(DownActiveLow());
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(Levels(), (std::vector<int>{0, 0, 1, 0}));
  ASSERT_EQ(K().requests.size(), 2u);
  for (const fake::Request& r : K().requests) {
    EXPECT_EQ(r.consumer, "fingersight");
    EXPECT_TRUE(r.released);
    EXPECT_EQ(r.default_values, std::vector<int>(r.offsets.size(), 0));
  }
  // The requests themselves switched the motors off: up fell, down rose, nothing else moved.
  EXPECT_EQ(K().changes, (std::vector<LevelChange>{{0, kUpPin, 0}, {0, kDownPin, 1}}));
  for (unsigned pin : {kUpPin, kRightPin, kDownPin, kLeftPin}) {
    EXPECT_FALSE(Line(pin).requested) << "GPIO" << pin;
  }
}

TEST_F(GpiodTactorsTest, SafeOffReportsABusyLineLikeOpen) {
  K().chips[0].lines[kLeftPin].held_elsewhere = true;
  K().chips[0].lines[kLeftPin].other_consumer = "fingersight";
  const Status status = Tactors::SafeOff(ActiveHigh());
  EXPECT_EQ(status.message(),
            "gpio line 23 (left) on gpiochip0 is busy: held by 'fingersight' (stop that program "
            "or pick another pin)");
}

TEST_F(GpiodTactorsTest, SetReturnsFalseWhenTheKernelWriteFails) {
  auto tactors = OpenOrDie(ActiveHigh());
  K().fail_writes = true;
  EXPECT_FALSE(tactors->Set(kUp, true, 0));
  EXPECT_EQ(K().write_attempts, 1);
  EXPECT_EQ(Level(kUpPin), 0);
  EXPECT_FALSE(tactors->Set(7, true, 0)) << "no such line";
  EXPECT_EQ(K().write_attempts, 1);
}

TEST_F(GpiodTactorsTest, AFailedOnIsNotReplayedByTheNextWriteToTheSameRequest) {
  auto tactors = OpenOrDie(ActiveHigh());
  K().fail_writes = true;
  ASSERT_FALSE(tactors->Set(kUp, true, 0));
  K().fail_writes = false;
  ASSERT_TRUE(tactors->Set(kRight, true, 0));
  EXPECT_EQ(K().writes.back().Values(), (std::vector<int>{0, 1, 0, 0}));
  EXPECT_EQ(Levels(), (std::vector<int>{0, 1, 0, 0}));
}

TEST_F(GpiodTactorsTest, SchedulerRetriesTheAllOffAfterAFailedKernelWriteUntilItGoesThrough) {
  auto tactors = OpenOrDie(DownActiveLow());
  firmware::Scheduler scheduler(*tactors, kMaxOnUs);
  ASSERT_TRUE(scheduler.Submit(
      firmware::Pattern::Sequence({kRight}, kPulseUs, kGapUs, firmware::CuePriority::kGuidance, 1),
      0));
  K().fail_writes = true;
  (void)scheduler.Advance(0, true);
  EXPECT_EQ(K().write_attempts, 1 + 2);  // the edge, then AllOff tried both requests
  EXPECT_EQ(scheduler.counters().write_failures, 2u);
  EXPECT_EQ(scheduler.counters().output_faults, 1u);
  EXPECT_FALSE(scheduler.output_ok());
  K().fail_writes = false;
  (void)scheduler.Advance(1'000, true);  // the next wake tries again, and the kernel takes it
  EXPECT_EQ(K().write_attempts, 1 + 2 + 2);
  EXPECT_TRUE(scheduler.output_ok());
  EXPECT_EQ(K().ActiveLines(), 0);
}

TEST_F(GpiodTactorsTest, AllOffTriesEveryRequestEvenWhenAWriteFails) {
  auto tactors = OpenOrDie(DownActiveLow());
  K().fail_writes = true;
  EXPECT_FALSE(tactors->AllOff(0)) << "a failed write must be reported, so the caller retries";
  EXPECT_EQ(K().write_attempts, 2);
  K().fail_writes = false;  // the destructor's AllOff then succeeds
}

TEST_F(GpiodTactorsTest, SetAndAllOffAllocateNothing) {
  auto tactors = OpenOrDie(DownActiveLow());
  ASSERT_TRUE(tactors->Set(kUp, true, 0));  // warm up
  fs::testing::ArmHeapGuard();
  bool ok = true;
  for (int i = 0; i < 1000; ++i) {
    ok = tactors->Set(i % kTactorCount, true, i) && ok;
    ok = tactors->Set(i % kTactorCount, false, i) && ok;
  }
  tactors->AllOff(0);
  const int64_t allocations = fs::testing::DisarmHeapGuard();
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(K().writes.size(), 1u + 2000u + 2u);
}

TEST_F(GpiodTactorsTest, OpensTheChipByNamePathLabelOrNumber) {
  K().chips.push_back({"raspberrypi-exp-gpio", std::vector<fake::Line>(8), false});
  GpioLinesConfig config = ActiveHigh();
  config.offsets = {0, 1, 2, 3};
  for (const char* chip : {"gpiochip1", "/dev/gpiochip1", "raspberrypi-exp-gpio", "1"}) {
    SCOPED_TRACE(chip);
    K().requests.clear();
    config.chip = chip;
    auto tactors = OpenOrDie(config);
    ASSERT_NE(tactors, nullptr);
    EXPECT_EQ(tactors->chip_name(), "gpiochip1");
    ASSERT_EQ(K().requests.size(), 1u);
    EXPECT_EQ(K().requests[0].chip, 1u);
    ASSERT_TRUE(tactors->Set(kDown, true, 0));
    EXPECT_EQ(Line(2, 1).level, 1);
  }
  config = ActiveHigh();
  config.chip = "pinctrl-bcm2711";
  auto by_label = OpenOrDie(config);
  ASSERT_NE(by_label, nullptr);
  EXPECT_EQ(by_label->chip_name(), "gpiochip0");
}

TEST_F(GpiodTactorsTest, ChipNotFoundNamesTheChipAndGpiodetect) {
  GpioLinesConfig config = ActiveHigh();
  config.chip = "gpiochip9";
  EXPECT_EQ(OpenError(config),
            "gpio chip 'gpiochip9' not found (check tactors.chip; `gpiodetect` lists the chips)");
  config.chip = "no-such-label";
  EXPECT_EQ(OpenError(config),
            "gpio chip 'no-such-label' not found (check tactors.chip; "
            "`gpiodetect` lists the chips)");
}

TEST_F(GpiodTactorsTest, PermissionDeniedNamesTheDeviceAndTheUdevRule) {
  K().chips[0].deny_open = true;
  const std::string expected =
      "cannot open /dev/gpiochip0: permission denied (add the user to group gpio and install "
      "board/rpi4/99-fingersight.rules)";
  GpioLinesConfig config = ActiveHigh();
  for (const char* chip : {"gpiochip0", "/dev/gpiochip0", "0", "pinctrl-bcm2711"}) {
    SCOPED_TRACE(chip);
    config.chip = chip;
    EXPECT_EQ(OpenError(config), expected);
  }
}

TEST_F(GpiodTactorsTest, ABusyLineNamesTheLineAndItsHolder) {
  K().chips[0].lines[kUpPin].held_elsewhere = true;
  K().chips[0].lines[kUpPin].other_consumer = "pigpiod";
  EXPECT_EQ(OpenError(ActiveHigh()),
            "gpio line 17 (up) on gpiochip0 is busy: held by 'pigpiod' (stop that program or "
            "pick another pin)");
  EXPECT_TRUE(K().requests.empty());
}

TEST_F(GpiodTactorsTest, ALineTheKernelUsesWithoutAConsumerIsReportedAsMuxed) {
  K().chips[0].lines[kDownPin].held_elsewhere = true;
  EXPECT_EQ(OpenError(DownActiveLow()),
            "gpio line 22 (down) on gpiochip0 is busy: in use by the kernel, e.g. muxed to I2C, "
            "SPI or UART (disable that function or pick another pin)");
  // The active-high request had succeeded; it was released and its lines left off.
  ASSERT_EQ(K().requests.size(), 1u);
  EXPECT_TRUE(K().requests[0].released);
  EXPECT_EQ(Level(kUpPin), 0);
}

TEST_F(GpiodTactorsTest, AnOffsetBeyondTheChipNamesTheLineAndTheChipsLineCount) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kLeft] = 58;
  EXPECT_EQ(OpenError(config),
            "gpio line 58 (left) is out of range: gpiochip0 has 58 lines, offsets 0-57 (check "
            "tactors.pins and tactors.chip)");
}

TEST_F(GpiodTactorsTest, ANodeThatIsNotAGpioChipIsReportedAsSuch) {
  GpioLinesConfig config = ActiveHigh();
  config.chip = "/dev/null";  // a real character device, but no /sys/bus/gpio entry
  EXPECT_EQ(OpenError(config),
            "'/dev/null' is not a gpio chip (check tactors.chip; `gpiodetect` lists the chips)");
}

TEST_F(GpiodTactorsTest, DuplicateOffsetsFailBeforeTheKernelIsAsked) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kDown] = kUpPin;
  EXPECT_EQ(OpenError(config),
            "tactors.pins: offset 17 is used for both up and down (each tactor needs its own "
            "line)");
  EXPECT_EQ(K().chip_opens, 0);
}

TEST(GpioLines, DuplicateOffsetsNameBothTactors) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kLeft] = kRightPin;
  EXPECT_EQ(CheckGpioLines(config).message(),
            "tactors.pins: offset 27 is used for both right and left (each tactor needs its own "
            "line)");
}

TEST(GpioLines, NegativeOffsetNamesTheTactor) {
  GpioLinesConfig config = ActiveHigh();
  config.offsets[kRight] = -1;
  EXPECT_EQ(CheckGpioLines(config).message(),
            "tactors.pins: offset -1 for right is negative (use the line number on the chip, e.g. "
            "17 for GPIO17)");
}

TEST(GpioLines, EmptyChipIsAConfigError) {
  GpioLinesConfig config = ActiveHigh();
  config.chip.clear();
  EXPECT_EQ(CheckGpioLines(config).message(),
            "tactors.chip is empty (name the chip, e.g. gpiochip0; `gpiodetect` lists the chips)");
}

TEST(GpioLines, DistinctNonNegativeOffsetsAreFine) {
  EXPECT_TRUE(CheckGpioLines(ActiveHigh()).ok());
  EXPECT_TRUE(CheckGpioLines(DownActiveLow()).ok());
}

}  // namespace
}  // namespace fs::drivers
