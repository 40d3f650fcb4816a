// The ABI between fingersight and its libcamera camera module, fs_camera_libcamera.so.
//
// Why a module: libcamera's soname changes with every minor release (Debian 12 ships
// libcamera.so.0.0.3, Raspberry Pi OS libcamera.so.0.5 and later), so a binary linked against
// one does not load on the other. The main binary links no libcamera; it dlopen()s this module
// (see libcamera_loader.h), which can be rebuilt on the board against the board's libcamera-dev
// while the rest of the package stays as it is.
//
// Module and host are built from the same source with the same compiler and libstdc++, so C++
// types cross the boundary by pointer. Bump kCameraModuleAbi whenever this file, FrameSource,
// Frame, SourceInfo, CameraOptions or CameraDescription change; kCameraModuleLayout catches a
// forgotten bump when a field is added.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "fs/drivers/frame_source.h"

namespace fs::drivers {

inline constexpr int kCameraModuleAbi = 2;  // 2: camera controls (CameraControls)
inline constexpr const char* kCameraModuleFileName = "fs_camera_libcamera.so";

// Sizes of the types that cross the boundary, folded into one number.
inline constexpr uint32_t kCameraModuleLayout = static_cast<uint32_t>(
    (((((sizeof(Frame) * 131 + sizeof(SourceInfo)) * 131 + sizeof(CameraOptions)) * 131 +
       sizeof(CameraDescription)) *
          131 +
      sizeof(std::string)) *
         131 +
     sizeof(CameraControls)) &
    0xffffffffu);

// What the module hands out: a FrameSource plus the counters only a live camera has.
class CameraModuleSource : public FrameSource {
 public:
  // Completed frames that were never handed to Read(): superseded by a newer frame before the
  // loop asked (the source keeps only the newest), or marked as errors by the camera.
  virtual uint64_t dropped() const = 0;
};

}  // namespace fs::drivers

extern "C" {

// Returns kCameraModuleAbi as the module was built.
int fs_camera_module_abi();
// Returns kCameraModuleLayout as the module was built.
uint32_t fs_camera_module_layout();

// Opens and starts a camera. On failure returns nullptr and writes a one-line message (naming
// the camera and the fix) into error, truncated to error_size - 1 characters.
// Call from any thread; the source's Read() and Restart() from one thread at a time.
fs::drivers::CameraModuleSource* fs_camera_module_open(const fs::drivers::CameraOptions* options,
                                                       char* error, size_t error_size);

// Stops the camera and frees everything open() took. nullptr is a no-op.
void fs_camera_module_close(fs::drivers::CameraModuleSource* source);

// Writes up to capacity cameras into out and returns how many the system has (which may be more
// than capacity); on failure returns -1 and writes a one-line message into error.
int fs_camera_module_list(fs::drivers::CameraDescription* out, int capacity, char* error,
                          size_t error_size);

}  // extern "C"

namespace fs::drivers {

// The module's entry points as the loader resolves them.
struct CameraModuleFunctions {
  decltype(&fs_camera_module_abi) abi = nullptr;
  decltype(&fs_camera_module_layout) layout = nullptr;
  decltype(&fs_camera_module_open) open = nullptr;
  decltype(&fs_camera_module_close) close = nullptr;
  decltype(&fs_camera_module_list) list = nullptr;
};

}  // namespace fs::drivers
