// The config model: --set and TOML files with the same keys; every error names the place and
// the key.
#include "fs/firmware/config.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>

namespace fs::firmware {
namespace {

#define EXPECT_OK(expr)                             \
  do {                                              \
    const Status status_ = (expr);                  \
    EXPECT_TRUE(status_.ok()) << status_.message(); \
  } while (0)

// The code, and the one line the person reads.
void ExpectError(const Status& s, StatusCode code, const std::string& message) {
  EXPECT_EQ(StatusCodeName(s.code()), std::string(StatusCodeName(code))) << s.message();
  EXPECT_EQ(s.message(), message);
}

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
  EXPECT_OK(ApplyAssignment(c, "tool.h=7"));
  EXPECT_OK(ApplyAssignment(c, "tool.k=17"));
  EXPECT_OK(ApplyAssignment(c, "tool.hand=left"));
  EXPECT_OK(ApplyAssignment(c, "guidance.rotation=90"));
  EXPECT_OK(ApplyAssignment(c, "contact.move_px=40"));
  EXPECT_EQ(c.vision.tool.h, 7);
  EXPECT_EQ(c.vision.tool.k, 17);
  EXPECT_EQ(c.vision.tool.hand, Hand::kLeft);
  EXPECT_EQ(c.guidance.rotation, 90);
  EXPECT_EQ(c.contact.move_px, 40);
  EXPECT_OK(Validate(c));
}

TEST(Config, BadSetsSayWhatIsWrong) {
  Config c;
  ExpectError(ApplyAssignment(c, "tool.k=12"), StatusCode::kOutOfRange,
              "tool.k: 12 is out of range (odd, 1..63)");
  EXPECT_EQ(ApplyAssignment(c, "tool.h=-1").code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ApplyAssignment(c, "tool.n=0").code(), StatusCode::kOutOfRange);
  ExpectError(ApplyAssignment(c, "tool.h=abc"), StatusCode::kInvalidArgument,
              "tool.h: 'abc' is not an integer (give a whole number, 0..255)");
  ExpectError(ApplyAssignment(c, "tool.hand=middle"), StatusCode::kInvalidArgument,
              "tool.hand: 'middle' is not one of right|left");
  ExpectError(ApplyAssignment(c, "tool.h"), StatusCode::kInvalidArgument,
              "'tool.h': expected key=value, e.g. tool.h=13");
  const Status unknown = ApplyAssignment(c, "tool.kk=3");
  EXPECT_EQ(unknown.code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.message().find("unknown key 'tool.kk' (known: tool.n"), std::string::npos);
  EXPECT_EQ(c.vision.tool.k, 11);  // nothing bad was applied
}

TEST_F(ConfigFile, LoadsTablesWithTheSameKeysAsSet) {
  Config c;
  EXPECT_OK(LoadConfigFile(c, Write("[tool]\nh = 7\nk = 23\nhand = \"left\"\n"
                                    "[guidance]\nmirror = true\nhysteresis = 1.5\n")));
  EXPECT_EQ(c.vision.tool.h, 7);
  EXPECT_EQ(c.vision.tool.k, 23);
  EXPECT_EQ(c.vision.tool.hand, Hand::kLeft);
  EXPECT_TRUE(c.guidance.mirror);
  EXPECT_DOUBLE_EQ(c.guidance.hysteresis, 1.5);
}

TEST_F(ConfigFile, ErrorsNameTheFileAndLine) {
  Config c;
  std::string path = Write("[tool]\nh = 7\nkk = 3\n");
  EXPECT_EQ(LoadConfigFile(c, path).code(), StatusCode::kNotFound);
  EXPECT_EQ(LoadConfigFile(c, path).message().rfind(path + ":3: unknown key 'tool.kk'", 0), 0u);
  path = Write("[tool]\nh = \"high\"\n");
  ExpectError(LoadConfigFile(c, path), StatusCode::kInvalidArgument,
              path + ":2: tool.h: expected an integer, got a string (remove the quotes)");
  path = Write("[tool]\n\nk = 8\n");
  ExpectError(LoadConfigFile(c, path), StatusCode::kOutOfRange,
              path + ":3: tool.k: 8 is out of range (odd, 1..63)");
  path = Write("[tool]\nh = 2.5\n");
  ExpectError(LoadConfigFile(c, path), StatusCode::kInvalidArgument,
              path + ":2: tool.h: expected an integer, got a number");
  path = Write("[tool\nh = 1\n");
  EXPECT_EQ(LoadConfigFile(c, path).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(LoadConfigFile(c, path).message().rfind(path + ":1: ", 0), 0u);
  const Status missing = LoadConfigFile(c, "/nonexistent/fs.toml");
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.message(), "cannot open config file /nonexistent/fs.toml (check the path)");
}

// toml++ 3.3 reaches undefined behaviour on some non-ASCII characters where it looks for
// whitespace (tests/fuzz found it): text outside comments must be ASCII, comments may hold any.
TEST_F(ConfigFile, NonAsciiTextIsRefusedOutsideComments) {
  Config c;
  EXPECT_OK(LoadConfigFile(c, Write("\xEF\xBB\xBF# R\xC3\xA9glages \xE2\x80\x94 '\"\n"
                                    "[tool]\nh = 7  # 7 \xC2\xB0\n")));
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
    ExpectError(LoadConfigFile(c, path), StatusCode::kInvalidArgument,
                path + ":" + std::to_string(k.line) +
                    ": non-ASCII character outside a comment (keys and values are ASCII; "
                    "remove it)");
  }
  EXPECT_OK(LoadConfigText(c, "[tool]\nk = 9\n", "text"));
  EXPECT_EQ(c.vision.tool.k, 9);
  const std::string dir = std::filesystem::temp_directory_path().string();
  ExpectError(LoadConfigFile(c, dir), StatusCode::kInvalidArgument,
              "cannot read config file " + dir + " (a directory? give the path of a .toml file)");
}

