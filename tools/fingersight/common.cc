#include <unistd.h>

#include <cstdio>
#include <filesystem>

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

Status CheckWritable(const std::string& path, const char* flag) {
  if (path.empty()) return {};
  namespace fsys = std::filesystem;
  std::error_code ec;
  if (fsys::is_directory(path, ec)) {
    return Status::InvalidArgument(std::string(flag) + " " + path +
                                   " is a folder (give a file name in it)");
  }
  const fsys::path parent = fsys::absolute(path, ec).parent_path();
  if (!fsys::is_directory(parent, ec)) {
    return Status::NotFound(std::string(flag) + " " + path + ": no folder " + parent.string() +
                            " (create it, or write somewhere else)");
  }
  if (::access(parent.c_str(), W_OK) != 0) {
    return Status::PermissionDenied(std::string(flag) + " " + path + ": cannot write in " +
                                    parent.string() + " (pick a folder you can write to)");
  }
  return {};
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
