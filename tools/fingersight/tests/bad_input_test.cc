// The bad-input table: every input a user can get wrong, given to the real `fingersight` binary.
// Each must give a non-zero exit (not a crash), exactly one line on stderr that starts with
// "fingersight: " and names the thing, and nothing else. The table is printed, so the closing
// note and the README can quote it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

// GCC 12 at -O3 reports the std::string copies of the big table below as a potential null
// dereference inside libstdc++ (a false positive of -Wnull-dereference).
#pragma GCC diagnostic ignored "-Wnull-dereference"

namespace {

namespace fsys = std::filesystem;

struct Outcome {
  int status = 0;
  std::string err;
};

// Runs the binary; `err` gets its stderr, or its stdout when `read_stdout` (the other goes to
// /dev/null).
Outcome RunFingersight(std::vector<std::string> args, bool read_stdout = false) {
  args.insert(args.begin(), FS_FINGERSIGHT);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int err[2];
  EXPECT_EQ(pipe(err), 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, err[1], read_stdout ? STDOUT_FILENO : STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, read_stdout ? STDERR_FILENO : STDOUT_FILENO,
                                   "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addclose(&actions, err[0]);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, FS_FINGERSIGHT, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  close(err[1]);
  Outcome out;
  char buf[512];
  for (ssize_t n; (n = read(err[0], buf, sizeof buf)) > 0;)
    out.err.append(buf, static_cast<size_t>(n));
  close(err[0]);
  waitpid(pid, &out.status, 0);
  return out;
}

class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fsys::temp_directory_path() / ("fs_bad_input_" + std::to_string(getpid()));
    fsys::create_directories(dir_);
    Write("empty.avi", "");
    Write("text.avi", "this is not a video\n");
    // The first 2000 bytes of a real clip: a header and no whole frame.
    std::ifstream sample(FS_SAMPLE_CLIP, std::ios::binary);
    std::string head(2000, '\0');
    sample.read(head.data(), 2000);
    Write("truncated.avi", head);
    {
      cv::VideoWriter w((dir_ / "huge.avi").string(), cv::CAP_OPENCV_MJPEG,
                        cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, {1920, 1080});
      w.write(cv::Mat(1080, 1920, CV_8UC3, cv::Scalar(90, 120, 150)));
    }
    Write("unknown_key.toml", "[tool]\nhh = 13\n");
    Write("wrong_type.toml", "[tool]\nh = \"high\"\n");
    Write("negative_h.toml", "[tool]\nh = -1\n");
    Write("even_k.toml", "[tool]\nk = 12\n");
    Write("huge_k.toml", "[tool]\nk = 65\n");
    Write("zero_n.toml", "[tool]\nn = 0\n");
    Write("duplicate_pins.toml", "[tactors]\npins = [17, 17, 22, 23]\n");
    Write("syntax.toml", "[tool\nh = 1\n");
    Write("non_ascii_key.toml", "[tool]\nh\xD2\x8E = 13\n");  // U+048E: toml++ 3.3's UB
    fsys::create_directories(dir_ / "directory.toml");
    Write("bad_header.csv", "a,b,c\n1,2,3\n");
    Write("huge_frame.csv",
          "frame,tip_x,tip_y,target_x,target_y,target_area,phase,event,motion_px\n"
          "21474836480,1,1,1,1,1,approach,none,0\n");
    Write("own_output.csv",
          "frame,tool,tip_x,tip_y,held,target,target_x,target_y,target_area,contact,motion,cue\n"
          "0,none,-1,-1,0,0,-1,-1,0,0,none,none\n");
    {
      std::string rows = "frame,tip_x,tip_y,target_x,target_y,target_area,phase,event,motion_px\n";
      for (int f = 0; f < 60; ++f) rows += std::to_string(f) + ",300,200,-1,-1,0,none,none,0\n";
      Write("short_truth.csv", rows);
    }
    // A config whose relative wearer.profile is missing beside it.
    fsys::create_directories(dir_ / "prof");
    Write("prof/ring.toml", "[wearer]\nprofile = \"wearer.toml\"\n");
    Write("bad_row.csv",
          "frame,tip_x,tip_y,target_x,target_y,target_area,phase,event,motion_px\n"
          "0,abc,1,1,1,1,approach,none,0\n");
  }
  static void TearDownTestSuite() { fsys::remove_all(dir_); }
  static void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  static std::string P(const std::string& name) { return (dir_ / name).string(); }
  static fsys::path dir_;
};
fsys::path BadInput::dir_;

