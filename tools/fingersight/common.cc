#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string_view>

#include "commands.h"
#include "fs/drivers/gpio_lines.h"
#include "fs/firmware/output_files.h"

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

Status CheckWritable(const std::string& path, const char* flag, bool stdout_ok) {
  if (path.empty()) return {};
  const std::string named = std::string(flag) + " " + path;
  if (path == firmware::kStdoutPath) {
    if (stdout_ok) return {};
    return Status::InvalidArgument(named + ": this output cannot go to stdout (give a file name)");
  }
  namespace fsys = std::filesystem;
  std::error_code ec;
  if (fsys::is_directory(path, ec)) {
    return Status::InvalidArgument(named + " is a folder (give a file name in it)");
  }
  const fsys::path parent = fsys::absolute(path, ec).parent_path();
  if (!fsys::is_directory(parent, ec)) {
    return Status::NotFound(named + ": no folder " + parent.string() +
                            " (create it, or write somewhere else)");
  }
  // access() says yes to root everywhere, /proc included: make a file there and take it away.
  std::string probe = (parent / ".fingersight-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  const bool existing_read_only = fsys::exists(path, ec) && ::access(path.c_str(), W_OK) != 0;
  if (fd >= 0) {
    ::close(fd);
    ::unlink(probe.c_str());
  }
  if (fd < 0 || existing_read_only) {
    return Status::PermissionDenied(named + ": cannot write in " + parent.string() +
                                    " (pick a folder you can write to)");
  }
  return {};
}

Status CheckOutputs(std::initializer_list<Output> outputs) {
  const char* on_stdout = nullptr;
  for (const Output& o : outputs) {
    FS_TRY(CheckWritable(o.path, o.flag, o.stdout_ok));
    if (o.path != firmware::kStdoutPath) continue;
    if (on_stdout != nullptr) {
      return Status::InvalidArgument(std::string(on_stdout) + " - and " + o.flag +
                                     " - both write to stdout (give one of them a file name)");
    }
    on_stdout = o.flag;
  }
  return {};
}

bool AnyStdout(std::initializer_list<const std::string*> paths) {
  for (const std::string* p : paths) {
    if (*p == firmware::kStdoutPath) return true;
  }
  return false;
}

Status CheckEdgesFlag(const std::string& edges, const firmware::Config& config) {
  if (edges.empty() || config.tactors.backend == firmware::TactorBackend::kRecording) return {};
  return Status::FailedPrecondition(
      "--edges needs tactors.backend = recording (GPIO edges are not logged; add --set "
      "tactors.backend=recording)");
}

Status AddFitSettings(const std::string& fit, ConfigFlags& flags) {
  if (fit.empty()) return {};
  const size_t x = fit.find('x');
  const std::string w = fit.substr(0, x);
  const std::string h = x == std::string::npos ? "" : fit.substr(x + 1);
  const auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 5 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(w) || !digits(h)) {
    return Status::InvalidArgument("--fit " + fit + ": expected WIDTHxHEIGHT (e.g. --fit 640x480)");
  }
  flags.sets.insert(flags.sets.begin(), {"camera.fit_width=" + w, "camera.fit_height=" + h});
  return {};
}

Status NameFitFlag(Status status) {
  constexpr std::string_view kKeys =
      "(scale it down on input: camera.fit_width and camera.fit_height)";
  const std::string& m = status.message();
  const size_t at = m.find(kKeys);
  if (status.code() != StatusCode::kOutOfRange || at == std::string::npos) return status;
  return Status(status.code(), m.substr(0, at) + "(add --fit 640x480 to scale it down on input)" +
                                   m.substr(at + kKeys.size()));
}

Status NameRecordingBackend(Status status, const firmware::Config& config) {
  if (status.ok() || config.tactors.backend != firmware::TactorBackend::kGpiod ||
      !drivers::GpioChipPaths().empty()) {
    return status;
  }
  std::string m = status.message();
  const std::string hint =
      "this machine has no GPIO chip: add --set tactors.backend=recording to run without tactors";
  if (!m.empty() && m.back() == ')') {
    m.insert(m.size() - 1, "; " + hint);
  } else {
    m += " (" + hint + ")";
  }
  return Status(status.code(), m);
}

Result<firmware::Config> LoadConfig(const ConfigFlags& flags) {
  return firmware::LoadConfig(
      {.file = flags.file, .settings = flags.sets, .settings_origin = "--set"});
}

}  // namespace fs::fingersight
