#include "fs/drivers/libcamera_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>

#ifndef FS_CAMERA_MODULE_DIR
#define FS_CAMERA_MODULE_DIR ""
#endif

namespace fs::drivers {
namespace {

constexpr const char* kRebuildHint =
    "rebuild the module against this system's libcamera-dev: `cmake --build <build dir> "
    "--target fs_camera_libcamera` on the board";
constexpr size_t kErrorSize = 1024;
constexpr int kMaxListedCameras = 16;

// Where to look, in order. Empty when FS_CAMERA_MODULE is set: then only that path counts.
std::vector<std::string> SearchPath() {
  std::vector<std::string> candidates;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path dir = exe.parent_path();
    candidates.push_back(
        (dir / ".." / "lib" / "fingersight" / kCameraModuleFileName).lexically_normal().string());
    candidates.push_back((dir / kCameraModuleFileName).string());
  }
  const std::string build_dir = FS_CAMERA_MODULE_DIR;
  if (!build_dir.empty()) {
    candidates.push_back((std::filesystem::path(build_dir) / kCameraModuleFileName).string());
  }
  return candidates;
}

struct ModuleFile {
  std::string path;
  bool from_env = false;  // named by FS_CAMERA_MODULE
};

Result<ModuleFile> FindModule() {
  std::error_code ec;
  const char* env = std::getenv("FS_CAMERA_MODULE");
  if (env != nullptr && env[0] != '\0') {
    const std::string path = env;
    if (!std::filesystem::exists(path, ec)) {
      return Status::NotFound("libcamera camera module " + path +
                              " (from FS_CAMERA_MODULE) does not exist (fix the path or unset "
                              "FS_CAMERA_MODULE)");
    }
    return ModuleFile{path, true};
  }
  const std::vector<std::string> candidates = SearchPath();
  std::string looked;
  for (const std::string& candidate : candidates) {
    if (std::filesystem::is_regular_file(candidate, ec)) return ModuleFile{candidate, false};
    looked += (looked.empty() ? "" : ", ") + candidate;
  }
  return Status::NotFound(std::string("libcamera camera module ") + kCameraModuleFileName +
                          " not found (looked in " + looked +
                          "; install the fingersight libcamera module or build it on the board)");
}

// dlerror() usually starts with the path it was given; the message names the path already.
std::string DlError(const std::string& path) {
  const char* e = dlerror();
  std::string text = e != nullptr ? e : "unknown error";
  const std::string prefix = path + ": ";
  if (text.rfind(prefix, 0) == 0) text.erase(0, prefix.size());
  return text;
}

template <typename F>
bool Resolve(void* handle, const char* name, F& out) {
  out = reinterpret_cast<F>(dlsym(handle, name));
  return out != nullptr;
}

Result<CameraModuleFunctions> LoadFrom(const std::string& path, bool from_env) {
  dlerror();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const std::string why = DlError(path);
    // A missing or mismatched libcamera is the usual reason (a module built on another system).
    std::string fix = kRebuildHint;
    if (why.find("libcamera") == std::string::npos) {
      fix = (from_env ? "point FS_CAMERA_MODULE at a built fs_camera_libcamera.so, or "
                      : "reinstall the fingersight libcamera module, or ") +
            fix;
    }
    return Status::FailedPrecondition("cannot load libcamera camera module " + path + ": " + why +
                                      " (" + fix + ")");
  }
  CameraModuleFunctions f;
  const char* missing = nullptr;
  if (!Resolve(handle, "fs_camera_module_abi", f.abi)) {
    missing = "fs_camera_module_abi";
  } else if (f.abi() != kCameraModuleAbi) {
    const int abi = f.abi();
    dlclose(handle);
    return Status::FailedPrecondition("libcamera camera module " + path + " has ABI " +
                                      std::to_string(abi) + ", this fingersight needs ABI " +
                                      std::to_string(kCameraModuleAbi) +
                                      " (rebuild the module from the same source as fingersight)");
  } else if (!Resolve(handle, "fs_camera_module_layout", f.layout)) {
    missing = "fs_camera_module_layout";
  } else if (f.layout() != kCameraModuleLayout) {
    dlclose(handle);
    return Status::FailedPrecondition(
        "libcamera camera module " + path +
        " was built with other type layouts than this fingersight (rebuild the "
        "module from the same source as fingersight)");
  } else if (!Resolve(handle, "fs_camera_module_open", f.open)) {
    missing = "fs_camera_module_open";
  } else if (!Resolve(handle, "fs_camera_module_close", f.close)) {
    missing = "fs_camera_module_close";
  } else if (!Resolve(handle, "fs_camera_module_list", f.list)) {
    missing = "fs_camera_module_list";
  }
  if (missing != nullptr) {
    dlclose(handle);
    return Status::FailedPrecondition(
        path + " is not a fingersight camera module: it has no " + missing +
        " (point FS_CAMERA_MODULE at fs_camera_libcamera.so, or unset it)");
  }
  return f;  // the handle stays open for the life of the process
}

}  // namespace

Result<const LibcameraModule*> LoadLibcameraModule() {
  FS_TRY_ASSIGN(const ModuleFile file, FindModule());

  // Loaded modules live until exit: a source may still be open while statics are destroyed.
  static std::mutex& mutex = *new std::mutex;
  static std::vector<LibcameraModule*>& loaded = *new std::vector<LibcameraModule*>;
  std::lock_guard<std::mutex> lock(mutex);
  std::error_code ec;
  for (const LibcameraModule* module : loaded) {
    if (std::filesystem::equivalent(module->path, file.path, ec)) return module;
  }
  FS_TRY_ASSIGN(const CameraModuleFunctions functions, LoadFrom(file.path, file.from_env));
  loaded.push_back(new LibcameraModule{file.path, functions});
  return static_cast<const LibcameraModule*>(loaded.back());
}

LibcameraSource::LibcameraSource(const LibcameraModule& module, CameraModuleSource* source)
    : module_(module), source_(source) {}

LibcameraSource::~LibcameraSource() { module_.functions.close(source_); }

Result<std::unique_ptr<LibcameraSource>> OpenLibcameraSource(const CameraOptions& options) {
  FS_TRY_ASSIGN(const LibcameraModule* module, LoadLibcameraModule());
  char error[kErrorSize] = {};
  CameraModuleSource* source = module->functions.open(&options, error, sizeof(error));
  if (source == nullptr) {
    return Status::Unavailable(
        error[0] != '\0' ? error : "libcamera camera did not open (no reason given)");
  }
  return std::make_unique<LibcameraSource>(*module, source);
}

Result<std::unique_ptr<FrameSource>> OpenLibcameraFrameSource(const CameraOptions& options) {
  FS_TRY_ASSIGN(std::unique_ptr<FrameSource> source, OpenLibcameraSource(options));
  return source;
}

Result<std::vector<CameraDescription>> ListLibcameraCameras() {
  FS_TRY_ASSIGN(const LibcameraModule* module, LoadLibcameraModule());
  std::vector<CameraDescription> cameras(kMaxListedCameras);
  char error[kErrorSize] = {};
  const int n = module->functions.list(cameras.data(), kMaxListedCameras, error, sizeof(error));
  if (n < 0) {
    return Status::Unavailable(
        error[0] != '\0' ? error : "libcamera did not list cameras (no reason given)");
  }
  cameras.resize(static_cast<size_t>(std::min(n, kMaxListedCameras)));
  return cameras;
}

}  // namespace fs::drivers
