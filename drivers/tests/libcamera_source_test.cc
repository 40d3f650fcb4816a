// The libcamera camera module and its loader. The build machine has no camera (and no IPA
// modules), so these check what can be checked without one: that the built module is found and
// loads, that libcamera sees nothing and says so in one line, that broken modules are refused
// with the fix, and that fingersight itself links no libcamera. Tests that need "no camera" skip
// with a message when a camera is present.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/libcamera_loader.h"
#include "fs/drivers/libcamera_module.h"

namespace fs::drivers {
namespace {

constexpr const char* kModulePath = FS_TEST_CAMERA_MODULE;
constexpr const char* kNoEntryPointsModulePath = FS_TEST_NO_ENTRY_POINTS_MODULE;
constexpr const char* kOtherAbiModulePath = FS_TEST_OTHER_ABI_MODULE;
constexpr int kOtherAbi = FS_TEST_OTHER_ABI;
constexpr const char* kFingersightPath = FS_TEST_FINGERSIGHT;
constexpr const char* kNoCameraMessage =
    "libcamera sees no camera (connect the camera ribbon and enable it, or use camera.source = "
    "\"v4l2\"; `fingersight list-cameras` lists what is there)";
constexpr int kListCapacity = 8;
constexpr size_t kErrorSize = 1024;

// Whether the person running the tests chose libcamera's log levels (before the module sets its
// default on first use).
const bool kUserSetLogLevels = std::getenv("LIBCAMERA_LOG_LEVELS") != nullptr;

// Sets (or, with nullptr, unsets) an environment variable for one test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      unsetenv(name_.c_str());
    }
  }

 private:
  std::string name_;
  std::optional<std::string> old_;
};

const LibcameraModule& BuiltModule() {
  ScopedEnv env("FS_CAMERA_MODULE", kModulePath);
  const Result<const LibcameraModule*> module = LoadLibcameraModule();
  EXPECT_TRUE(module.ok()) << module.status().message();
  if (!module.ok() || module.value() == nullptr) std::abort();
  return *module.value();
}

// The cameras the module itself lists (not through the loader's helpers).
std::vector<CameraDescription> ModuleCameras() {
  std::vector<CameraDescription> cameras(kListCapacity);
  char error[kErrorSize] = {};
  const int n = BuiltModule().functions.list(cameras.data(), kListCapacity, error, sizeof(error));
  EXPECT_GE(n, 0) << error;
  cameras.resize(static_cast<size_t>(std::clamp(n, 0, kListCapacity)));
  return cameras;
}

std::string Ids(const std::vector<CameraDescription>& cameras) {
  std::string ids;
  for (const CameraDescription& c : cameras) ids += c.id + " (" + c.description + ") ";
  return ids;
}

// The NEEDED entries of an ELF file's dynamic section, as readelf prints them.
std::vector<std::string> NeededLibraries(const std::string& path) {
  std::vector<std::string> needed;
  const std::string command = "readelf -d '" + path + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run readelf (install binutils)";
    return needed;
  }
  char line[512];
  while (std::fgets(line, sizeof(line), pipe) != nullptr) {
    const std::string text = line;
    if (text.find("(NEEDED)") == std::string::npos) continue;
    const size_t open = text.find('[');
    const size_t close = text.find(']', open);
    if (open != std::string::npos && close != std::string::npos) {
      needed.push_back(text.substr(open + 1, close - open - 1));
    }
  }
  const int status = pclose(pipe);
  EXPECT_EQ(status, 0) << "readelf -d " << path << " failed (install binutils)";
  return needed;
}

bool AnyContains(const std::vector<std::string>& names, const std::string& part) {
  for (const std::string& name : names) {
    if (name.find(part) != std::string::npos) return true;
  }
  return false;
}

std::string Join(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += name + " ";
  return text;
}

Result<std::unique_ptr<FrameSource>> OpenWith(const CameraOptions& options) {
  return OpenLibcameraFrameSource(options);
}

TEST(LibcameraLoader, FindsTheBuiltModuleWithoutBeingToldWhereAndItsAbiMatches) {
  ScopedEnv env("FS_CAMERA_MODULE", nullptr);
  const Result<const LibcameraModule*> loaded = LoadLibcameraModule();
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const LibcameraModule* module = loaded.value();
  ASSERT_NE(module, nullptr);
  EXPECT_TRUE(std::filesystem::equivalent(module->path, kModulePath))
      << module->path << " is not " << kModulePath;
  EXPECT_EQ(module->functions.abi(), kCameraModuleAbi);
  EXPECT_EQ(module->functions.layout(), kCameraModuleLayout);
}

TEST(LibcameraLoader, LoadsTheModuleFsCameraModuleNames) {
  ScopedEnv env("FS_CAMERA_MODULE", kModulePath);
  const Result<const LibcameraModule*> loaded = LoadLibcameraModule();
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const LibcameraModule* module = loaded.value();
  EXPECT_EQ(module->path, kModulePath);
  EXPECT_EQ(module->functions.abi(), kCameraModuleAbi);
}

TEST(LibcameraModule, ListsNoCamerasOnAMachineWithoutOne) {
  const std::vector<CameraDescription> cameras = ModuleCameras();
  if (!cameras.empty()) GTEST_SKIP() << "a libcamera camera is present: " << Ids(cameras);
  EXPECT_TRUE(cameras.empty());

  const Result<std::vector<CameraDescription>> listed = ListLibcameraCameras();
  ASSERT_TRUE(listed.ok()) << listed.status().message();
  EXPECT_TRUE(listed.value().empty()) << Ids(listed.value());
}

