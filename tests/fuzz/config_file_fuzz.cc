// libFuzzer target: a config file's text through toml++, the key bindings and Validate()
// (LoadConfigText, which LoadConfigFile calls after reading the file).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fs/firmware/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fs::firmware::Config config;
  const fs::Status error = fs::firmware::LoadConfigText(config, text, "fuzz.toml");
  // A file that loads leaves a config the runtime accepts.
  if (error.ok() && !fs::firmware::Validate(config).ok()) std::abort();
  if (!error.ok() && error.message().empty()) std::abort();  // a refusal always says why
  return 0;
}
