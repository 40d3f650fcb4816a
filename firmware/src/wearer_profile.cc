#include "fs/firmware/wearer_profile.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "fs/firmware/summary.h"

#define TOML_EXCEPTIONS 0   // errors as values, like the rest of the runtime (see config.cc)
#define TOML_HEADER_ONLY 1  // the shared library is built with exceptions (other ABI)
#include <toml++/toml.h>

namespace fs::firmware {
namespace {

// The comment lines (and blank lines) at the top of a file, without trailing blank lines and
// without the lines of `marker`'s writer.
std::string LeadingComments(const std::string& text, std::string_view marker) {
  std::string kept;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos && line[first] != '#') break;
    if (first != std::string::npos && line.compare(first, marker.size(), marker) == 0) continue;
    kept += line + "\n";
  }
  while (kept.size() >= 2 && kept[kept.size() - 2] == '\n') kept.pop_back();
  if (kept == "\n") kept.clear();
  return kept;
}

// Written beside the old file, flushed to the card (fsync), renamed over it, and the folder
// flushed too: a power cut on an SD card then leaves the old profile or the new one, never an
// empty or half-written file (rename alone orders nothing on ext4 without fsync).
Status WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string temp = path + ".tmp";
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return Status::FromErrno(
        errno, "cannot write " + temp + " (check that the directory exists and is writable)");
  }
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const bool synced = done == text.size() && ::fsync(fd) == 0;
  if (::close(fd) != 0 || !synced) {
    ::unlink(temp.c_str());
    return Status::DataLoss("cannot write " + temp + " (is the disk full?)");
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return Status::FromErrno(
        err, "cannot replace " + path + ": " + std::strerror(err) + " (check that it is writable)");
  }
  // The rename itself lives in the folder's entry: flushed, or it may be lost with the power.
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0 || ::fsync(dir) != 0) {
    const int err = errno;
    if (dir >= 0) ::close(dir);
    return Status::FromErrno(err, "wrote " + path + " but cannot flush its folder " +
                                      folder.string() + ": " + std::strerror(err) +
                                      " (check the card; the profile may not survive a power cut)");
  }
  ::close(dir);
  return {};
}

}  // namespace

Status UpdateWearerProfile(const std::string& path, std::string_view table,
                           std::span<const std::pair<std::string_view, int64_t>> values,
                           std::string_view marker, const std::string& comment_lines) {
  return UpdateWearerProfile(path, table, values, {}, marker, comment_lines);
}

Status UpdateWearerProfile(const std::string& path, std::string_view table,
                           std::span<const std::pair<std::string_view, int64_t>> values,
                           std::span<const std::pair<std::string_view, bool>> flags,
                           std::string_view marker, const std::string& comment_lines) {
  toml::table root;
  std::string comments;
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
      return Status::PermissionDenied("cannot read wearer profile " + path +
                                      " (check its permissions)");
    std::ostringstream text;
    text << f.rdbuf();
    toml::parse_result parsed = toml::parse(text.str(), path);
    if (!parsed) {
      const toml::parse_error& err = parsed.error();
      return Status::InvalidArgument("cannot update wearer profile " + path + ":" +
                                     std::to_string(err.source().begin.line) + ": " +
                                     std::string(err.description()) +
                                     " (fix the TOML, or delete the file to start a new profile)");
    }
    root = std::move(parsed).table();
    comments = LeadingComments(text.str(), marker);
  } else {
    comments = "# FingerSight wearer profile (load it with wearer.profile = this file).\n";
  }
  if (toml::node* g = root.get(table); g != nullptr && !g->is_table()) {
    return Status::InvalidArgument("cannot update wearer profile " + path + ": `" +
                                   std::string(table) + "` is not a table (make it a [" +
                                   std::string(table) + "] section)");
  }
  if (root.get(table) == nullptr) root.insert(table, toml::table{});
  toml::table& section = *root.get_as<toml::table>(table);
  for (const auto& [key, value] : values) section.insert_or_assign(key, value);
  for (const auto& [key, value] : flags) section.insert_or_assign(key, value);

  // The writer's first line says which version wrote it (the keys' meaning can change).
  std::string ours = comment_lines;
  if (!ours.empty()) {
    const size_t eol = ours.find('\n');
    ours.insert(eol == std::string::npos ? ours.size() : eol,
                std::string(" (fingersight ") + Version() + ")");
    if (eol == std::string::npos) ours += "\n";
  }
  std::ostringstream body;
  body << root;
  return WriteFileAtomically(path, comments + ours + body.str() + "\n");
}

Status WriteTargetColour(const std::string& path, const vision::ColourRange& c,
                         std::string_view learnt) {
  constexpr std::string_view kMarker = "# fingersight calibrate --colour:";
  const std::pair<std::string_view, int64_t> values[] = {{"y_min", c.y_min}, {"y_max", c.y_max},
                                                         {"u_min", c.u_min}, {"u_max", c.u_max},
                                                         {"v_min", c.v_min}, {"v_max", c.v_max}};
  const std::string line =
      std::string(kMarker) + " target.y_min .. v_max, learnt " + std::string(learnt) + "\n";
  return UpdateWearerProfile(path, "target", values, kMarker, line);
}

}  // namespace fs::firmware
