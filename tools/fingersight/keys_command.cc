// fingersight keys: every config key, from the one key table.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"

namespace fs::fingersight {

Command AddKeys(CLI::App& app) {
  CLI::App* cmd =
      app.add_subcommand("keys", "list every config key with its type and default value");
  return {cmd, [] {
            // Columns as wide as their longest entry, so no type runs into the text.
            const firmware::Config defaults;
            const auto values = firmware::KeyValues(defaults);
            const std::vector<firmware::KeyInfo>& keys = firmware::Keys();
            size_t key_w = 3, type_w = 4, value_w = 7;
            for (size_t i = 0; i < keys.size(); ++i) {
              key_w = std::max(key_w, keys[i].key.size());
              type_w = std::max(type_w, keys[i].type.size());
              value_w = std::max(value_w, values[i].second.size() + 2);
            }
            value_w = std::min<size_t>(value_w, 24);  // a long default wraps past its column
            std::printf("%-*s  %-*s  %-*s  %s\n", static_cast<int>(key_w), "key",
                        static_cast<int>(type_w), "type", static_cast<int>(value_w), "default",
                        "meaning");
            for (size_t i = 0; i < keys.size(); ++i) {
              const std::string quoted = "\"" + values[i].second + "\"";
              const bool text = keys[i].type == "string";
              std::printf("%-*s  %-*s  %-*s  %s\n", static_cast<int>(key_w),
                          std::string(keys[i].key).c_str(), static_cast<int>(type_w),
                          std::string(keys[i].type).c_str(), static_cast<int>(value_w),
                          (text ? quoted : values[i].second).c_str(),
                          std::string(keys[i].help).c_str());
            }
            return 0;
          }};
}

}  // namespace fs::fingersight