TEST(Config, CrossFieldChecksCatchInconsistentBands) {
  Config c;
  ASSERT_TRUE(ApplyAssignment(c, "guidance.mid_area=50000").ok());
  ExpectError(Validate(c), StatusCode::kInvalidArgument,
              "guidance.mid_area must not exceed guidance.near_area");
}

TEST(Config, TheBoardProfileLoadsAndNamesTheRealPins) {
  Config c;
  ASSERT_TRUE(LoadConfigFile(c, FS_BOARD_PROFILE).ok());
  EXPECT_EQ(c.camera.source, CameraSource::kLibcamera);
  EXPECT_EQ(c.camera.width, 640);
  EXPECT_EQ(c.camera.height, 480);
  EXPECT_DOUBLE_EQ(c.camera.fps, 30.0);
  // The automatics held still once settled, the focus at the tool's distance.
  EXPECT_EQ(c.camera.controls.exposure, drivers::AutoMode::kLock);
  EXPECT_EQ(c.camera.controls.white_balance, drivers::AutoMode::kLock);
  EXPECT_EQ(c.camera.controls.focus, drivers::FocusMode::kFixed);
  EXPECT_DOUBLE_EQ(c.camera.controls.focus_dioptres, 12.0);
  EXPECT_EQ(c.camera.controls.settle_ms, 1000);
  EXPECT_EQ(c.tactors.backend, TactorBackend::kGpiod);
  EXPECT_EQ(c.tactors.chip, "gpiochip0");
  EXPECT_EQ(c.tactors.offsets, (std::array<int, 4>{17, 27, 22, 23}));
  EXPECT_EQ(c.tactors.active_low, (std::array<bool, 4>{false, false, false, false}));
  EXPECT_EQ(c.loop.watchdog_ms, 500);
  EXPECT_EQ(c.wearer.profile, "");
}

