#include "v4l2_controls.h"

#include <linux/videodev2.h>
#include <sys/ioctl.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <optional>

#include "v4l2_ioctl.h"

namespace fs::drivers {
namespace {

// The names v4l2-ctl prints, so a note can be checked against `v4l2-ctl -l`.
struct Id {
  uint32_t id;
  const char* name;
};
constexpr Id kAutoExposure = {V4L2_CID_EXPOSURE_AUTO, "auto_exposure"};
constexpr Id kExposure = {V4L2_CID_EXPOSURE_ABSOLUTE, "exposure_time_absolute"};
constexpr Id kAutoGain = {V4L2_CID_AUTOGAIN, "gain_automatic"};
constexpr Id kGain = {V4L2_CID_GAIN, "gain"};
constexpr Id kAutoWb = {V4L2_CID_AUTO_WHITE_BALANCE, "white_balance_automatic"};
constexpr Id kWbTemperature = {V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white_balance_temperature"};
constexpr Id kAutoFocus = {V4L2_CID_FOCUS_AUTO, "focus_automatic_continuous"};
constexpr Id kFocus = {V4L2_CID_FOCUS_ABSOLUTE, "focus_absolute"};

// The control's range when the device has it and it is not disabled.
std::optional<v4l2_queryctrl> Query(int fd, const Id& c) {
  v4l2_queryctrl q{};
  q.id = c.id;
  if (Xioctl(fd, VIDIOC_QUERYCTRL, &q) < 0) return std::nullopt;
  if ((q.flags & V4L2_CTRL_FLAG_DISABLED) != 0) return std::nullopt;
  return q;
}

std::optional<int32_t> Get(int fd, const Id& c) {
  v4l2_control ctrl{};
  ctrl.id = c.id;
  if (Xioctl(fd, VIDIOC_G_CTRL, &ctrl) < 0) return std::nullopt;
  return ctrl.value;
}

// Into the control's range, on its step.
int32_t Clamp(const v4l2_queryctrl& q, int64_t v) {
  v = std::clamp<int64_t>(v, q.minimum, q.maximum);
  if (q.step > 1) v = q.minimum + (v - q.minimum + q.step / 2) / q.step * q.step;
  return static_cast<int32_t>(std::min<int64_t>(v, q.maximum));
}

bool MenuHas(int fd, const v4l2_queryctrl& q, int index) {
  if (index < q.minimum || index > q.maximum) return false;
  v4l2_querymenu m{};
  m.id = q.id;
  m.index = static_cast<uint32_t>(index);
  return Xioctl(fd, VIDIOC_QUERYMENU, &m) == 0;
}

// S_CTRL, then G_CTRL: "name=value", with what the device reads back when it differs, or the
// error. Returns whether the device took it.
// S_CTRL alone: the lock's, on the frame path (no strings).
bool SetQuiet(int fd, const Id& c, int32_t value) {
  v4l2_control ctrl{};
  ctrl.id = c.id;
  ctrl.value = value;
  return Xioctl(fd, VIDIOC_S_CTRL, &ctrl) == 0;
}

// S_CTRL, then G_CTRL: "name=value", with what the device reads back when it differs, or the
// error. Returns whether the device took it.
bool SetAndSay(int fd, const Id& c, int32_t value, std::string& say) {
  say += std::string(say.empty() ? "" : ", ") + c.name + "=" + std::to_string(value);
  if (!SetQuiet(fd, c, value)) {
    say += " (refused: " + std::string(errno == EACCES ? "read-only" : "error") + ")";
    return false;
  }
  const std::optional<int32_t> back = Get(fd, c);
  if (back && *back != value) say += " (reads " + std::to_string(*back) + ")";
  return true;
}

void Append(std::string& notes, const std::string& line) {
  notes += (notes.empty() ? "" : "; ") + line;
}

}  // namespace

void V4l2Controls::Apply(int fd, const CameraControls& wanted, double fps) {
  *this = V4l2Controls();  // a re-open (replug) settles and locks afresh
  const double frames = std::ceil(std::max(0, wanted.settle_ms) * std::max(fps, 1.0) / 1000.0);
  lock_at_frame_ = static_cast<uint64_t>(std::max(1.0, frames));
  ApplyExposure(fd, wanted);
  ApplyWhiteBalance(fd, wanted);
  ApplyFocus(fd, wanted);
  if (lock_wanted()) {
    Append(notes_, "lock at frame " + std::to_string(lock_at_frame_) + " (" +
                       std::to_string(wanted.settle_ms) + " ms)");
  }
}

void V4l2Controls::ApplyExposure(int fd, const CameraControls& wanted) {
  const auto auto_exposure = Query(fd, kAutoExposure);
  const auto exposure = Query(fd, kExposure);
  const auto auto_gain = Query(fd, kAutoGain);
  const auto gain = Query(fd, kGain);
  std::string say;
  if (!auto_exposure && !exposure && !auto_gain && !gain) {
    Append(notes_, std::string("exposure ") + AutoModeName(wanted.exposure) +
                       ": not offered (no auto_exposure, exposure_time_absolute, "
                       "gain_automatic or gain control)");
    return;
  }
  if (wanted.exposure == AutoMode::kFixed) {
    if (auto_exposure && MenuHas(fd, *auto_exposure, V4L2_EXPOSURE_MANUAL)) {
      SetAndSay(fd, kAutoExposure, V4L2_EXPOSURE_MANUAL, say);
    }
    if (exposure && wanted.exposure_us > 0) {
      SetAndSay(fd, kExposure, Clamp(*exposure, (wanted.exposure_us + 50) / 100), say);
    }
    if (auto_gain) SetAndSay(fd, kAutoGain, 0, say);
    if (gain && wanted.gain > 0) SetAndSay(fd, kGain, Clamp(*gain, std::lround(wanted.gain)), say);
  } else {
    // UVC cameras often offer only manual and aperture priority (auto time, fixed iris).
    if (auto_exposure) {
      if (MenuHas(fd, *auto_exposure, V4L2_EXPOSURE_AUTO)) {
        SetAndSay(fd, kAutoExposure, V4L2_EXPOSURE_AUTO, say);
      } else if (MenuHas(fd, *auto_exposure, V4L2_EXPOSURE_APERTURE_PRIORITY)) {
        SetAndSay(fd, kAutoExposure, V4L2_EXPOSURE_APERTURE_PRIORITY, say);
      }
    }
    if (auto_gain) SetAndSay(fd, kAutoGain, 1, say);
    lock_exposure_ = wanted.exposure == AutoMode::kLock && (auto_exposure || auto_gain);
    has_auto_exposure_ = auto_exposure.has_value();
    has_auto_gain_ = auto_gain.has_value();
  }
  if (say.empty()) say = "no automatic to set";
  Append(notes_, std::string("exposure ") + AutoModeName(wanted.exposure) + ": " + say);
}

void V4l2Controls::ApplyWhiteBalance(int fd, const CameraControls& wanted) {
  const auto auto_wb = Query(fd, kAutoWb);
  const auto temperature = Query(fd, kWbTemperature);
  const std::string head = std::string("white_balance ") + AutoModeName(wanted.white_balance) + ": ";
  if (!auto_wb && !temperature) {
    Append(notes_, head + "not offered (no white_balance_automatic or temperature control)");
    return;
  }
  std::string say;
  if (wanted.white_balance == AutoMode::kFixed) {
    if (auto_wb) SetAndSay(fd, kAutoWb, 0, say);
    if (temperature && wanted.wb_kelvin > 0) {
      SetAndSay(fd, kWbTemperature, Clamp(*temperature, wanted.wb_kelvin), say);
    }
  } else if (auto_wb) {
    SetAndSay(fd, kAutoWb, 1, say);
    lock_wb_ = wanted.white_balance == AutoMode::kLock;
  }
  if (say.empty()) say = "no automatic to set";
  Append(notes_, head + say);
}

void V4l2Controls::ApplyFocus(int fd, const CameraControls& wanted) {
  const auto auto_focus = Query(fd, kAutoFocus);
  const auto focus = Query(fd, kFocus);
  const std::string head = wanted.focus == FocusMode::kAuto ? "focus auto: " : "focus fixed: ";
  if (!auto_focus && !focus) {
    Append(notes_, head + "not offered (a fixed-focus camera)");
    return;
  }
  std::string say;
  if (wanted.focus == FocusMode::kAuto) {
    if (auto_focus) SetAndSay(fd, kAutoFocus, 1, say);
  } else {
    if (auto_focus) SetAndSay(fd, kAutoFocus, 0, say);
    // Dioptres mean nothing to V4L2: focus_absolute is in the driver's own units.
    if (focus && wanted.v4l2_focus >= 0) {
      SetAndSay(fd, kFocus, Clamp(*focus, wanted.v4l2_focus), say);
    }
  }
  if (say.empty()) say = "nothing to set";
  Append(notes_, head + say);
}

void V4l2Controls::Lock(int fd) {
  // G_CTRL of a value an automatic drives returns what the automatic chose (volatile controls).
  if (lock_exposure_) {
    const std::optional<int32_t> exposure = Get(fd, kExposure);
    const std::optional<int32_t> gain = Get(fd, kGain);
    if (has_auto_exposure_ && !SetQuiet(fd, kAutoExposure, V4L2_EXPOSURE_MANUAL)) {
      ++lock_failures_;
    }
    if (exposure) {
      if (SetQuiet(fd, kExposure, *exposure)) locked_exposure_ = *exposure;
    }
    if (has_auto_gain_ && !SetQuiet(fd, kAutoGain, 0)) ++lock_failures_;
    if (gain) {
      if (SetQuiet(fd, kGain, *gain)) locked_gain_ = *gain;
    }
  }
  if (lock_wb_) {
    const std::optional<int32_t> kelvin = Get(fd, kWbTemperature);
    if (!SetQuiet(fd, kAutoWb, 0)) ++lock_failures_;
    if (kelvin) {
      if (SetQuiet(fd, kWbTemperature, *kelvin)) locked_wb_kelvin_ = *kelvin;
    }
  }
  locked_ = true;
}

std::string V4l2Controls::Notes(int fd) const {
  std::string notes = notes_;
  if (!locked_) return notes;
  std::string held;
  if (lock_exposure_) {
    held += locked_exposure_ != 0 ? "exposure_time_absolute=" + std::to_string(locked_exposure_)
                                  : "exposure automatics off";
    if (locked_gain_ != 0) held += ", gain=" + std::to_string(locked_gain_);
  }
  if (lock_wb_) {
    held += std::string(held.empty() ? "" : ", ") +
            (locked_wb_kelvin_ != 0
                 ? "white_balance_temperature=" + std::to_string(locked_wb_kelvin_)
                 : "white balance automatic off");
  }
  Append(notes, "locked: " + held +
                    (lock_failures_ > 0
                         ? " (" + std::to_string(lock_failures_) + " automatics refused to stop)"
                         : ""));
  if (fd < 0) return notes;
  // What the device says now, so a report shows the lock held (or that something undid it).
  std::string now;
  const auto read = [&](const Id& c) {
    if (const std::optional<int32_t> v = Get(fd, c)) {
      now += std::string(now.empty() ? "" : ", ") + c.name + "=" + std::to_string(*v);
    }
  };
  if (lock_exposure_) {
    if (has_auto_exposure_) read(kAutoExposure);
    read(kExposure);
    if (has_auto_gain_) read(kAutoGain);
    read(kGain);
  }
  if (lock_wb_) {
    read(kAutoWb);
    read(kWbTemperature);
  }
  Append(notes, "now: " + (now.empty() ? std::string("nothing reads back") : now));
  return notes;
}

std::string V4l2Controls::Offered(int fd) {
  std::string can;
  const auto add = [&can](const char* what) { can += (can.empty() ? "" : " ") + std::string(what); };
  if (Query(fd, kAutoExposure) || Query(fd, kExposure)) add("exposure");
  if (Query(fd, kAutoGain) || Query(fd, kGain)) add("gain");
  if (Query(fd, kAutoWb) || Query(fd, kWbTemperature)) add("white_balance");
  if (Query(fd, kAutoFocus) || Query(fd, kFocus)) add("focus");
  return can.empty() ? "none" : can;
}

}  // namespace fs::drivers
