// The wearer's push button: one GPIO input line through libgpiod (GpioButton, 1.6 or 2.x as for
// the tactors, gpiod_tactors.h) and the pure logic that turns its edges into gestures
// (ButtonGestures): short press = pause/resume, long press = switch tool or reach mode, double
// press = repeat the last cue. What each gesture does is the firmware's; this file only decides
// which one the wearer made and when.
//
// Wiring (drivers/README.md): a momentary switch between the GPIO pin and GND, the SoC's internal
// pull-up (bias = kPullUp) and active_low = true, so the kernel reports "pressed" as a rising
// logical edge.
//
// Timing, all from the kernel's edge timestamps (CLOCK_MONOTONIC, microseconds) and the `now_us`
// the caller polls with, on the same clock:
//
//   debounce_ms  an edge within debounce_ms of the previous ACCEPTED edge is bounce: ignored and
//                counted (bounces()). If the line then rests in the other state (a glitch, or a
//                burst that ends on the other side), that state is taken at the end of the window,
//                so the decoder never stays out of step with the pin.
//   long_ms      held for long_ms: kLong is reported AT press + long_ms while still held (the
//                wearer feels the answer without letting go); the release after it gives nothing.
//   double_ms    released before long_ms: kShort is reported at release + double_ms unless a
//                second press starts within double_ms of the release (strictly less); a short
//                second press makes it kDouble, reported at the second release. A second press
//                held to long_ms is a long press: kShort (for the first) then kLong, both at
//                second press + long_ms, so no press is lost. double_ms = 0: no double press,
//                kShort at the release.
//
//   the pin (low = pressed)                   decided (^)
//   ---\______/-------------------------      short:  release + double_ms, no 2nd press by then
//              |<-- double_ms -->^
//   ---\____________________________/---      long:   press + long_ms, while still held
//      |<------- long_ms ------->^
//   ---\______/----\______/-----------------  double: the 2nd release (the 2nd press came
//                          ^                           within double_ms of the 1st release)
//
// A press already held when the decoder starts is ignored until it is released (its release
// alone is not a gesture), so a button held at boot does nothing.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "fs/base/status.h"

namespace fs::drivers {

// The `[button]` table as plain data, like gpio_lines.h: nothing here needs libgpiod.
struct ButtonConfig {
  // A fixed underlying type: a config value out of range is a value CheckButton can refuse, not UB.
  enum Bias : int { kAsIs, kPullUp, kPullDown, kDisabled };

  // The chip by name, path, label or number, or "auto" (kAutoChip, gpio_lines.h): as tactors.chip.
  std::string chip = "gpiochip0";
  // The line offset on that chip (on a Pi's main chip the BCM GPIO number); -1: no button.
  int line = -1;
  // The usual wiring is a switch to GND with the SoC's pull-up.
  Bias bias = kPullUp;
  // true: pressed = pin low (switch to GND). The kernel inverts, so edges arrive as logical.
  bool active_low = true;
  int debounce_ms = 20;
  int long_ms = 700;
  int double_ms = 350;
};

inline constexpr int kMaxButtonDebounceMs = 100;
inline constexpr int kMaxButtonLongMs = 10'000;
inline constexpr int kMaxButtonDoubleMs = 2'000;

// The checks that need no hardware: a chip is named, line >= -1, a known bias, debounce_ms in
// 0..kMaxButtonDebounceMs, long_ms above debounce_ms and at most kMaxButtonLongMs, double_ms 0 or
// above debounce_ms and at most kMaxButtonDoubleMs (a second press within the debounce window of
// the release would be bounce, so a double press could never happen). Returns kInvalidArgument
// with one line naming the key (`button.chip`, `button.line`, `button.bias`,
// `button.debounce_ms`, `button.long_ms`, `button.double_ms`) and the fix. Any thread.
Status CheckButton(const ButtonConfig& config);

// "as-is", "pull-up", "pull-down", "disabled" (the names the `button.bias` key takes). Parse
// returns kInvalidArgument naming `button.bias` and the four names for anything else. Any thread.
Result<ButtonConfig::Bias> ParseButtonBias(std::string_view name);
const char* ButtonBiasName(ButtonConfig::Bias bias);

// One edge of the line as the kernel reported it: logical (active-low already applied).
struct ButtonEdge {
  bool pressed = false;
  int64_t t_us = 0;  // CLOCK_MONOTONIC, the kernel's timestamp of the edge
  friend bool operator==(const ButtonEdge&, const ButtonEdge&) = default;
};

class GpioButton {
 public:
  enum class Wait { kEdge, kTimeout, kError };

  // Start-up thread. Checks the config (CheckButton; line -1 is kInvalidArgument here: there is
  // no button to open), opens the chip as GpiodTactors::Open does and requests the line as an
  // input with events on both edges, the bias, active-low and, where the uAPI offers it (v2),
  // the kernel's debounce of debounce_ms; consumer "fingersight-button". v1 has no kernel
  // debounce: ButtonGestures debounces in software (on v2 too, where it changes nothing: the
  // kernel's edges are more than debounce_ms apart). Errors, each one line naming button.chip
  // or button.line and the fix: chip not found (kNotFound), permission denied
  // (kPermissionDenied), not a gpio chip (kUnimplemented), offset beyond the chip (kOutOfRange),
  // line busy and who holds it (kUnavailable), the config (kInvalidArgument). Nothing stays open
  // on error.
  static Result<std::unique_ptr<GpioButton>> Open(const ButtonConfig& config);