// Values another than `current` a key of this type may take, to try in turn.
std::vector<std::string> OtherValues(std::string_view type, const std::string& current) {
  std::vector<std::string> out;
  if (type.find('|') != std::string_view::npos) {
    size_t at = 0;
    while (at <= type.size()) {
      const size_t bar = std::min(type.find('|', at), type.size());
      out.emplace_back(type.substr(at, bar - at));
      at = bar + 1;
    }
  } else if (type == "int") {
    const long long v = std::stoll(current);
    for (long long d : {1, -1, 2, -2, 10}) out.push_back(std::to_string(v + d));
  } else if (type == "number") {
    const double v = std::stod(current);
    for (double x : {v + 0.5, v - 0.5, v * 2 + 1, v / 2}) out.push_back(std::to_string(x));
  } else if (type == "string") {
    out.push_back("other.toml");
  } else if (type == "int,int,int,int") {
    out.push_back("5,6,13,19");
  } else if (type == "bool,bool,bool,bool") {
    out.push_back("true,false,true,false");
  }
  return out;
}

// KeyValues reads each key's own field: set one key to another value and exactly that key's
// value changes, and it reads back as what was set (within a number's formatting).
TEST(Config, EachKeysValueIsItsOwnFieldAndRoundTripsThroughSet) {
  const Config defaults;
  const auto before = KeyValues(defaults);
  ASSERT_EQ(before.size(), Keys().size());
  for (size_t i = 0; i < before.size(); ++i) {
    const std::string key(before[i].first);
    bool changed = false;
    for (const std::string& v : OtherValues(Keys()[i].type, before[i].second)) {
      Config c;
      if (!ApplyAssignment(c, key + "=" + v).ok()) continue;
      const auto after = KeyValues(c);
      if (after[i].second == before[i].second) continue;
      changed = true;
      for (size_t j = 0; j < after.size(); ++j) {
        if (j == i) continue;
        EXPECT_EQ(after[j].second, before[j].second) << key << " moved " << after[j].first;
      }
      Config again;
      ASSERT_TRUE(ApplyAssignment(again, key + "=" + after[i].second).ok()) << key;
      EXPECT_EQ(KeyValues(again)[i].second, after[i].second) << key;
      break;
    }
    EXPECT_TRUE(changed) << key << ": no other value of type " << Keys()[i].type << " took";
  }
}

TEST(Config, ThePi5ProfileFindsTheHeaderChipByLabelOnTheSamePins) {
  Config pi4;
  Config pi5;
  ASSERT_TRUE(LoadConfigFile(pi4, FS_BOARD_PROFILE).ok());
  ASSERT_TRUE(LoadConfigFile(pi5, FS_BOARD_PROFILE_PI5).ok());
  EXPECT_EQ(pi5.tactors.chip, "auto");  // pinctrl-rp1 (drivers: the auto lookup's tests)
  EXPECT_EQ(pi5.tactors.offsets, pi4.tactors.offsets);
  EXPECT_EQ(pi5.tactors.active_low, pi4.tactors.active_low);
  EXPECT_EQ(pi5.camera.source, CameraSource::kLibcamera);
  EXPECT_EQ(pi5.button.chip, "auto");
  EXPECT_EQ(pi5.button.line, pi4.button.line);
  // Everything else as the Pi 4's: the two files differ in the chips alone.
  std::map<std::string, std::string> a;
  std::map<std::string, std::string> b;
  for (const auto& [key, value] : KeyValues(pi4)) a[std::string(key)] = value;
  for (const auto& [key, value] : KeyValues(pi5)) b[std::string(key)] = value;
  b["tactors.chip"] = a["tactors.chip"];
  b["button.chip"] = a["button.chip"];
  EXPECT_EQ(a, b);
}

TEST(Config, TheZero2WProfileIsThePi5sWithItsOwnHeaderChip) {
  // Both find the header chip by its label ("auto": pinctrl-bcm2835 on a Zero 2 W, the
  // drivers' auto lookup tests that), on the same pins: the two files differ in comments only.
  Config pi5;
  Config zero;
  ASSERT_TRUE(LoadConfigFile(pi5, FS_BOARD_PROFILE_PI5).ok());
  ASSERT_TRUE(LoadConfigFile(zero, FS_BOARD_PROFILE_ZERO2W).ok());
  EXPECT_EQ(zero.tactors.chip, "auto");
  EXPECT_EQ(zero.button.chip, "auto");
  EXPECT_EQ(zero.camera.source, CameraSource::kLibcamera);
  std::map<std::string, std::string> a;
  std::map<std::string, std::string> b;
  for (const auto& [key, value] : KeyValues(pi5)) a[std::string(key)] = value;
  for (const auto& [key, value] : KeyValues(zero)) b[std::string(key)] = value;
  EXPECT_EQ(a, b);
}

