#include "fs/firmware/preemption.h"

#include <gtest/gtest.h>

namespace fs::firmware {
namespace {

// uname -v as the kernels print it: Debian 13's and 12's arm64 (the board test's: built with
// voluntary preemption, no PREEMPT), a PREEMPT_DYNAMIC kernel (this development machine's), and
// in the same form a full-preemption build and an RT one.
constexpr const char* kDebian13Arm64 = "#1 SMP Debian 6.12.117-1 (2026-11-12)";
constexpr const char* kDebian12Arm64 = "#1 SMP Debian 6.1.176-1 (2026-07-02)";
constexpr const char* kDynamic = "#1 SMP PREEMPT_DYNAMIC @0";
constexpr const char* kFull = "#1 SMP PREEMPT Debian 6.12.117-1 (2026-11-12)";
constexpr const char* kRt = "#1 SMP PREEMPT_RT Debian 6.12.117-1 (2026-11-12)";
constexpr const char* kBoardCmdline = "console=ttyAMA0 rdinit=/init quiet loglevel=3 panic=-1\n";

TEST(Preemption, ADynamicKernelWithoutPreemptFullIsWarnedAboutWithTheFix) {
  const std::string warning = PreemptionWarning(kDynamic, kBoardCmdline);
  EXPECT_NE(warning.find("PREEMPT_DYNAMIC"), std::string::npos) << warning;
  EXPECT_NE(warning.find("add preempt=full to the kernel command line"), std::string::npos)
      << warning;
  EXPECT_EQ(warning.find('\n'), std::string::npos) << "one line: " << warning;
}

TEST(Preemption, ADynamicKernelBootedWithPreemptFullIsFine) {
  EXPECT_EQ(PreemptionWarning(kDynamic, "console=ttyAMA0 quiet preempt=full\n"), "");
  EXPECT_EQ(PreemptionWarning(kDynamic, "preempt=full root=/dev/mmcblk0p2"), "");
}

TEST(Preemption, AnotherPreemptModeOnTheCommandLineIsNamed) {
  for (const char* cmdline : {"quiet preempt=voluntary", "preempt=none quiet"}) {
    const std::string warning = PreemptionWarning(kDynamic, cmdline);
    EXPECT_NE(warning.find("another preempt= than full"), std::string::npos) << warning;
  }
}

TEST(Preemption, OnlyTheWholeWordCounts) {
  // Neither a longer option nor a prefix of one is preempt=full.
  EXPECT_NE(PreemptionWarning(kDynamic, "preempt=fullish"), "");
  EXPECT_NE(PreemptionWarning(kDynamic, "nopreempt=full"), "");
  // "PREEMPTION" in a build string is not the PREEMPT flag.
  EXPECT_NE(PreemptionWarning("#1 SMP NOPREEMPTION Debian", ""), "");
}

TEST(Preemption, FullAndRealTimeKernelsNeedNothing) {
  EXPECT_EQ(PreemptionWarning(kFull, kBoardCmdline), "");
  EXPECT_EQ(PreemptionWarning(kRt, kBoardCmdline), "");
}

TEST(Preemption, DebiansArm64KernelsBuiltWithoutPreemptionAreWarnedAbout) {
  for (const char* version : {kDebian13Arm64, kDebian12Arm64}) {
    // preempt= means nothing to a kernel without PREEMPT_DYNAMIC.
    const std::string warning = PreemptionWarning(version, "quiet preempt=full");
    EXPECT_NE(warning.find("built without preemption"), std::string::npos) << warning;
    EXPECT_NE(warning.find("CONFIG_PREEMPT"), std::string::npos) << warning;
    EXPECT_EQ(warning.find('\n'), std::string::npos) << "one line: " << warning;
  }
}

}  // namespace
}  // namespace fs::firmware