TEST_F(BadInput, EveryBadInputGivesOneLineAndANonZeroExit) {
  struct Case {
    std::string what;
    std::vector<std::string> args;
    std::string must_contain;  // names the thing
    std::string fix;           // and says what to do about it
  };
  const std::string clip = FS_SAMPLE_CLIP;
  const std::vector<Case> cases = {
      {"missing video", {"bench", "--video", P("nope.avi")}, "no such file",
       "(check the path)"},
      {"empty video", {"bench", "--video", P("empty.avi")}, "empty.avi",
       "(re-record or regenerate it)"},
      {"non-video file", {"bench", "--video", P("text.avi")}, "text.avi",
       "(use .avi/.mp4/.mkv"},
      {"truncated video", {"bench", "--video", P("truncated.avi")}, "truncated.avi",
       "(use .avi/.mp4/.mkv"},
      {"directory as video", {"bench", "--video", dir_.string()}, dir_.string(),
       "(give a video file)"},
      {"huge resolution", {"bench", "--video", P("huge.avi")}, "1920x1080",
       "(add --fit 640x480 to scale it down on input)"},
      {"run: huge resolution",
       {"run", "--video", P("huge.avi"), "--set", "tactors.backend=recording"},
       "1920x1080",
       "(add --fit 640x480 to scale it down on input)"},
      {"--fit not WxH", {"bench", "--video", clip, "--fit", "640"}, "--fit 640: expected WIDTHxHEIGHT",
       "(e.g. --fit 640x480)"},
      {"two outputs on stdout",
       {"bench", "--video", clip, "--csv", "-", "--summary", "-"},
       "--csv - and --summary - both write to stdout",
       "(give one of them a file name)"},
      {"a video on stdout",
       {"bench", "--video", clip, "--annotate", "-"},
       "--annotate -: this output cannot go to stdout",
       "(give a file name)"},
      {"profile missing beside the config",
       {"bench", "--video", clip, "--config", P("prof/ring.toml")},
       "cannot open wearer profile " + P("prof/wearer.toml") + " (wearer.profile in " +
           P("prof/ring.toml") + ", relative to its folder",
       "check the path"},
      {"run: missing video",
       {"run", "--video", P("nope.avi"), "--set", "tactors.backend=recording"},
       "no such file",
       "(check the path)"},
      {"unknown config key",
       {"bench", "--video", clip, "--config", P("unknown_key.toml")},
       "unknown key 'tool.hh'",
       "(known: tool.n, tool.h"},
      {"wrong type",
       {"bench", "--video", clip, "--config", P("wrong_type.toml")},
       "tool.h: expected an integer",
       "(remove the quotes)"},
      {"h < 0",
       {"bench", "--video", clip, "--config", P("negative_h.toml")},
       "tool.h: -1 is out of range",
       "(0..255)"},
      {"even k",
       {"bench", "--video", clip, "--config", P("even_k.toml")},
       "tool.k: 12 is out of range (odd",
       "(odd, 1..63)"},
      {"oversized k",
       {"bench", "--video", clip, "--config", P("huge_k.toml")},
       "tool.k: 65 is out of range",
       "(odd, 1..63)"},
      {"N = 0",
       {"bench", "--video", clip, "--config", P("zero_n.toml")},
       "tool.n: 0 is out of range",
       "(1..128)"},
      {"duplicate pins",
       {"bench", "--video", clip, "--config", P("duplicate_pins.toml")},
       "offset 17 is used for both up and right",
       "(each tactor needs its own line)"},
      {"TOML syntax", {"bench", "--video", clip, "--config", P("syntax.toml")}, "syntax.toml:",
       "(fix the TOML syntax)"},
      {"missing config", {"bench", "--video", clip, "--config", P("nope.toml")}, "nope.toml",
       "(check the path)"},
      {"directory as config",
       {"bench", "--video", clip, "--config", P("directory.toml")},
       "directory.toml",
       "(a directory? give the path of a .toml file)"},
      {"non-ASCII in a key",
       {"bench", "--video", clip, "--config", P("non_ascii_key.toml")},
       "non_ascii_key.toml:2: non-ASCII",
       "remove it)"},
      {"--set without =", {"bench", "--video", clip, "--set", "tool.h"}, "expected key=value",
       "e.g. tool.h=13"},
      {"--set not a number",
       {"bench", "--video", clip, "--set", "tool.h=abc"},
       "'abc' is not an integer",
       "(give a whole number, 0..255)"},
      {"--set unknown key",
       {"bench", "--video", clip, "--set", "tool.x=1"},
       "unknown key 'tool.x'",
       "(known: tool.n, tool.h"},
      {"--set empty key", {"bench", "--video", clip, "--set", "=3"}, "expected key=value",
       "e.g. tool.h=13"},
      {"missing truth", {"bench", "--video", clip, "--truth", P("nope.csv")}, "nope.csv",
       "(check the --truth path)"},
      {"truth: wrong header",
       {"bench", "--video", clip, "--truth", P("bad_header.csv")},
       "bad_header.csv",
       "(use the clip generator's format)"},
      {"truth: bad row", {"bench", "--video", clip, "--truth", P("bad_row.csv")}, "bad_row.csv:2",
       "(fix the row)"},
      {"truth: frame beyond int",
       {"bench", "--video", clip, "--truth", P("huge_frame.csv")},
       "huge_frame.csv:2: frame",
       "(fix the row)"},
      {"unwritable CSV",
       {"bench", "--video", clip, "--csv", "/nonexistent/dir/out.csv"},
       "--csv /nonexistent/dir/out.csv: no folder /nonexistent/dir",
       "(create it, or write somewhere else)"},
      {"output is a folder",
       {"bench", "--video", clip, "--summary", dir_.string()},
       "is a folder",
       "(give a file name in it)"},
      {"run: unwritable summary",
       {"run", "--video", clip, "--set", "tactors.backend=recording", "--summary", "/proc/x/s.json"},
       "--summary /proc/x/s.json: no folder /proc/x",
       "(create it, or write somewhere else)"},
      {"study saving nothing",
       {"study", "--set", "tactors.backend=recording"},
       "the study would save nothing",
       "give --profile wearer.toml and/or --results study.json"},
      {"study --states with --profile",
       {"study", "--states", "--profile", P("states_wearer.toml"), "--results", P("s.json"),
        "--set", "tactors.backend=recording"},
       "--profile does not go with --states",
       "(drop --profile and give --results study.json)"},
      {"study --states saving nothing",
       {"study", "--states", "--set", "tactors.backend=recording"},
       "the state study would save nothing",
       "give --results study.json"},
      {"sweep: --out in /proc",
       {"sweep", "--clips", clip, "--out", "/proc/nope"},
       "--out /proc/nope: cannot make it in /proc",
       "(create the folder, or pick one you can write to)"},
      {"sweep: unwritable --out",
       {"sweep", "--clips", clip, "--out", "/proc/nope/sweep"},
       "--out /proc/nope/sweep: cannot make it in /proc/nope",
       "(create the folder, or pick one you can write to)"},
      {"truth: our own CSV",
       {"bench", "--video", clip, "--truth", P("own_output.csv")},
       "own_output.csv is fingersight's own per-frame output",
       "(give the clip generator's .csv)"},
      {"truth of another clip",
       {"bench", "--video", clip, "--truth", P("short_truth.csv")},
       "short_truth.csv has rows for frames 0-59, the clip has 300 frames",
       "(the truth of another clip? give the clip's own .csv)"},
      {"--repeat without --preload",
       {"bench", "--video", clip, "--repeat", "3"},
       "--repeat needs --preload",
       "needs --preload"},
      {"run --loop without a video",
       {"run", "--loop", "--set", "tactors.backend=recording"},
       "--loop plays a video file again",
       "give --video"},
      {"sweep --set unknown key",
       {"sweep", "--clips", clip, "--set", "tool.nonsense=1"},
       "--set tool.nonsense=1: unknown key",
       "(known: tool.n, tool.h"},
      {"calibrate --set out of range",
       {"calibrate", "--video", clip, "--set", "target.v_min=300"},
       "--set target.v_min=300: target.v_min: 300 is out of range",
       "(0..255)"},
      {"run --edges with GPIO",
       {"run", "--video", clip, "--edges", "e.csv", "--set", "tactors.backend=gpiod"},
       "--edges needs tactors.backend = recording",
       "add --set tactors.backend=recording"},
      {"mistyped command", {"bnech", "--video", clip}, "no command 'bnech'",
       "(did you mean bench?)"},
      {"mistyped version", {"verison"}, "no command 'verison'", "(did you mean version?)"},
      {"help for no command", {"help", "calibarte"}, "no command 'calibarte'",
       "(did you mean calibrate?)"},
      {"no subcommand", {}, "fingersight",
       "(see fingersight --help)"},
      {"unknown option", {"bench", "--video", clip, "--frobnicate"}, "--frobnicate",
       "(see fingersight bench --help)"},
  };
  int crashes = 0;
  for (const Case& c : cases) {
    const Outcome o = RunFingersight(c.args);
    std::string line = o.err;
    if (!line.empty() && line.back() == '\n') line.pop_back();
    std::printf("  %-28s exit %d: %s\n", c.what.c_str(),
                WIFEXITED(o.status) ? WEXITSTATUS(o.status) : -1, line.c_str());
    if (!WIFEXITED(o.status)) {
      ++crashes;
      ADD_FAILURE() << c.what << ": killed by signal " << WTERMSIG(o.status);
      continue;
    }
    EXPECT_NE(WEXITSTATUS(o.status), 0) << c.what;
    if (c.what == "no subcommand") continue;  // CLI11's own two-line usage message
    EXPECT_EQ(line.find('\n'), std::string::npos) << c.what << ": more than one line:\n" << o.err;
    EXPECT_EQ(line.rfind("fingersight: ", 0), 0u) << c.what << ": " << line;
    EXPECT_NE(line.find(c.must_contain), std::string::npos) << c.what << ": " << line;
    EXPECT_NE(line.find(c.fix), std::string::npos) << c.what << ": no fix given: " << line;
  }
  std::printf("  %zu bad inputs, %d crashes\n", cases.size(), crashes);
}