TEST(Config, TheBoardProfilesValuesAreWhatItSays) {
  Config c;
  ASSERT_TRUE(LoadConfigFile(c, FS_BOARD_PROFILE).ok());
  std::map<std::string, std::string> v;
  for (const auto& [key, value] : KeyValues(c)) v[std::string(key)] = value;
  EXPECT_EQ(v["tactors.pins"], "17,27,22,23");
  EXPECT_EQ(v["tactors.active_low"], "false,false,false,false");
  EXPECT_EQ(v["camera.source"], "libcamera");
  EXPECT_EQ(v["camera.exposure"], "lock");
  EXPECT_EQ(v["camera.focus_dioptres"], "12");
  EXPECT_EQ(v["camera.fps"], "30");
  EXPECT_EQ(v["tool.h"], "13");
  EXPECT_EQ(v["tool.hand"], "right");
  EXPECT_EQ(v["wearer.profile"], "");
}

TEST(Config, BoardKeysTakeTheSameTextAsSet) {
  Config c;
  EXPECT_OK(ApplyAssignment(c, "tactors.pins=5, 6,13,19"));
  EXPECT_EQ(c.tactors.offsets, (std::array<int, 4>{5, 6, 13, 19}));
  EXPECT_OK(ApplyAssignment(c, "tactors.active_low=true,false,false,true"));
  EXPECT_EQ(c.tactors.active_low, (std::array<bool, 4>{true, false, false, true}));
  EXPECT_OK(ApplyAssignment(c, "camera.source=v4l2"));
  EXPECT_OK(ApplyAssignment(c, "camera.device=/dev/video2"));
  EXPECT_EQ(c.camera.source, CameraSource::kV4l2);
  EXPECT_EQ(c.camera.device, "/dev/video2");
  EXPECT_OK(Validate(c));
  EXPECT_OK(ApplyAssignment(c, "camera.exposure=fixed"));
  EXPECT_OK(ApplyAssignment(c, "camera.exposure_us=8000"));
  EXPECT_OK(ApplyAssignment(c, "camera.gain=2.5"));
  EXPECT_OK(ApplyAssignment(c, "camera.white_balance=auto"));
  EXPECT_OK(ApplyAssignment(c, "camera.focus=auto"));
  EXPECT_EQ(c.camera.controls.exposure, drivers::AutoMode::kFixed);
  EXPECT_EQ(c.camera.controls.exposure_us, 8000);
  EXPECT_DOUBLE_EQ(c.camera.controls.gain, 2.5);
  EXPECT_EQ(c.camera.controls.white_balance, drivers::AutoMode::kAuto);
  EXPECT_EQ(c.camera.controls.focus, drivers::FocusMode::kAuto);
  EXPECT_OK(Validate(c));
}