  // Releases the line and closes the chip.
  ~GpioButton();
  GpioButton(const GpioButton&) = delete;
  GpioButton& operator=(const GpioButton&) = delete;

  // The request's fd: readable (POLLIN) when an edge is queued, for the loop's own poll().
  // Edges already read into the driver's buffer do not show there: call WaitEvent(0, ...) until
  // it returns kTimeout after poll() said readable.
  int fd() const;

  // The button thread (one thread only). Hands out one edge: first any left in the driver's
  // buffer (no syscall), else waits up to timeout_ms (0: do not block; < 0: forever) for the
  // kernel and reads what is queued, up to kEdgeBuffer at once. kError when the wait or the read
  // failed (errors() counts them; the request is then likely gone, e.g. the chip was unbound).
  // Never allocates or logs.
  Wait WaitEvent(int timeout_ms, ButtonEdge& out);

  // Whether the kernel debounces the line (v2 uAPI) or only ButtonGestures does (v1).
  bool kernel_debounce() const;
  // Failed waits or reads since Open.
  int64_t errors() const;
  // The kernel's name for the chip, e.g. "gpiochip0", for logs.
  const std::string& chip_name() const;

  static constexpr int kEdgeBuffer = 16;  // the v1 kernel's FIFO per line

 private:
  struct Impl;
  explicit GpioButton(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

enum class Gesture : uint8_t { kShort, kLong, kDouble };
const char* GestureName(Gesture gesture);  // "short", "long", "double"

struct ButtonGesture {
  Gesture kind = Gesture::kShort;
  int64_t t_us = 0;  // when it was decided (see the timing above), not when Poll ran
  friend bool operator==(const ButtonGesture&, const ButtonGesture&) = default;
};

// Pure logic: no clock, no I/O, no allocation, no locks. One thread (the one that reads the
// button) feeds it edges in time order and polls it; both return the gestures decided by then,
// in time order. The loop it expects: poll() the button's fd with the timeout
// NextDeadlineUs() - now; then Feed every queued edge (WaitEvent(0, ...) until kTimeout); then
// read now and Poll(now). Draining before Poll matters: a release stamped just before long_ms
// but fed after a Poll past long_ms comes too late to undo the long press Poll decided.
class ButtonGestures {
 public:
  // One call decides few gestures: each needs a press of its own, and one call sees at most
  // one edge and one debounce window closing (e.g. a short and a long from one deadline, then
  // the edge's own). The stress test checks that no call comes near four.
  static constexpr int kMaxPerCall = 4;
  struct Out {
    std::array<ButtonGesture, kMaxPerCall> items{};
    int count = 0;
    const ButtonGesture* begin() const { return items.data(); }
    const ButtonGesture* end() const { return items.data() + count; }
    bool empty() const { return count == 0; }
  };
  static constexpr int64_t kNoDeadline = std::numeric_limits<int64_t>::max();

  // Uses debounce_ms, long_ms and double_ms (CheckButton's ranges; a negative value counts as 0).
  explicit ButtonGestures(const ButtonConfig& config);

  // An edge from GpioButton::WaitEvent. Deadlines that passed before it are decided first (a
  // release at exactly press + long_ms is a long press; a press at exactly release + double_ms
  // starts a new gesture). An edge older than the last one fed is ignored and counted as bounce.
  [[nodiscard]] Out Feed(const ButtonEdge& edge);
  // Decides what is due at now_us (the caller's CLOCK_MONOTONIC): a long press held long enough,
  // a short press whose double window closed, the end of a debounce window.
  [[nodiscard]] Out Poll(int64_t now_us);
  // When Poll next has something to decide, for the caller's poll() timeout; kNoDeadline when
  // nothing is pending (the button is up and no gesture is open).
  int64_t NextDeadlineUs() const;

  bool pressed() const { return pressed_; }  // debounced
  int64_t bounces() const { return bounces_; }

 private:
  enum class State { kIdle, kFirstDown, kLongHeld, kWaitSecond, kSecondDown };
  void Advance(int64_t t_us, bool before_edge, Out& out);
  void Accept(bool pressed, int64_t t_us, Out& out);
  static void Push(Out& out, Gesture kind, int64_t t_us);

  int64_t debounce_us_;
  int64_t long_us_;
  int64_t double_us_;
  State state_ = State::kIdle;
  bool pressed_ = false;       // debounced
  bool raw_pressed_ = false;   // the line as the last edge left it
  bool accepted_any_ = false;  // an edge was accepted (the debounce window means something)
  int64_t accepted_us_ = 0;    // the last accepted edge
  int64_t last_edge_us_ = std::numeric_limits<int64_t>::min();
  int64_t down_us_ = 0;  // the press the open gesture is timing
  int64_t up_us_ = 0;    // the first release of a possible double
  int64_t bounces_ = 0;
};

}  // namespace fs::drivers
