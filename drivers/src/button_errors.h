// The button's error wording, shared by the two libgpiod backends (gpiod_button.cc for 1.6,
// gpiod_v2_button.cc for 2.x; only one is compiled), so the wearer's deployer reads the same
// line whichever libgpiod the board has.
#pragma once

#include <cerrno>
#include <string>
#include <system_error>

namespace fs::drivers {

inline std::string ButtonLineName(int offset, const std::string& chip_name) {
  return "gpio line " + std::to_string(offset) + " (button) on " + chip_name;
}

// After the kernel refused the line request with `err`. For EBUSY, `used` and `consumer` are the
// line's state as the chip reports it (consumer null or empty: the kernel holds it).
inline std::string ButtonRequestError(int offset, const std::string& chip_name, int err, bool used,
                                      const char* consumer) {
  const std::string name = ButtonLineName(offset, chip_name);
  if (err == EBUSY) {
    if (used) {
      if (consumer == nullptr || consumer[0] == '\0') {
        return name +
               " is busy: in use by the kernel, e.g. muxed to I2C, SPI or UART (disable that "
               "function or pick another pin for button.line)";
      }
      return name + " is busy: held by '" + consumer +
             "' (stop that program or pick another pin for button.line)";
    }
    return name +
           " is busy (another program holds it; stop it or pick another pin for "
           "button.line)";
  }
  return "cannot request " + name +
         " as an input with edge events: " + std::generic_category().message(err) +
         " (check button.line and button.bias)";
}

}  // namespace fs::drivers
