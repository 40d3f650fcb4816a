#include "fs/drivers/gpio_lines.h"

#include <cstddef>
#include <string>

namespace fs::drivers {

Status CheckGpioLines(const GpioLinesConfig& config) {
  if (config.chip.empty()) {
    return Status::InvalidArgument(
        "tactors.chip is empty (name the chip, e.g. gpiochip0; `gpiodetect` lists the chips)");
  }
  for (int i = 0; i < kTactorCount; ++i) {
    const int offset = config.offsets[static_cast<size_t>(i)];
    if (offset < 0) {
      return Status::InvalidArgument(
          "tactors.pins: offset " + std::to_string(offset) + " for " + TactorName(i) +
          " is negative (use the line number on the chip, e.g. 17 for GPIO17)");
    }
  }
  for (int i = 0; i < kTactorCount; ++i) {
    for (int j = i + 1; j < kTactorCount; ++j) {
      const int offset = config.offsets[static_cast<size_t>(i)];
      if (offset == config.offsets[static_cast<size_t>(j)]) {
        return Status::InvalidArgument("tactors.pins: offset " + std::to_string(offset) +
                                       " is used for both " + TactorName(i) + " and " +
                                       TactorName(j) + " (each tactor needs its own line)");
      }
    }
  }
  return {};
}

}  // namespace fs::drivers
