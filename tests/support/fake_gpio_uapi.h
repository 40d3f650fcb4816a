// A fake GPIO character device (the kernel's GPIO uAPI, linux/gpio.h, both its v1 and its v2
// halves, as a real kernel offers), for testing drivers/src/gpiod_tactors.cc through the real
// libgpiod 1.6 (v1 uAPI) and drivers/src/gpiod_v2_tactors.cc through the real libgpiod 2.x (v2
// uAPI) on a host without /dev/gpiochip*.
//
// What it fakes: linking fake_gpio_uapi.cc into a test executable defines open, open64, close,
// read, ioctl, poll, ppoll, stat, lstat, access, scandir and realpath there; being in the
// executable, they interpose over libc for libgpiod.so too (ELF symbol interposition), and
// forward every path and fd that is not the fake's to libc (dlsym(RTLD_NEXT)). These are the
// libc calls libgpiod makes to find, check, drive and wait on a chip (its undefined symbols,
// `nm -D --undefined-only`, and its source; see the tops of drivers/src/gpiod_tactors.cc,
// gpiod_v2_tactors.cc, gpiod_button.cc and gpiod_v2_button.cc):
//   - both: /dev/gpiochip<N> nodes (lstat, stat, open, close) and symlinks to them (lstat says
//     link, realpath resolves it), GPIO_GET_CHIPINFO_IOCTL;
//   - libgpiod 1.6: scandir("/dev"), access + read of /sys/bus/gpio/devices/gpiochip<N>/dev,
//     GPIO_GET_LINEINFO_IOCTL, GPIO_GET_LINEHANDLE_IOCTL and the handle's SET/GET_LINE_VALUES;
//     GPIO_GET_LINEEVENT_IOCTL (an input with edge events: gpioevent_request), ppoll() and
//     read() of struct gpioevent_data on its event fd;
//   - libgpiod 2.x: realpath("/sys/dev/char/<major>:<minor>/subsystem") == "/sys/bus/gpio",
//     GPIO_V2_GET_LINEINFO_IOCTL, GPIO_V2_GET_LINE_IOCTL and the request's
//     GPIO_V2_LINE_SET_VALUES / GET_VALUES / SET_CONFIG (its label search is ours: scandir);
//     an input requested with GPIO_V2_LINE_FLAG_EDGE_* (and a debounce attribute): ppoll() and
//     read() of struct gpio_v2_line_event on the request fd.
// It interposes for the whole executable, so a test that links it is a binary of its own (and
// cannot run under a sanitizer, which intercepts the same functions). A real character device
// that is not the fake's (/dev/null) is the real system's, sysfs included.
//
// How a test scripts it: K().Reset() before each test (one 58-line chip, "pinctrl-bcm2711"),
// then add chips or links or set the fields below to inject faults: Chip::deny_open (EACCES), a
// line held_elsewhere with its other_consumer (EBUSY, and the holder in the line info),
// fail_writes (EIO). Advance now_us as the test's clock. Afterwards assert on what the kernel
// saw: every request (whichever uAPI made it, in that uAPI's flag vocabulary), every value
// write, and each change of a line's physical level, stamped with now_us.
//
// Inputs: PullInput(chip, offset, level, t_us) is the world moving a pin (a button pressed). When
// a request with edge detection holds the line and asked for that edge, the kernel queues an
// event, LOGICAL as the kernel reports it (the request's active-low inverts), stamped t_us on
// CLOCK_MONOTONIC (v2 EVENT_CLOCK_REALTIME adds kRealtimeOffsetNs, so a test sees the wrong
// clock). A request's bias sets a floating input's level (pull-up: high). The fake does not
// debounce: it records the v2 debounce period and delivers every edge as pulled, which is what
// a v1 kernel does and what the software debounce must cope with. The fake's time does not pass
// on its own: poll/ppoll on its fds never sleep (nothing else could queue an edge), they say
// at once which fds have events.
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
  bool requested = false;  // held by a request (v1 line handle, v2 line request) of the fake
  bool output = false;
  bool active_low = false;  // the request's active-low flag for this line (cleared on release)
  int level = 0;            // physical: 1 = pin high
  std::string consumer;
  bool held_elsewhere = false;  // another program (or the kernel) holds the line
  std::string other_consumer;   // its consumer label, "" for a kernel user without one
  size_t request = 0;           // K().requests index of the request holding it, when requested
};

