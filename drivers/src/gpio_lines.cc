#include "fs/drivers/gpio_lines.h"

#include <dirent.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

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

bool IsPiHeaderChipLabel(std::string_view label) {
  for (std::string_view known : kPiHeaderChipLabels) {
    if (label == known) return true;
  }
  return false;
}

Status NoPiHeaderChip() {
  std::string labels;
  for (std::string_view label : kPiHeaderChipLabels) {
    if (!labels.empty()) labels += ", ";
    labels += label;
  }
  return Status::NotFound("tactors.chip = \"auto\": no Raspberry Pi header chip found (looked "
                          "for the labels " + labels + "; run `gpiodetect` and set tactors.chip "
                          "to the chip the tactors are wired to)");
}

namespace {

int IsGpioChipEntry(const dirent* entry) {
  return std::strncmp(entry->d_name, "gpiochip", 8) == 0 ? 1 : 0;
}

}  // namespace

std::vector<std::string> GpioChipPaths() {
  dirent** entries = nullptr;
  // versionsort: gpiochip2 before gpiochip10.
  const int count = scandir("/dev", &entries, IsGpioChipEntry, versionsort);
  std::vector<std::string> paths;
  for (int i = 0; i < count; ++i) {
    paths.push_back(std::string("/dev/") + entries[i]->d_name);
    std::free(entries[i]);
  }
  if (count >= 0) std::free(entries);
  return paths;
}

}  // namespace fs::drivers
