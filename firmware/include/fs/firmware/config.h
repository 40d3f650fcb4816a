// The runtime's configuration: one model, filled from a TOML file and from `--set key=value`
// with the same dotted keys. Parsing happens at start-up only; the loop reads plain structs.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fs/firmware/policy.h"
#include "fs/vision/analyzer.h"

namespace fs::firmware {

struct Config {
  vision::AnalyzerParams vision;
  GuidanceParams guidance;
  ContactParams contact;
  int max_on_ms = 250;  // no tactor line stays on longer, whatever a pattern says
};

// Every key the runtime knows, with its type and range, for --help and error messages.
struct KeyInfo {
  std::string_view key;
  std::string_view type;  // "int", "number", "right|left"
  std::string_view help;
};
const std::vector<KeyInfo>& Keys();

// Sets one key from text ("13", "0.3", "left"). Returns "" or a one-line error naming the key
// and the fix, e.g. "tool.k: 12 is out of range (odd, 1..63)".
std::string ApplySetting(Config& config, std::string_view key, std::string_view value);

// "key=value" as given to --set.
std::string ApplyAssignment(Config& config, std::string_view assignment);

// Reads a TOML file ([tool] h = 13 ...). Unknown keys, wrong types and out-of-range values are
// errors of the form "FILE:LINE: ...". Returns "" on success.
std::string LoadConfigFile(Config& config, const std::string& path);

// Cross-field checks after everything is applied. Returns "" or a one-line error.
std::string Validate(const Config& config);

}  // namespace fs::firmware
