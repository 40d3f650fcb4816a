// The config model: --set and TOML files with the same keys; every error names the place and
// the key.
#include "fs/firmware/config.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string_view>

namespace fs::firmware {
namespace {

class ConfigFile : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    path_ = std::filesystem::temp_directory_path() /
            ("fs_config_test_" + std::to_string(::getpid()) + ".toml");
    std::ofstream(path_) << text;
    return path_.string();
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::filesystem::path path_;
};

TEST(Config, SetChangesTheNamedParameter) {
  Config c;
  EXPECT_EQ(ApplyAssignment(c, "tool.h=7"), "");
  EXPECT_EQ(ApplyAssignment(c, "tool.k=17"), "");
  EXPECT_EQ(ApplyAssignment(c, "tool.hand=left"), "");
  EXPECT_EQ(ApplyAssignment(c, "guidance.rotation=90"), "");
  EXPECT_EQ(ApplyAssignment(c, "contact.move_px=40"), "");
  EXPECT_EQ(c.vision.tool.h, 7);
  EXPECT_EQ(c.vision.tool.k, 17);
  EXPECT_EQ(c.vision.tool.hand, vision::Hand::kLeft);
  EXPECT_EQ(c.guidance.rotation, 90);
  EXPECT_EQ(c.contact.move_px, 40);
  EXPECT_EQ(Validate(c), "");
}

TEST(Config, BadSetsSayWhatIsWrong) {
  Config c;
  EXPECT_EQ(ApplyAssignment(c, "tool.k=12"), "tool.k: 12 is out of range (odd, 1..63)");
  EXPECT_EQ(ApplyAssignment(c, "tool.h=-1"), "tool.h: -1 is out of range (0..255)");
  EXPECT_EQ(ApplyAssignment(c, "tool.n=0"), "tool.n: 0 is out of range (1..128)");
  EXPECT_EQ(ApplyAssignment(c, "tool.h=abc"), "tool.h: 'abc' is not an integer");
  EXPECT_EQ(ApplyAssignment(c, "tool.hand=middle"), "tool.hand: 'middle' is not one of right|left");
  EXPECT_EQ(ApplyAssignment(c, "tool.h"),
            "--set 'tool.h': expected key=value, e.g. --set tool.h=13");
  EXPECT_NE(ApplyAssignment(c, "tool.kk=3").find("unknown key 'tool.kk' (known: tool.n"),
            std::string::npos);
  EXPECT_EQ(c.vision.tool.k, 11);  // nothing bad was applied
}

TEST_F(ConfigFile, LoadsTablesWithTheSameKeysAsSet) {
  Config c;
  EXPECT_EQ(LoadConfigFile(c, Write("[tool]\nh = 7\nk = 23\nhand = \"left\"\n"
                                    "[guidance]\nmirror = true\nhysteresis = 1.5\n")),
            "");
  EXPECT_EQ(c.vision.tool.h, 7);
  EXPECT_EQ(c.vision.tool.k, 23);
  EXPECT_EQ(c.vision.tool.hand, vision::Hand::kLeft);
  EXPECT_TRUE(c.guidance.mirror);
  EXPECT_DOUBLE_EQ(c.guidance.hysteresis, 1.5);
}

TEST_F(ConfigFile, ErrorsNameTheFileAndLine) {
  Config c;
  std::string path = Write("[tool]\nh = 7\nkk = 3\n");
  EXPECT_EQ(LoadConfigFile(c, path).rfind(path + ":3: unknown key 'tool.kk'", 0), 0u);
  path = Write("[tool]\nh = \"high\"\n");
  EXPECT_EQ(LoadConfigFile(c, path),
            path + ":2: tool.h: expected an integer, got a string (remove the quotes)");
  path = Write("[tool]\n\nk = 8\n");
  EXPECT_EQ(LoadConfigFile(c, path), path + ":3: tool.k: 8 is out of range (odd, 1..63)");
  path = Write("[tool]\nh = 2.5\n");
  EXPECT_EQ(LoadConfigFile(c, path), path + ":2: tool.h: expected an integer, got a number");
  path = Write("[tool\nh = 1\n");
  EXPECT_EQ(LoadConfigFile(c, path).rfind(path + ":1: ", 0), 0u);
  EXPECT_NE(LoadConfigFile(c, "/nonexistent/fs.toml").find("/nonexistent/fs.toml"),
            std::string::npos);
}

// toml++ 3.3 reaches undefined behaviour on some non-ASCII characters where it looks for
// whitespace (tests/fuzz found it): text outside comments must be ASCII, comments may hold any.
TEST_F(ConfigFile, NonAsciiTextIsRefusedOutsideComments) {
  Config c;
  EXPECT_EQ(LoadConfigFile(c, Write("\xEF\xBB\xBF# R\xC3\xA9glages \xE2\x80\x94 '\"\n"
                                    "[tool]\nh = 7  # 7 \xC2\xB0\n")),
            "");
  EXPECT_EQ(c.vision.tool.h, 7);
  struct Case {
    const char* text;
    int line;
  };
  const Case cases[] = {
      {"[tool]\xD2\x8E\n", 1},                               // after a table header
      {"[tool]\nh\xC3\xA9 = 7\n", 2},                        // in a key
      {"[tool]\n\"h\xC3\xA9\" = 7\n", 2},                    // in a quoted key
      {"[tool]\nh = 7\xC3\xA9\n", 2},                        // after a value
      {"[camera]\ndevice = \"\"\"\\\n\xC2\xA7\"\"\"\n", 3},  // after a line-ending backslash
      {"[camera]\ndevice = '#\xC3\xA9'\n", 2},               // a string is no comment
  };
  for (const Case& k : cases) {
    const std::string path = Write(k.text);
    EXPECT_EQ(LoadConfigFile(c, path),
              path + ":" + std::to_string(k.line) +
                  ": non-ASCII character outside a comment (keys and values are ASCII; remove it)")
        << k.text;
  }
  EXPECT_EQ(LoadConfigText(c, "[tool]\nk = 9\n", "text"), "");
  EXPECT_EQ(c.vision.tool.k, 9);
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_EQ(LoadConfigFile(c, dir), "cannot read config file " + dir + " (is it a directory?)");
}

TEST(Config, CrossFieldChecksCatchInconsistentBands) {
  Config c;
  ASSERT_EQ(ApplyAssignment(c, "guidance.mid_area=50000"), "");
  EXPECT_EQ(Validate(c), "guidance.mid_area must not exceed guidance.near_area");
}

TEST(Config, TheBoardProfileLoadsAndNamesTheRealPins) {
  Config c;
  ASSERT_EQ(LoadConfigFile(c, FS_BOARD_PROFILE), "");
  EXPECT_EQ(c.board.camera_source, CameraSource::kLibcamera);
  EXPECT_EQ(c.board.camera.width, 640);
  EXPECT_EQ(c.board.camera.height, 480);
  EXPECT_DOUBLE_EQ(c.board.camera.fps, 30.0);
  EXPECT_EQ(c.board.tactor_backend, TactorBackend::kGpiod);
  EXPECT_EQ(c.board.gpio.chip, "gpiochip0");
  EXPECT_EQ(c.board.gpio.offsets, (std::array<int, 4>{17, 27, 22, 23}));
  EXPECT_EQ(c.board.gpio.active_low, (std::array<bool, 4>{false, false, false, false}));
  EXPECT_EQ(c.board.watchdog_ms, 500);
  EXPECT_EQ(c.board.wearer_profile, "");
}

TEST(Config, BoardKeysTakeTheSameTextAsSet) {
  Config c;
  EXPECT_EQ(ApplyAssignment(c, "tactors.pins=5, 6,13,19"), "");
  EXPECT_EQ(c.board.gpio.offsets, (std::array<int, 4>{5, 6, 13, 19}));
  EXPECT_EQ(ApplyAssignment(c, "tactors.active_low=true,false,false,true"), "");
  EXPECT_EQ(c.board.gpio.active_low, (std::array<bool, 4>{true, false, false, true}));
  EXPECT_EQ(ApplyAssignment(c, "camera.source=v4l2"), "");
  EXPECT_EQ(ApplyAssignment(c, "camera.device=/dev/video2"), "");
  EXPECT_EQ(c.board.camera_source, CameraSource::kV4l2);
  EXPECT_EQ(c.board.camera.device, "/dev/video2");
  EXPECT_EQ(Validate(c), "");
}

// The whole table of config errors: what was given, and the one line the user reads. Printed
// so the closing note and the README can quote it.
TEST_F(ConfigFile, EveryBoardErrorNamesTheKeyAndTheFix) {
  struct Case {
    const char* set;
    const char* error;
  };
  const Case sets[] = {
      {"tactors.pins=17,27,22",
       "tactors.pins: expected 4 values (up, right, down, left), got '17,27,22'"},
      {"tactors.pins=17,27,22,x", "tactors.pins: 'x' is not a line offset"},
      {"tactors.pins=17,27,22,-3", "tactors.pins: -3 is out of range (0..511)"},
      {"tactors.active_low=yes,no,no,no", "tactors.active_low: 'yes' is not true or false"},
      {"tactors.backend=spi", "tactors.backend: 'spi' is not one of gpiod|recording"},
      {"camera.source=usb", "camera.source: 'usb' is not one of libcamera|v4l2|file"},
      {"camera.width=4000", "camera.width: 4000 is out of range (64..1280)"},
      {"camera.fps=0", "camera.fps: 0 is out of range (1..120)"},
      {"camera.buffers=1", "camera.buffers: 1 is out of range (2..16)"},
      {"loop.watchdog_ms=-1", "loop.watchdog_ms: -1 is out of range (0..10000)"},
  };
  for (const Case& k : sets) {
    Config c;
    EXPECT_EQ(ApplyAssignment(c, k.set), k.error);
    std::printf("  --set %-34s -> %s\n", k.set, k.error);
  }
  const Case validate[] = {
      {"tactors.pins=17,17,22,23",
       "tactors.pins: offset 17 is used for both up and right (each tactor needs its own line)"},
      {"camera.width=641", "camera.width and camera.height must be even (4:2:0 frames)"},
      {"camera.source=file", "camera.source = \"file\" needs camera.device = the video's path"},
      {"guidance.pulse_ms=200", "guidance.pulse_ms must not exceed tactors.max_on_ms"},
  };
  for (const Case& k : validate) {
    Config c;
    ASSERT_EQ(ApplyAssignment(c, k.set), "");
    if (std::string_view(k.set).starts_with("guidance")) c.max_on_ms = 100;
    EXPECT_EQ(Validate(c), k.error);
    std::printf("  --set %-34s -> %s\n", k.set, k.error);
  }
  const Case files[] = {
      {"[tactors]\npins = [17, 27, 22]\n",
       ":2: tactors.pins: expected 4 values (up, right, down, left), got '17,27,22'"},
      {"[tactors]\npins = 17\n",
       ":2: tactors.pins: expected 4 values (up, right, down, left), got '17'"},
      {"[tactors]\npins = [\"a\", 1, 2, 3]\n",
       ":2: tactors.pins: expected int,int,int,int (an array of integers or booleans)"},
      {"[tactors]\nchip = 0\n", ":2: tactors.chip: expected a string (put it in quotes)"},
      {"[camera]\nwidth = [640]\n", ":2: camera.width: expected int, got an array"},
      {"[camera]\nfps = \"30\"\n",
       ":2: camera.fps: expected a number, got a string (remove the quotes)"},
      {"[camera]\nsorce = \"v4l2\"\n",
       ":2: unknown key 'camera.sorce' (known: camera.source, camera.device, camera.width, "
       "camera.height, camera.fps, camera.buffers, camera.stall_ms, camera.restart_ms)"},
  };
  for (const Case& k : files) {
    Config c;
    const std::string path = Write(k.set);
    EXPECT_EQ(LoadConfigFile(c, path), path + k.error);
    std::printf("  file %-36s -> FILE%s\n", ("'" + std::string(k.set) + "'").c_str(), k.error);
  }
}

TEST(Config, EveryKeyIsListedWithAType) {
  EXPECT_GE(Keys().size(), 40u);
  for (const KeyInfo& k : Keys()) {
    EXPECT_FALSE(k.type.empty()) << k.key;
    EXPECT_FALSE(k.help.empty()) << k.key;
  }
}

}  // namespace
}  // namespace fs::firmware