TEST_F(BadInput, VersionAndHelpAnswerOnStdoutWithExitZero) {
  const Outcome version = RunFingersight({"--version"}, /*read_stdout=*/true);
  EXPECT_TRUE(WIFEXITED(version.status) && WEXITSTATUS(version.status) == 0);
  EXPECT_EQ(version.err, std::string("fingersight ") + FS_VERSION + "\n");
  const Outcome all = RunFingersight({"help"}, true);
  EXPECT_TRUE(WIFEXITED(all.status) && WEXITSTATUS(all.status) == 0);
  EXPECT_NE(all.err.find("Usage: fingersight [OPTIONS] SUBCOMMAND"), std::string::npos) << all.err;
  EXPECT_NE(all.err.find("list-cameras"), std::string::npos) << all.err;
  const Outcome bench = RunFingersight({"help", "bench"}, true);
  EXPECT_TRUE(WIFEXITED(bench.status) && WEXITSTATUS(bench.status) == 0);
  EXPECT_NE(bench.err.find("Usage: fingersight bench [OPTIONS]"), std::string::npos) << bench.err;
  EXPECT_NE(bench.err.find("--truth"), std::string::npos) << bench.err;
}

TEST_F(BadInput, VersionIsACommandToo) {
  const Outcome version = RunFingersight({"version"}, /*read_stdout=*/true);
  EXPECT_TRUE(WIFEXITED(version.status) && WEXITSTATUS(version.status) == 0);
  EXPECT_EQ(version.err, std::string("fingersight ") + FS_VERSION + "\n");
}

