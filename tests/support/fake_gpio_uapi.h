// A fake GPIO character device (the kernel's v1 uAPI, linux/gpio.h), for testing
// drivers/src/gpiod_tactors.cc through the real libgpiod 1.6 on a host without /dev/gpiochip*.
//
// What it fakes: linking fake_gpio_uapi.cc into a test executable defines open, open64, close,
// read, ioctl, stat, lstat, access and scandir there; being in the executable, they interpose
// over libc for libgpiod.so too (ELF symbol interposition), and forward every path and fd that is
// not the fake's to libc (dlsym(RTLD_NEXT)). These are exactly the libc calls libgpiod 1.6 makes
// to find, check and drive a chip (see the top of drivers/src/gpiod_tactors.cc): /dev/gpiochip<N>
// nodes, their /sys/bus/gpio/devices/gpiochip<N>/dev entries, GPIO_GET_CHIPINFO_IOCTL,
// GPIO_GET_LINEINFO_IOCTL, GPIO_GET_LINEHANDLE_IOCTL and the handle's SET/GET_LINE_VALUES. It
// interposes for the whole executable, so a test that links it is a binary of its own (and
// cannot run under a sanitizer, which intercepts the same functions).
//
// How a test scripts it: K().Reset() before each test (one 58-line chip, "pinctrl-bcm2711"),
// then add chips or set the fields below to inject faults: Chip::deny_open (EACCES), a line
// held_elsewhere with its other_consumer (EBUSY, and the holder in the line info), fail_writes
// (EIO). Advance now_us as the test's clock. Afterwards assert on what the kernel saw: every
// request, every value write, and each change of a line's physical level, stamped with now_us.
#pragma once

#include <linux/gpio.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace fs::testing::fake_gpio {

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

// An fd the fake handed out: a chip, a line handle (one request), or a sysfs dev file being read.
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

  // One chip, gpiochip0 "pinctrl-bcm2711" with 58 free lines, and nothing recorded.
  void Reset();
  // Sets a line's physical level; a change on chip 0 is recorded in `changes` at now_us.
  void SetLevel(unsigned chip, unsigned offset, int level);
  // Lines requested as outputs whose logical value is 1 (motor on).
  int ActiveLines() const;
};

// The one fake kernel of the process (never destroyed: libc calls go on until exit).
Kernel& K();

// For gtest's failure messages: "{90000us GPIO17 high}".
void PrintTo(const LevelChange& c, std::ostream* os);

}  // namespace fs::testing::fake_gpio