struct Chip {
  std::string label;
  std::vector<Line> lines;
  bool deny_open = false;  // open() and access(R_OK|W_OK) fail with EACCES
};

// One edge event the kernel queued for a request, as read() hands it out (either uAPI: the ids
// are the same numbers, GPIOEVENT_EVENT_* and GPIO_V2_LINE_EVENT_*).
struct Event {
  uint64_t timestamp_ns = 0;
  uint32_t id = 0;  // 1 rising, 2 falling (logical)
  unsigned offset = 0;
  uint32_t seqno = 0;
};

// One GPIO_GET_LINEHANDLE_IOCTL (v1) or GPIO_V2_GET_LINE_IOCTL (v2) as the kernel received it.
struct Request {
  int uapi = 1;  // which half of the uAPI made it
  unsigned chip = 0;
  std::vector<unsigned> offsets;
  // Per line, in the request's uAPI's vocabulary: v1, the request's one GPIOHANDLE_REQUEST_*
  // word (the same for every line); v2, the GPIO_V2_LINE_FLAG_* the line got (the config's
  // flags, or the first flags attribute whose mask holds the line).
  std::vector<uint64_t> line_flags;
  // Per line, the LOGICAL value it started at (v1 default_values; v2 the output-values
  // attribute, 0 for a line outside its mask).
  std::vector<int> default_values;
  std::string consumer;
  bool released = false;
  int reconfigurations = 0;  // v2 GPIO_V2_LINE_SET_CONFIG_IOCTL calls
  // Edge events (v1 GPIO_GET_LINEEVENT_IOCTL, or v2 EDGE_* flags on an input line).
  bool edge_events = false;
  uint32_t event_flags = 0;           // v1: the request's GPIOEVENT_REQUEST_* (v2: 0)
  std::vector<uint32_t> debounce_us;  // per line: v2's debounce attribute (v1: none, 0)
  std::vector<Event> events;          // every event queued, [next_event, end) not yet read
  size_t next_event = 0;
};

// One GPIOHANDLE_SET_LINE_VALUES_IOCTL (v1: every line of the request) or
// GPIO_V2_LINE_SET_VALUES_IOCTL (v2: the lines in its mask): the logical value of each line of
// the request after the write.
struct Write {
  size_t request = 0;
  unsigned count = 0;
  uint64_t mask = 0;  // bit i: the write set the request's line i (v1: all of them)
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

// An fd the fake handed out: a chip, a v1 line handle or event fd or v2 line request (one
// request), or a sysfs dev file being read.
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
  bool fail_writes = false;          // SET_LINE_VALUES (v1 and v2) fails with EIO
  bool fail_event_reads = false;     // read() of a request's events fails with EIO (chip gone)
  int write_attempts = 0;
  int max_active = 0;  // most lines active (motor on) at once, after any request or write
  int chip_opens = 0;
  int polls = 0;        // poll/ppoll calls that included a fake fd
  int event_reads = 0;  // read() calls on a request's fd that returned events
  // Symlinks in /dev to a chip node, e.g. a udev rule's "/dev/tactors" -> "/dev/gpiochip1".
  std::map<std::string, std::string> links;

  // One chip, gpiochip0 "pinctrl-bcm2711" with 58 free lines, no links, and nothing recorded.
  void Reset();
  // Sets a line's physical level; a change on chip 0 is recorded in `changes` at now_us.
  void SetLevel(unsigned chip, unsigned offset, int level);
  // Lines requested as outputs whose logical value is 1 (motor on).
  int ActiveLines() const;
  // The world drives an input pin to `level` (physical) at t_us: recorded as a level change (chip
  // 0) and, when it is an edge the holding request asked for, queued as that request's event.
  void PullInput(unsigned chip, unsigned offset, int level, int64_t t_us);
  // Events queued for `request` and not yet read.
  size_t PendingEvents(size_t request) const;
};

// What v2's EVENT_CLOCK_REALTIME adds to a timestamp (2026-01-01 in ns), so a request for the
// wrong clock shows in the test rather than passing unnoticed.
inline constexpr uint64_t kRealtimeOffsetNs = 1'767'225'600'000'000'000ULL;

// The one fake kernel of the process (never destroyed: libc calls go on until exit).
Kernel& K();

// For gtest's failure messages: "{90000us GPIO17 high}".
void PrintTo(const LevelChange& c, std::ostream* os);

}  // namespace fs::testing::fake_gpio
