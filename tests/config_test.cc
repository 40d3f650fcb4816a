// The config model: --set and TOML files with the same keys; every error names the place and
// the key.
#include "fs/firmware/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

TEST(Config, CrossFieldChecksCatchInconsistentBands) {
  Config c;
  ASSERT_EQ(ApplyAssignment(c, "guidance.mid_area=50000"), "");
  EXPECT_EQ(Validate(c), "guidance.mid_area must not exceed guidance.near_area");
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