TEST_F(BadInput, HelpShowsEachOptionsDefault) {
  const Outcome bench = RunFingersight({"help", "bench"}, true);
  EXPECT_NE(bench.err.find("run the hot loop over the clip N times (default: 1)"),
            std::string::npos)
      << bench.err;
  const Outcome sweep = RunFingersight({"sweep", "--help"}, true);
  EXPECT_NE(sweep.err.find("tool.h values (default: 1,7,13)"), std::string::npos) << sweep.err;
  EXPECT_NE(sweep.err.find("tool.k values (default: 11,17,23)"), std::string::npos) << sweep.err;
  // CLI11's own "INT=1" after the type is gone: the default is said once, in words.
  EXPECT_EQ(bench.err.find("]=1"), std::string::npos) << bench.err;
}

TEST_F(BadInput, KeysKeepEveryColumnInItsPlace) {
  const Outcome keys = RunFingersight({"keys"}, true);
  ASSERT_TRUE(WIFEXITED(keys.status) && WEXITSTATUS(keys.status) == 0);
  std::istringstream in(keys.err);
  std::string header;
  std::getline(in, header);
  const size_t type_at = header.find("type");
  const size_t default_at = header.find("default");
  const size_t meaning_at = header.find("meaning");
  ASSERT_NE(meaning_at, std::string::npos) << header;
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    EXPECT_LE(line.size(), 120u) << line;
    if (line[0] == ' ') {  // the meaning, wrapped: it starts where the meaning column does
      EXPECT_EQ(line.find_first_not_of(' '), meaning_at) << line;
      continue;
    }
    ++rows;
    // Each column starts after a space, so no type or default runs into the next column.
    for (size_t at : {type_at, default_at, meaning_at}) {
      if (line.size() <= at) continue;
      EXPECT_EQ(line[at - 1], ' ') << line;
      EXPECT_NE(line[at], ' ') << "column at " << at << " is empty: " << line;
    }
  }
  EXPECT_GT(rows, 100);
}