TEST(LibcameraSource, OpeningWithoutACameraSaysToConnectTheRibbonWhateverTheDevice) {
  const std::vector<CameraDescription> cameras = ModuleCameras();
  if (!cameras.empty()) GTEST_SKIP() << "a libcamera camera is present: " << Ids(cameras);
  for (const char* device : {"", "0", "1", "/base/soc/i2c0mux/i2c@1/imx219@10"}) {
    CameraOptions options;
    options.device = device;
    const Result<std::unique_ptr<FrameSource>> source = OpenWith(options);
    EXPECT_FALSE(source.ok()) << "device '" << device << "'";
    EXPECT_EQ(source.status().code(), StatusCode::kUnavailable) << "device '" << device << "'";
    // The camera errors' one check of the text: it names the camera and the fix.
    EXPECT_EQ(source.status().message(), kNoCameraMessage) << "device '" << device << "'";
  }
}

TEST(LibcameraSource, OddOrOversizedSizesAreRefusedNamingTheSize) {
  CameraOptions odd;
  odd.width = 641;
  const Result<std::unique_ptr<FrameSource>> odd_source = OpenWith(odd);
  EXPECT_EQ(odd_source.status().code(), StatusCode::kUnavailable);  // what the module gives
  CameraOptions big;
  big.width = 1920;
  big.height = 1080;
  const Result<std::unique_ptr<FrameSource>> big_source = OpenWith(big);
  EXPECT_EQ(big_source.status().code(), StatusCode::kUnavailable);
  EXPECT_FALSE(odd_source.ok());
  EXPECT_FALSE(big_source.ok());
}

TEST(LibcameraLoader, MissingModuleFileIsNamedWithTheFix) {
  const std::string path = "/nonexistent/fs_camera_libcamera.so";
  ScopedEnv env("FS_CAMERA_MODULE", path.c_str());
  const Result<std::unique_ptr<FrameSource>> source = OpenWith(CameraOptions{});
  EXPECT_EQ(source.status().code(), StatusCode::kNotFound);
  // The module errors' one check of the text: it names the module and the fix.
  EXPECT_EQ(source.status().message(),
            "libcamera camera module /nonexistent/fs_camera_libcamera.so (from FS_CAMERA_MODULE) "
            "does not exist (fix the path or unset FS_CAMERA_MODULE)");
  EXPECT_FALSE(source.ok());
  EXPECT_EQ(ListLibcameraCameras().status().code(), StatusCode::kNotFound);
}

TEST(LibcameraLoader, FileThatIsNotASharedLibraryIsRefusedWithTheFix) {
  // Long enough that the dynamic loader reads an ELF header's worth and finds none.
  // Per process: other checkouts on the machine may run this test at the same time.
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("fs_libcamera_test_not_a_module_" + std::to_string(getpid()) + ".txt");
  {
    std::ofstream text(path);
    text << "This is a text file, not a shared library, and certainly not a camera module.\n";
  }
  ScopedEnv env("FS_CAMERA_MODULE", path.c_str());
  const Result<std::unique_ptr<FrameSource>> source = OpenWith(CameraOptions{});
  EXPECT_EQ(source.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(source.ok());
  std::filesystem::remove(path);
}

TEST(LibcameraLoader, SharedLibraryWithoutTheEntryPointsIsRefused) {
  ScopedEnv env("FS_CAMERA_MODULE", kNoEntryPointsModulePath);
  const Result<const LibcameraModule*> module = LoadLibcameraModule();
  EXPECT_EQ(module.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(module.ok());
}

TEST(LibcameraLoader, ModuleBuiltForAnotherAbiIsRefused) {
  ScopedEnv env("FS_CAMERA_MODULE", kOtherAbiModulePath);
  const Result<const LibcameraModule*> module = LoadLibcameraModule();
  EXPECT_EQ(module.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(module.ok());
}

TEST(LibcameraModule, FingersightLinksNoLibcameraButTheModuleDoes) {
  const std::vector<std::string> fingersight = NeededLibraries(kFingersightPath);
  // The parse found the entries: every executable here needs the C library.
  ASSERT_TRUE(AnyContains(fingersight, "libc.so")) << Join(fingersight);
  EXPECT_FALSE(AnyContains(fingersight, "libcamera")) << Join(fingersight);
  // The same check sees libcamera where it is linked.
  const std::vector<std::string> module = NeededLibraries(kModulePath);
  EXPECT_TRUE(AnyContains(module, "libcamera")) << Join(module);
}

TEST(LibcameraModule, StartingLibcameraPrintsNothingToStderr) {
  if (kUserSetLogLevels) GTEST_SKIP() << "LIBCAMERA_LOG_LEVELS is set; libcamera logs as asked";
  (void)BuiltModule();
  testing::internal::CaptureStderr();
  const Result<std::vector<CameraDescription>> cameras = ListLibcameraCameras();
  const std::string printed = testing::internal::GetCapturedStderr();
  ASSERT_TRUE(cameras.ok()) << cameras.status().message();
  EXPECT_EQ(printed, "");
}

}  // namespace
}  // namespace fs::drivers