// The whole table of config errors: what was given, and the one line the user reads. Printed
// so the closing note and the README can quote it.
TEST_F(ConfigFile, EveryBoardErrorNamesTheKeyAndTheFix) {
  struct Case {
    const char* set;
    const char* error;
    StatusCode code = StatusCode::kInvalidArgument;
  };
  constexpr StatusCode kRange = StatusCode::kOutOfRange;
  const Case sets[] = {
      {"tactors.pins=17,27,22",
       "tactors.pins: expected 4 values (up, right, down, left), got '17,27,22'"},
      {"tactors.pins=17,27,22,x", "tactors.pins: 'x' is not a line offset"},
      {"tactors.pins=17,27,22,-3", "tactors.pins: -3 is out of range (0..511)", kRange},
      {"tactors.active_low=yes,no,no,no", "tactors.active_low: 'yes' is not true or false"},
      {"tactors.backend=spi", "tactors.backend: 'spi' is not one of gpiod|recording"},
      {"camera.source=usb", "camera.source: 'usb' is not one of libcamera|v4l2|file"},
      {"camera.width=4000", "camera.width: 4000 is out of range (64..1280)", kRange},
      {"camera.fps=0", "camera.fps: 0 is out of range (1..120)", kRange},
      {"camera.buffers=1", "camera.buffers: 1 is out of range (2..16)", kRange},
      {"camera.exposure=manual", "camera.exposure: 'manual' is not one of auto|lock|fixed"},
      {"camera.focus=near", "camera.focus: 'near' is not one of fixed|auto"},
      {"camera.settle_ms=20000", "camera.settle_ms: 20000 is out of range (0..10000)", kRange},
      {"loop.watchdog_ms=-1", "loop.watchdog_ms: -1 is out of range (0..10000)", kRange},
  };
  for (const Case& k : sets) {
    Config c;
    ExpectError(ApplyAssignment(c, k.set), k.code, k.error);
    std::printf("  --set %-34s -> %s\n", k.set, k.error);
  }
  const Case validate[] = {
      {"tactors.pins=17,17,22,23",
       "tactors.pins: offset 17 is used for both up and right (each tactor needs its own line)"},
      {"camera.width=641", "camera.width and camera.height must be even (4:2:0 frames)"},
      {"camera.source=file", "camera.source = \"file\" needs camera.device = the video's path"},
      {"guidance.pulse_ms=200", "guidance.pulse_ms must not exceed tactors.max_on_ms"},
      {"camera.exposure=fixed",
       "camera.exposure = \"fixed\" needs camera.exposure_us (e.g. 10000), or use \"lock\""},
      {"camera.white_balance=fixed",
       "camera.white_balance = \"fixed\" needs camera.red_gain and camera.blue_gain (libcamera) "
       "or camera.wb_kelvin (V4L2), or use \"lock\""},
  };
  for (const Case& k : validate) {
    Config c;
    ASSERT_TRUE(ApplyAssignment(c, k.set).ok());
    if (std::string_view(k.set).starts_with("guidance")) c.tactors.max_on_ms = 100;
    ExpectError(Validate(c), k.code, k.error);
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
       "camera.height, camera.fit_width, camera.fit_height, camera.fps, camera.buffers, "
       "camera.stall_ms, camera.restart_ms, "
       "camera.exposure, camera.exposure_us, camera.gain, camera.white_balance, camera.red_gain, "
       "camera.blue_gain, camera.wb_kelvin, camera.focus, camera.focus_dioptres, "
       "camera.v4l2_focus, camera.settle_ms)",
       StatusCode::kNotFound},
  };
  for (const Case& k : files) {
    Config c;
    const std::string path = Write(k.set);
    ExpectError(LoadConfigFile(c, path), k.code, path + k.error);
    std::printf("  file %-36s -> FILE%s\n", ("'" + std::string(k.set) + "'").c_str(), k.error);
  }
}

// One path for every program: file, then the wearer profile it names, then the settings (which
// win over both), then the cross-field checks.
TEST_F(ConfigFile, LoadConfigLayersFileProfileAndSettingsInThatOrder) {
  const std::string profile = (std::filesystem::temp_directory_path() /
                               ("fs_config_test_profile_" + std::to_string(::getpid()) + ".toml"))
                                  .string();
  std::ofstream(profile) << "[guidance]\npulse_ms = 120\naim_dx = 12\n[tool]\nh = 9\n";
  const std::string file =
      Write("[tool]\nh = 7\nk = 23\n[wearer]\nprofile = \"" + profile + "\"\n");
  const Result<Config> c = LoadConfig({.file = file, .settings = {"guidance.aim_dx=30"}});
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->vision.tool.k, 23);       // the file
  EXPECT_EQ(c->vision.tool.h, 9);        // the profile over the file
  EXPECT_EQ(c->guidance.pulse_ms, 120);  // the profile
  EXPECT_EQ(c->guidance.aim_dx, 30);     // the setting over the profile
  EXPECT_EQ(c->wearer.profile, profile);

  // A setting may name the profile too, and the profile's errors say whose they are.
  std::ofstream(profile) << "[guidance]\npulse_ms = 5\n";
  const Result<Config> bad = LoadConfig({.file = "", .settings = {"wearer.profile=" + profile}});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(bad.status().message().rfind("wearer profile " + profile + ":2: guidance.pulse_ms", 0),
            0u);
  std::filesystem::remove(profile);
}

