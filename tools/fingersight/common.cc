#include <cstdio>

#include "commands.h"

namespace fs::fingersight {

int Fail(const std::string& message) {
  std::fprintf(stderr, "fingersight: %s\n", message.c_str());
  return 1;
}

int Fail(const Status& status) { return Fail(status.message()); }

void AddConfigFlags(CLI::App& command, ConfigFlags& flags, const char* config_help,
                    const char* set_help) {
  command.add_option("--config", flags.file, config_help);
  command.add_option("--set", flags.sets, set_help);
}

Status CheckEdgesFlag(const std::string& edges, const firmware::Config& config) {
  if (edges.empty() || config.tactors.backend == firmware::TactorBackend::kRecording) return {};
  return Status::FailedPrecondition(
      "--edges needs tactors.backend = recording (GPIO edges are not logged)");
}

Result<firmware::Config> LoadConfig(const ConfigFlags& flags) {
  return firmware::LoadConfig(
      {.file = flags.file, .settings = flags.sets, .settings_origin = "--set"});
}

}  // namespace fs::fingersight
