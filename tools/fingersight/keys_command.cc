// fingersight keys: every config key, from the one key table.
#include <cstdio>
#include <string>

#include "commands.h"

namespace fs::fingersight {

Command AddKeys(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("keys", "list every config key with its type");
  return {cmd, [] {
            for (const firmware::KeyInfo& k : firmware::Keys()) {
              std::printf("%-26s %-11s %s\n", std::string(k.key).c_str(),
                          std::string(k.type).c_str(), std::string(k.help).c_str());
            }
            return 0;
          }};
}

}  // namespace fs::fingersight
