// The four tactors on GPIO lines through libgpiod: 1.6 (Debian 12, Raspberry Pi OS bookworm; the
// kernel's v1 GPIO character-device uAPI) or 2.x (Debian 13, trixie; the v2 uAPI).
//
// Every libgpiod call, and everything that depends on the library's version, lives in one .cc per
// major version, src/gpiod_tactors.cc (1.x) and src/gpiod_v2_tactors.cc (2.x); the build compiles
// the one that matches the installed libgpiod (drivers/CMakeLists.txt), and this header, which
// does not include <gpiod.h>, is the same for both, as are their behaviour and errors.
//
// Open() requests the lines once, as outputs, consumer "fingersight", starting inactive. A line
// configured active-low is requested with the kernel's active-low flag, so Set(line, true) means
// "motor on" whatever the polarity. How many requests that takes is the one difference: the v1
// uAPI takes request flags per request, not per line, so 1.x sends the lines in one bulk request
// per polarity (ONE request on a board whose four driver stages are alike, two when polarities
// are mixed); the v2 uAPI takes flags per line, so 2.x always holds all four in one request.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "fs/base/status.h"
#include "fs/drivers/gpio_lines.h"
#include "fs/drivers/tactors.h"

namespace fs::drivers {

class GpiodTactors final : public TactorOutput {
 public:
  // Start-up thread. Checks the config (CheckGpioLines), opens the chip by name, path, label or
  // number, or for "auto" the Raspberry Pi header chip by its label (kPiHeaderChipLabels), and
  // requests the four lines. On error the one-line message names the chip or line and the fix,
  // and the code says which: chip not found (kNotFound; for "auto", no chip with one of those
  // labels, and the message names them), permission denied (kPermissionDenied), not a gpio chip
  // (kUnimplemented), an offset beyond the chip's line count (kOutOfRange), a line busy and who
  // holds it (kUnavailable), or a config error (kInvalidArgument, from CheckGpioLines). Nothing
  // stays open or requested on error.
  static Result<std::unique_ptr<GpiodTactors>> Open(const GpioLinesConfig& config);

  // From a fresh process (`fingersight safe-off`, systemd's ExecStopPost): requests the lines as
  // outputs at their inactive level and releases them, so the motors end off even after kill -9
  // (the kernel frees a dead process's lines but leaves them at whatever level it last wrote).
  // The lines must be free; errors as for Open().
  static Status SafeOff(const GpioLinesConfig& config);

  // Drives every line off, then releases the lines and closes the chip.
  ~GpiodTactors() override;

  GpiodTactors(const GpiodTactors&) = delete;
  GpiodTactors& operator=(const GpiodTactors&) = delete;

  // Tactor thread. One ioctl; never allocates or logs. Returns false when `line` is out of range
  // or the kernel refused the write; the line then counts as off, so the next write to the same
  // request drives it off rather than replaying the failed "on".
  bool Set(int line, bool on, int64_t t_us) override;
  // Tactor thread, or after it has stopped. Writes every request off, carrying on past a failed
  // write; safe to call any number of times.
  bool AllOff(int64_t t_us) override;

  // The kernel's name for the chip, e.g. "gpiochip0", for logs.
  const std::string& chip_name() const;

 private:
  struct Impl;
  explicit GpiodTactors(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fs::drivers