// The service runs in `/`: a relative profile in the config file is the file's neighbour, and
// the error for a missing one names the file that named it, not a flag.
TEST(Config, ARelativeProfileInTheFileIsFoundBesideTheFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fs_config_test_dir_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "board");
  std::ofstream(dir / "board" / "ring.toml") << "[wearer]\nprofile = \"wearer.toml\"\n";
  std::ofstream(dir / "board" / "wearer.toml") << "[guidance]\naim_dx = 17\n";
  const std::string file = (dir / "board" / "ring.toml").string();
  const Result<Config> c = LoadConfig({.file = file, .settings = {}});
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->guidance.aim_dx, 17);
  EXPECT_EQ(c->wearer.profile, (dir / "board" / "wearer.toml").string());

  std::filesystem::remove(dir / "board" / "wearer.toml");
  const Result<Config> missing =
      LoadConfig({.file = file, .settings = {}, .settings_origin = "--set"});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(),
            "cannot open wearer profile " + (dir / "board" / "wearer.toml").string() +
                " (wearer.profile in " + file +
                ", relative to its folder; check the path, or write the profile with calibrate "
                "or study --profile)");
  // Named by a setting, a relative path is the working directory's, and the error says so.
  const Result<Config> set = LoadConfig({.file = "",
                                         .settings = {"wearer.profile=no-such-profile.toml"},
                                         .settings_origin = "--set"});
  ASSERT_FALSE(set.ok());
  EXPECT_NE(set.status().message().find("cannot open wearer profile no-such-profile.toml (--set "
                                        "wearer.profile;"),
            std::string::npos)
      << set.status().message();
  std::filesystem::remove_all(dir);
}

TEST(Config, LoadConfigNamesTheSettingAsTheCallerCallsIt) {
  const Result<Config> c = LoadConfig(
      {.file = "", .settings = {"tool.h=7", "tool.nonsense=1"}, .settings_origin = "--set"});
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(c.status().message().rfind("--set tool.nonsense=1: unknown key 'tool.nonsense'", 0),
            0u);
  const Result<Config> cross = LoadConfig({.file = "", .settings = {"guidance.mid_area=50000"}});
  ASSERT_FALSE(cross.ok());
  EXPECT_EQ(cross.status().code(), StatusCode::kInvalidArgument);  // Validate ran
  EXPECT_TRUE(LoadConfig({}).ok());                                // the defaults are valid
}

TEST(Config, EveryKeyIsListedWithAType) {
  EXPECT_GE(Keys().size(), 40u);
  for (const KeyInfo& k : Keys()) {
    EXPECT_FALSE(k.type.empty()) << k.key;
    EXPECT_FALSE(k.help.empty()) << k.key;
  }
}

// voice.*: off by default; the [voice] table and --set reach the same fields, ranges checked.
TEST_F(ConfigFile, VoiceKeysAreOffByDefaultAndSetFromTomlOrSet) {
  Config c;
  EXPECT_FALSE(c.voice.enabled);
  EXPECT_EQ(c.voice.device, "default");
  EXPECT_OK(LoadConfigFile(c, Write("[voice]\nenabled = true\ndevice = \"plughw:1,0\"\n"
                                    "voice = \"en-us\"\nrate_wpm = 150\nvolume = 120\n")));
  EXPECT_TRUE(c.voice.enabled);
  EXPECT_EQ(c.voice.device, "plughw:1,0");
  EXPECT_EQ(c.voice.voice, "en-us");
  EXPECT_EQ(c.voice.rate_wpm, 150);
  EXPECT_EQ(c.voice.volume, 120);
  EXPECT_OK(ApplyAssignment(c, "voice.device=/tmp/ring.wav"));
  EXPECT_EQ(c.voice.device, "/tmp/ring.wav");
  ExpectError(ApplyAssignment(c, "voice.rate_wpm=500"), StatusCode::kOutOfRange,
              "voice.rate_wpm: 500 is out of range (80..450)");
  ExpectError(ApplyAssignment(c, "voice.volume=-1"), StatusCode::kOutOfRange,
              "voice.volume: -1 is out of range (0..200)");
}

}  // namespace
}  // namespace fs::firmware
