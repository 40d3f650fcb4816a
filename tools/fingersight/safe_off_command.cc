// fingersight safe-off: every configured tactor line off, from a fresh process (systemd's
// ExecStopPost, or by hand after a crash).
#include <memory>

#include "commands.h"
#include "fs/firmware/run.h"

namespace fs::fingersight {

Command AddSafeOff(CLI::App& app) {
  auto flags = std::make_shared<ConfigFlags>();
  auto hold_s = std::make_shared<double>(0);
  CLI::App* cmd = app.add_subcommand(
      "safe-off", "drive every configured tactor line off (systemd ExecStopPost, after a crash)");
  AddConfigFlags(*cmd, *flags, "board profile, e.g. board/rpi4.toml",
                 "override one key, e.g. --set tactors.chip=gpiochip0");
  cmd->add_option("--hold-lines", *hold_s,
                  "keep the lines requested (off) this many seconds before releasing them "
                  "(tests read them while held)")
      ->check(CLI::Range(0.0, 600.0));
  return {cmd, [flags, hold_s] {
            Result<firmware::Config> config = LoadConfig(*flags);
            if (!config.ok()) return Fail(config.status());
            if (Status s = firmware::SafeOff(*config, *hold_s); !s.ok()) return Fail(s);
            return 0;
          }};
}

}  // namespace fs::fingersight
