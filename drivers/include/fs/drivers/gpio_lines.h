// Which GPIO lines drive the four tactors, as plain data: what the board file and the config hand
// to the libgpiod backend (gpiod_tactors.h). Nothing here needs libgpiod or the hardware, so the
// config can be checked anywhere.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "fs/base/ring.h"
#include "fs/base/status.h"

namespace fs::drivers {

struct GpioLinesConfig {
  // The chip by name ("gpiochip0"), path ("/dev/gpiochip0"), label ("pinctrl-bcm2711") or number
  // ("0"), as `gpiodetect` shows it; or "auto" (kAutoChip): the Raspberry Pi's header chip.
  std::string chip = "gpiochip0";
  // Line offsets on that chip in ring order, LineOf(Tactor::kUp) .. kLeft (fs/base/ring.h). On a
  // Raspberry Pi's main chip the offset is the BCM GPIO number (GPIO17 is 17).
  std::array<int, kTactorCount> offsets{};
  // true where the motor is on when the pin is low (e.g. a P-channel or PNP driver stage).
  std::array<bool, kTactorCount> active_low{};
};

// The checks that need no hardware: a chip is named, every offset is >= 0 and each tactor has a
// line of its own. Returns kInvalidArgument with a one-line message naming the config key, e.g.
// "tactors.pins: offset 17 is used for both up and down (each tactor needs its own line)". Any
// thread.
Status CheckGpioLines(const GpioLinesConfig& config);

// tactors.chip = "auto": the chip behind the Raspberry Pi's 40-pin header, found by its label,
// because its number differs between boards and kernels (a Pi 5 on older kernels has it at
// gpiochip4). The backends resolve it; this is the part that needs no libgpiod.
inline constexpr std::string_view kAutoChip = "auto";
// Pi 4, Pi 5 (RP1), Zero 2 W (and the older BCM2835-family boards).
inline constexpr std::array<std::string_view, 3> kPiHeaderChipLabels = {
    "pinctrl-bcm2711", "pinctrl-rp1", "pinctrl-bcm2835"};

bool IsPiHeaderChipLabel(std::string_view label);

// The error when no chip carries one of kPiHeaderChipLabels: kNotFound, one line naming the
// labels looked for and the fix. Any thread.
Status NoPiHeaderChip();

// The GPIO chip nodes, "/dev/gpiochip0", "/dev/gpiochip1", ..., in number order (empty when
// there are none or /dev cannot be read). Start-up thread; allocates.
std::vector<std::string> GpioChipPaths();

}  // namespace fs::drivers
