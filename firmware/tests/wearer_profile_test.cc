// The wearer profile reaches the card before it replaces the old one: the new file is flushed
// (fsync) before the rename, and its folder after it, so a power cut on an SD card leaves the
// old profile or the new, never an empty file. fsync and rename are wrapped at link time
// (-Wl,--wrap, CMakeLists.txt) and record what they were called on, in order.
#include "fs/firmware/wearer_profile.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fs/firmware/summary.h"

namespace {

std::vector<std::string>& Calls() {
  static std::vector<std::string> calls;
  return calls;
}

std::string PathOf(int fd) {
  char target[4096];
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t n = ::readlink(link.c_str(), target, sizeof target - 1);
  return n > 0 ? std::string(target, static_cast<size_t>(n)) : "fd " + std::to_string(fd);
}

}  // namespace

extern "C" {
int __real_fsync(int fd);
int __real_rename(const char* from, const char* to);
int __wrap_fsync(int fd) {
  Calls().push_back("fsync " + PathOf(fd));
  return __real_fsync(fd);
}
int __wrap_rename(const char* from, const char* to) {
  Calls().push_back(std::string("rename ") + from + " -> " + to);
  return __real_rename(from, to);
}
}

namespace fs::firmware {
namespace {

namespace fsys = std::filesystem;

TEST(WearerProfile, TheNewFileAndThenItsFolderAreFlushedAroundTheRename) {
  const fsys::path dir =
      fsys::canonical(fsys::temp_directory_path()) / ("fs_profile_" + std::to_string(::getpid()));
  fsys::create_directories(dir);
  const std::string path = (dir / "wearer.toml").string();
  const std::pair<std::string_view, int64_t> values[] = {{"aim_dx", 5}};
  Calls().clear();
  ASSERT_TRUE(UpdateWearerProfile(path, "guidance", values, "# test:", "# test: aim\n").ok());
  const std::vector<std::string> want = {
      "fsync " + path + ".tmp", "rename " + path + ".tmp -> " + path, "fsync " + dir.string()};
  EXPECT_EQ(Calls(), want);

  // What wrote it is on the writer's line.
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(std::string("# test: aim (fingersight ") + Version() + ")\n"),
            std::string::npos)
      << text.str();
  EXPECT_NE(text.str().find("aim_dx = 5"), std::string::npos) << text.str();
  fsys::remove_all(dir);
}

}  // namespace
}  // namespace fs::firmware
