// The wearer profile: a small TOML file of the wearer's own keys (the pulse length from
// `fingersight study`, the aim offset and the target's colour from `fingersight calibrate`), loaded
// as a config file after the board profile. Each tool updates its own keys and leaves the others
// alone, so the study and the calibration can be run in either order.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "fs/base/status.h"
#include "fs/vision/target.h"

namespace fs::firmware {

// Sets `values` in the profile's `table` ([guidance], [target]), creating the file if needed and
// keeping every other key and the file's leading comments. The writer's comment lines are those
// starting with `marker` (e.g. "# fingersight study:"): the old ones are dropped and
// `comment_lines` (each already starting with the marker) appended, the first one ending with the
// version that wrote it. Written to a temporary file, flushed to the disk, renamed over the old
// one and the folder flushed, so neither a failure nor a power cut leaves a half-written
// profile. Errors name the file and the fix.
Status UpdateWearerProfile(const std::string& path, std::string_view table,
                           std::span<const std::pair<std::string_view, int64_t>> values,
                           std::string_view marker, const std::string& comment_lines);
// The same with boolean keys too (guidance.mirror, from the setup page), written as TOML
// booleans after `values`.
Status UpdateWearerProfile(const std::string& path, std::string_view table,
                           std::span<const std::pair<std::string_view, int64_t>> values,
                           std::span<const std::pair<std::string_view, bool>> flags,
                           std::string_view marker, const std::string& comment_lines);

// The target's learnt colour into the profile's [target] (y_min .. v_max), with one comment
// line saying where it was learnt (`learnt`, e.g. "on 30 frames of camera 0"). The one writer of
// both `calibrate --colour` and the setup page, so either replaces the other's colour and line.
Status WriteTargetColour(const std::string& path, const vision::ColourRange& colour,
                         std::string_view learnt);

}  // namespace fs::firmware
