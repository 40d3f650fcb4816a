// The host side of the libcamera camera module: finds fs_camera_libcamera.so, loads it with
// dlopen() and wraps what it opens. fingersight itself never links libcamera (see
// libcamera_module.h for why).
//
// Where the module is looked for, first match wins:
//   1. $FS_CAMERA_MODULE, a full path to the module (nothing else is tried when it is set);
//   2. <dir of the running executable>/../lib/fingersight/fs_camera_libcamera.so (installed);
//   3. <dir of the running executable>/fs_camera_libcamera.so;
//   4. FS_CAMERA_MODULE_DIR/fs_camera_libcamera.so, the build tree it was built in.
// A module that loads is kept loaded for the life of the process (libcamera does not expect to
// be unloaded); one that fails is unloaded again.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/frame_source.h"
#include "fs/drivers/libcamera_module.h"

namespace fs::drivers {

struct LibcameraModule {
  std::string path;  // the file that was loaded
  CameraModuleFunctions functions;
};

// Finds and loads the module (or returns the one already loaded from the same path) and checks
// its ABI. The module lives until the process exits. Errors name the module path and the fix:
// no module file (kNotFound), or one that does not load, lacks the entry points or was built for
// another ABI or type layout (kFailedPrecondition). Thread-safe.
Result<const LibcameraModule*> LoadLibcameraModule();

// A camera opened by the module. Forwards to it; closing it (destroying) closes the camera.
class LibcameraSource final : public FrameSource {
 public:
  LibcameraSource(const LibcameraModule& module, CameraModuleSource* source);
  ~LibcameraSource() override;
  LibcameraSource(const LibcameraSource&) = delete;
  LibcameraSource& operator=(const LibcameraSource&) = delete;

  const SourceInfo& info() const override { return source_->info(); }
  ReadResult Read(Frame& frame) override { return source_->Read(frame); }
  const std::string& last_error() const override { return source_->last_error(); }
  Status Restart() override { return source_->Restart(); }
  std::string ControlsReport() const override { return source_->ControlsReport(); }

  // Frames the camera completed that the loop never saw (see CameraModuleSource::dropped()).
  uint64_t dropped() const { return source_->dropped(); }
  const std::string& module_path() const { return module_.path; }

 private:
  const LibcameraModule& module_;
  CameraModuleSource* source_;
};

// Loads the module and opens the camera options.device names ("" or "0": the first; a number:
// that index; otherwise a libcamera camera id). Errors name the module or the camera and the fix:
// the module's as for LoadLibcameraModule(); every error the module reports (no camera, a size
// it does not take, busy, ...) is kUnavailable, since the module hands over a message only.
// Call from any thread; use the source from one thread at a time.
Result<std::unique_ptr<LibcameraSource>> OpenLibcameraSource(const CameraOptions& options);
// The same, as the FrameSource the loop takes.
Result<std::unique_ptr<FrameSource>> OpenLibcameraFrameSource(const CameraOptions& options);

// The cameras libcamera sees (backend "libcamera"). An error means the module did not load or
// libcamera did not start (kUnavailable); no camera is not an error.
Result<std::vector<CameraDescription>> ListLibcameraCameras();

}  // namespace fs::drivers
