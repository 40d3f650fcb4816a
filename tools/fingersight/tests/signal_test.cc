// SIGTERM and SIGINT during `fingersight run` (a video file in place of the camera, the
// recording backend in place of GPIO) and during `fingersight bench --realtime`: the process
// exits cleanly, every line ends off, and the edge log is complete (every on has its off, in
// time order). Pulses are made long (250 ms every 300 ms) so a line is almost always on when
// the signal lands.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fs/firmware/clock.h"

extern char** environ;

namespace {

namespace fsys = std::filesystem;

// The longest guidance pulse whose state patterns (250 ms, the cap) still feel longer.
constexpr const char* kLongPulses[] = {"--set", "guidance.pulse_ms=160", "--set",
                                       "guidance.repeat_ms=300"};

struct Edge {
  long long t_us;
  std::string tactor;
  int state;
  std::string pattern;  // the pattern that drove it
};

std::vector<Edge> ReadEdges(const fsys::path& path, std::string& header) {
  std::ifstream in(path);
  std::getline(in, header);
  std::vector<Edge> edges;
  for (std::string line; std::getline(in, line);) {
    std::istringstream row(line);
    Edge e{};
    std::string t, state;
    std::getline(row, t, ',');
    std::getline(row, e.tactor, ',');
    std::getline(row, state, ',');
    std::getline(row, e.pattern, ',');
    e.t_us = std::stoll(t);
    e.state = std::stoi(state);
    edges.push_back(e);
  }
  return edges;
}

// Starts fingersight with `args`, waits for the line on stderr that says the real-time part has
// begun (decoding the clip first can take seconds on a loaded machine), sends `sig` `after_us`
// later, and returns the exit status.
int RunAndSignal(std::vector<std::string> args, int sig, const std::string& started,
                 int64_t after_us) {
  args.insert(args.begin(), FS_FINGERSIGHT);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int err[2];
  if (pipe(err) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, err[0]);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, FS_FINGERSIGHT, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(err[1]);
  if (spawned != 0) return -1;
  std::string text;
  char buf[256];
  while (text.find(started) == std::string::npos) {
    const ssize_t n = read(err[0], buf, sizeof buf);
    if (n <= 0) break;  // exited before starting: the status says why
    text.append(buf, static_cast<size_t>(n));
  }
  fs::firmware::SleepUntilUs(fs::firmware::MonotonicUs() + after_us);
  kill(pid, sig);
  while (read(err[0], buf, sizeof buf) > 0) {
  }
  close(err[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// Every on followed by its off on the same line, rows in time order, never two lines on, and
// every line off at the end.
void ExpectCompleteAndAllOff(const std::vector<Edge>& edges) {
  ASSERT_GE(edges.size(), 2u) << "the clip should have given at least one pulse";
  std::array<std::string, 4> names = {"up", "right", "down", "left"};
  std::array<int, 4> level{};
  int on = 0;
  for (size_t i = 0; i < edges.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(edges[i].t_us, edges[i - 1].t_us) << "row " << i;
    }
    const auto it = std::find(names.begin(), names.end(), edges[i].tactor);
    ASSERT_NE(it, names.end()) << edges[i].tactor;
    int& l = level[static_cast<size_t>(it - names.begin())];
    EXPECT_NE(l, edges[i].state) << "row " << i << " repeats the line's level";
    on += edges[i].state == 1 ? 1 : -1;
    l = edges[i].state;
    EXPECT_LE(on, 1) << "two lines on at row " << i;
  }
  EXPECT_EQ(on, 0) << "a line was left on";
  EXPECT_EQ(edges.back().state, 0);
}

class SignalTest : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    dir_ = fsys::temp_directory_path() / ("fs_signal_test_" + std::to_string(getpid()));
    fsys::create_directories(dir_);
  }
  void TearDown() override { fsys::remove_all(dir_); }
  fsys::path dir_;
};

TEST_P(SignalTest, RunEndsWithEveryLineOffAndACompleteEdgeLog) {
  const fsys::path edges = dir_ / "edges.csv";
  const fsys::path summary = dir_ / "summary.json";
  std::vector<std::string> args = {
      "run",     "--video",      FS_SAMPLE_CLIP, "--set",         "tactors.backend=recording",
      "--edges", edges.string(), "--summary",    summary.string()};
  args.insert(args.end(), std::begin(kLongPulses), std::end(kLongPulses));
  const int status = RunAndSignal(args, GetParam(), "guiding with", 1'500'000);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);

  std::string header;
  const std::vector<Edge> log = ReadEdges(edges, header);
  EXPECT_EQ(header, "t_us,tactor,state,pattern");
  ExpectCompleteAndAllOff(log);

  const nlohmann::json j = nlohmann::json::parse(std::ifstream(summary));
  EXPECT_EQ(j["stop_signal"], GetParam());
  EXPECT_EQ(j["tactors"]["lines_on_at_exit"], 0);
  // 0 when the loop saw the flag and stopped the tactor thread before its own poll did.
  EXPECT_LE(j["counters"]["stop_requests"].get<int>(), 1);
  EXPECT_LT(j["counters"]["frames"].get<int>(), 150) << "the run should have stopped early";
}

TEST_P(SignalTest, RealtimeBenchEndsWithEveryLineOffAndACompleteEdgeLog) {
  const fsys::path edges = dir_ / "edges.csv";
  std::vector<std::string> args = {"bench",      "--video", FS_SAMPLE_CLIP,
                                   "--realtime", "--edges", edges.string()};
  args.insert(args.end(), std::begin(kLongPulses), std::end(kLongPulses));
  const int status = RunAndSignal(args, GetParam(), "in real time", 1'500'000);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::string header;
  const std::vector<Edge> log = ReadEdges(edges, header);
  EXPECT_EQ(header, "t_us,tactor,state,pattern");
  ExpectCompleteAndAllOff(log);
}

// A board that boots with no camera: `run` does not exit (the service would hit its start limit
// and the wearer would feel nothing); it waits, the wearer feels camera_lost and nothing else,
// and a stop signal still ends it cleanly with every line off.
TEST_P(SignalTest, RunWithoutACameraWaitsAndSaysCameraLost) {
  const fsys::path edges = dir_ / "edges.csv";
  const std::vector<std::string> args = {
      "run",   "--set", "camera.source=v4l2", "--set", "camera.device=/dev/fs-signal-test-none",
      "--set", "tactors.backend=recording",    "--set", "state.lost_repeat_ms=1000",
      "--edges", edges.string()};
  const int status = RunAndSignal(args, GetParam(), "waiting for the camera", 2'300'000);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::string header;
  const std::vector<Edge> log = ReadEdges(edges, header);
  EXPECT_EQ(header, "t_us,tactor,state,pattern");
  ExpectCompleteAndAllOff(log);
  int on = 0;
  for (const Edge& e : log) {
    EXPECT_EQ(e.pattern, "camera_lost") << "at " << e.t_us << " us";
    EXPECT_EQ(e.tactor, "down") << "at " << e.t_us << " us";
    on += e.state;
  }
  EXPECT_GE(on, 3) << "camera_lost is three pulses, played at once";
}

INSTANTIATE_TEST_SUITE_P(TermAndInt, SignalTest, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& p) { return p.param == SIGTERM ? "Term" : "Int"; });

}  // namespace