TEST_F(BadInput, DashWritesTheCsvToStdoutAndTheReportToStderr) {
  fsys::remove("-");
  const Outcome csv = RunFingersight({"bench", "--video", FS_SAMPLE_CLIP, "--csv", "-"}, true);
  ASSERT_TRUE(WIFEXITED(csv.status) && WEXITSTATUS(csv.status) == 0);
  EXPECT_EQ(csv.err.rfind("frame,tool,tip_x,tip_y,", 0), 0u) << csv.err.substr(0, 200);
  EXPECT_EQ(std::count(csv.err.begin(), csv.err.end(), '\n'), 301);  // header + 300 frames
  EXPECT_EQ(csv.err.find("bench:"), std::string::npos) << "the report is not data";
  EXPECT_FALSE(fsys::exists("-")) << "a file named '-' was written";
}

// The summary of a scaled clip says so; its figures are rounded to what they can mean.
TEST_F(BadInput, FitScalesALargeVideoAndTheSummarySaysSo) {
  const Outcome o = RunFingersight(
      {"bench", "--video", P("huge.avi"), "--fit", "640x480", "--summary", "-", "--quiet"}, true);
  ASSERT_TRUE(WIFEXITED(o.status) && WEXITSTATUS(o.status) == 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.err);
  EXPECT_EQ(j["version"], FS_VERSION);
  EXPECT_EQ(j["source"]["width"], 640);
  EXPECT_EQ(j["source"]["height"], 360);  // 1920x1080 into 640x480, aspect kept
  EXPECT_EQ(j["source"]["scaled_from"]["width"], 1920);
  EXPECT_EQ(j["source"]["scaled_from"]["height"], 1080);
  EXPECT_EQ(j["config"]["camera.fit_width"], "640");
  EXPECT_EQ(j["config"]["camera.fit_height"], "480");
}

