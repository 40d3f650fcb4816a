// The camera.* controls on a V4L2 camera (private to v4l2_source.cc): auto exposure, exposure,
// auto gain, gain, auto white balance, white balance temperature, auto focus and focus, each
// through VIDIOC_QUERYCTRL / S_CTRL / G_CTRL and only where the device offers it (not disabled).
//
// Apply() runs at open: `auto` turns the automatics on, `fixed` turns them off and writes the
// values, `lock` turns them on and arms a lock. Read() calls OnFrame() with each frame's number;
// once settle_ms of frames have gone by, the lock reads what the automatics chose (G_CTRL, which
// returns the automatic's value while it runs), turns them off and writes those values back, so
// the picture stops changing where it is. Everything a control was set to is read back and said
// in Notes(); nothing here allocates after Apply() or logs.
#pragma once

#include <cstdint>
#include <string>

#include "fs/drivers/frame_source.h"

namespace fs::drivers {

class V4l2Controls {
 public:
  // At open, after the format and rate: applies `wanted` on fd. fps sets how many frames the
  // lock waits.
  void Apply(int fd, const CameraControls& wanted, double fps);
  // From Read(), every frame; does the lock's ioctls once, on the frame that ends the settling.
  void OnFrame(int fd, uint64_t frame_number) {
    if (!locked_ && lock_wanted() && frame_number >= lock_at_frame_) Lock(fd);
  }
  // What Apply() did, and the lock's outcome when it has happened; with the device's fd, also
  // what the locked controls read now.
  std::string Notes(int fd = -1) const;
  bool locked() const { return locked_; }
  // The camera.* controls the device can set, for list-cameras: "exposure gain white_balance
  // focus", or "none".
  static std::string Offered(int fd);

  // Results of the lock (0 when the control was not offered or not locked).
  int32_t locked_exposure() const { return locked_exposure_; }
  int32_t locked_gain() const { return locked_gain_; }
  int32_t locked_wb_kelvin() const { return locked_wb_kelvin_; }

 private:
  bool lock_wanted() const { return lock_exposure_ || lock_wb_; }
  void Lock(int fd);
  void ApplyExposure(int fd, const CameraControls& wanted);
  void ApplyWhiteBalance(int fd, const CameraControls& wanted);
  void ApplyFocus(int fd, const CameraControls& wanted);

  std::string notes_;
  bool lock_exposure_ = false;
  bool lock_wb_ = false;
  bool has_auto_exposure_ = false;  // which automatics the lock turns off
  bool has_auto_gain_ = false;
  bool locked_ = false;
  uint64_t lock_at_frame_ = 0;
  int lock_failures_ = 0;
  int32_t locked_exposure_ = 0;
  int32_t locked_gain_ = 0;
  int32_t locked_wb_kelvin_ = 0;
};

}  // namespace fs::drivers
