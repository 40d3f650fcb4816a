// libFuzzer target: `--set key=value` assignments, one per input line, applied in order to one
// config (ApplyAssignment, ApplySetting and every key's parser), then Validate().
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fs/firmware/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  fs::firmware::Config config;
  while (!rest.empty()) {
    const size_t end = rest.find('\n');
    const std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    const fs::Status error = fs::firmware::ApplyAssignment(config, line);
    // A refused assignment says why; an accepted one named a known key.
    if (!error.ok()) {
      if (error.message().empty()) std::abort();  // a refusal always says why
      continue;
    }
    const std::string_view key = line.substr(0, line.find('='));
    bool known = false;
    for (const fs::firmware::KeyInfo& k : fs::firmware::Keys()) known = known || k.key == key;
    if (!known) std::abort();
  }
  (void)fs::firmware::Validate(config);
  return 0;
}