// At most three significant figures from the histogram, whole microseconds from the edge log:
// "33.4", never a bucket edge to the nanosecond (33.554431).
TEST_F(BadInput, RunSummaryTimesAreRoundedToTheirResolution) {
  const Outcome o =
      RunFingersight({"run", "--video", FS_SAMPLE_CLIP, "--set", "tactors.backend=recording",
                      "--summary", "-", "--quiet", "--for", "3"},
                     true);
  ASSERT_TRUE(WIFEXITED(o.status) && WEXITSTATUS(o.status) == 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.err);
  const auto three_figures = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return std::strtod(text, nullptr) == v;
  };
  int checked = 0;
  for (const char* stage : {"wait", "process", "interval"}) {
    for (const char* q : {"median", "p99"}) {
      const double v = j["timing_ms"][stage][q].get<double>();
      EXPECT_TRUE(three_figures(v)) << stage << " " << q << " = " << v;
      ++checked;
    }
    const double max_ms = j["timing_ms"][stage]["max"].get<double>();
    EXPECT_EQ(std::round(max_ms * 1000) / 1000, max_ms) << stage << " max";
  }
  // A 30 fps clip is paced at 33.3 ms: the estimate is within its bucket, 1/64 of it.
  EXPECT_NEAR(j["timing_ms"]["interval"]["median"].get<double>(), 1000.0 / 30, 1000.0 / 30 / 64);
  for (const char* key : {"median_ms", "abs_error_p50_ms", "abs_error_p99_ms"}) {
    const double v = j["pulses"][key].get<double>();
    EXPECT_EQ(std::round(v * 1000) / 1000, v) << key;
  }
  EXPECT_EQ(checked, 6);
}

// No GPIO chip at all (a laptop, a container): the fix is the recording backend, and it says so.
TEST_F(BadInput, WithoutAGpioChipTheErrorNamesTheRecordingBackend) {
  for (const auto& e : fsys::directory_iterator("/dev")) {
    if (e.path().filename().string().rfind("gpiochip", 0) == 0) {
      GTEST_SKIP() << "this machine has " << e.path() << " (the hint is for machines without)";
    }
  }
  const Outcome o = RunFingersight({"run", "--video", FS_SAMPLE_CLIP, "--for", "1"});
  EXPECT_TRUE(WIFEXITED(o.status) && WEXITSTATUS(o.status) != 0);
  EXPECT_NE(o.err.find("add --set tactors.backend=recording"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
}

TEST_F(BadInput, AnUnwritableSweepFolderStopsTheSweepBeforeTheFirstJob) {
  const Outcome o = RunFingersight(
      {"sweep", "--clips", FS_SAMPLE_CLIP, "--h", "13", "--k", "11", "--out", "/proc/nope"},
      /*read_stdout=*/true);
  EXPECT_TRUE(WIFEXITED(o.status) && WEXITSTATUS(o.status) != 0);
  EXPECT_EQ(o.err, "") << "a job ran before --out was checked";
}

TEST_F(BadInput, AnUnwritableOutputStopsTheRunBeforeAnyIsWritten) {
  // --csv could be written, --summary cannot: checked first, nothing of the run is left behind.
  const std::string csv = P("written_before_the_check.csv");
  const Outcome o = RunFingersight(
      {"bench", "--video", FS_SAMPLE_CLIP, "--csv", csv, "--summary", "/nonexistent/s.json"});
  EXPECT_TRUE(WIFEXITED(o.status) && WEXITSTATUS(o.status) != 0);
  EXPECT_FALSE(fsys::exists(csv)) << "the replay ran before the outputs were checked";
}

}  // namespace
