#include "libcamera_controls.h"

#include <libcamera/control_ids.h>
#include <libcamera/version.h>

#include <cstdio>

// 0.5 replaced AeEnable with ExposureTimeMode and AnalogueGainMode.
#define FS_LIBCAMERA_AT_LEAST(major, minor)   \
  (LIBCAMERA_VERSION_MAJOR > (major) ||       \
   (LIBCAMERA_VERSION_MAJOR == (major) && LIBCAMERA_VERSION_MINOR >= (minor)))

namespace fs::drivers {
namespace {

namespace lc = libcamera;
namespace ctl = libcamera::controls;

bool Offers(const lc::ControlInfoMap& offered, const lc::ControlId& id) {
  return offered.find(&id) != offered.end();
}

void Say(std::string& said, const std::string& what) { said += (said.empty() ? "" : ", ") + what; }

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", v);
  return text;
}

bool OffersExposureAutomatic(const lc::ControlInfoMap& offered) {
#if FS_LIBCAMERA_AT_LEAST(0, 5)
  return Offers(offered, ctl::ExposureTimeMode) || Offers(offered, ctl::AnalogueGainMode);
#else
  return Offers(offered, ctl::AeEnable);
#endif
}

// The exposure automatics on (true) or off, in the form this libcamera has.
void SetExposureAutomatic(bool on, const lc::ControlInfoMap& offered, lc::ControlList& into,
                          std::string& said) {
#if FS_LIBCAMERA_AT_LEAST(0, 5)
  if (Offers(offered, ctl::ExposureTimeMode)) {
    into.set(ctl::ExposureTimeMode,
             on ? ctl::ExposureTimeModeAuto : ctl::ExposureTimeModeManual);
    Say(said, std::string("ExposureTimeMode=") + (on ? "Auto" : "Manual"));
  }
  if (Offers(offered, ctl::AnalogueGainMode)) {
    into.set(ctl::AnalogueGainMode,
             on ? ctl::AnalogueGainModeAuto : ctl::AnalogueGainModeManual);
    Say(said, std::string("AnalogueGainMode=") + (on ? "Auto" : "Manual"));
  }
#else
  if (Offers(offered, ctl::AeEnable)) {
    into.set(ctl::AeEnable, on);
    Say(said, std::string("AeEnable=") + (on ? "true" : "false"));
  }
#endif
}

std::string StartExposure(const CameraControls& wanted, const lc::ControlInfoMap& offered,
                          lc::ControlList& start, LibcameraLockPlan& lock) {
  const std::string head = std::string("exposure ") + AutoModeName(wanted.exposure) + ": ";
  const bool time = Offers(offered, ctl::ExposureTime);
  const bool gain = Offers(offered, ctl::AnalogueGain);
  if (!OffersExposureAutomatic(offered) && !time && !gain) {
    return head + "not offered (no AeEnable or ExposureTimeMode, ExposureTime or AnalogueGain)";
  }
  std::string said;
  if (wanted.exposure == AutoMode::kFixed) {
    SetExposureAutomatic(false, offered, start, said);
    if (time && wanted.exposure_us > 0) {
      start.set(ctl::ExposureTime, static_cast<int32_t>(wanted.exposure_us));
      Say(said, "ExposureTime=" + std::to_string(wanted.exposure_us));
    }
    if (gain && wanted.gain > 0) {
      start.set(ctl::AnalogueGain, static_cast<float>(wanted.gain));
      Say(said, "AnalogueGain=" + Number(wanted.gain));
    }
  } else {
    SetExposureAutomatic(true, offered, start, said);
    lock.exposure = wanted.exposure == AutoMode::kLock && OffersExposureAutomatic(offered);
  }
  return head + (said.empty() ? "no automatic to set" : said);
}

std::string StartWhiteBalance(const CameraControls& wanted, const lc::ControlInfoMap& offered,
                              lc::ControlList& start, LibcameraLockPlan& lock) {
  const std::string head = std::string("white_balance ") + AutoModeName(wanted.white_balance) + ": ";
  const bool awb = Offers(offered, ctl::AwbEnable);
  const bool gains = Offers(offered, ctl::ColourGains);
  if (!awb && !gains) return head + "not offered (no AwbEnable or ColourGains)";
  std::string said;
  if (wanted.white_balance == AutoMode::kFixed) {
    if (awb) {
      start.set(ctl::AwbEnable, false);
      Say(said, "AwbEnable=false");
    }
    if (gains && wanted.red_gain > 0 && wanted.blue_gain > 0) {
      const std::array<float, 2> rb = {static_cast<float>(wanted.red_gain),
                                       static_cast<float>(wanted.blue_gain)};
      start.set(ctl::ColourGains, lc::Span<const float, 2>(rb));
      Say(said, "ColourGains=" + Number(rb[0]) + "," + Number(rb[1]));
    }
  } else if (awb) {
    start.set(ctl::AwbEnable, true);
    Say(said, "AwbEnable=true");
    lock.white_balance = wanted.white_balance == AutoMode::kLock;
  }
  return head + (said.empty() ? "no automatic to set" : said);
}

std::string StartFocus(const CameraControls& wanted, const lc::ControlInfoMap& offered,
                       lc::ControlList& start) {
  const bool fixed = wanted.focus == FocusMode::kFixed;
  const std::string head = fixed ? "focus fixed: " : "focus auto: ";
  const bool mode = Offers(offered, ctl::AfMode);
  const bool position = Offers(offered, ctl::LensPosition);
  if (!mode && !position) return head + "not offered (no AfMode or LensPosition: a fixed lens)";
  std::string said;
  if (mode) {
    start.set(ctl::AfMode, fixed ? ctl::AfModeManual : ctl::AfModeContinuous);
    Say(said, fixed ? "AfMode=Manual" : "AfMode=Continuous");
  }
  if (fixed && position) {
    start.set(ctl::LensPosition, static_cast<float>(wanted.focus_dioptres));
    Say(said, "LensPosition=" + Number(wanted.focus_dioptres));
  }
  return head + said;
}

}  // namespace

std::string BuildStartControls(const CameraControls& wanted, const lc::ControlInfoMap& offered,
                               lc::ControlList& start, LibcameraLockPlan& lock) {
  lock = {};
  std::string notes = StartExposure(wanted, offered, start, lock);
  notes += "; " + StartWhiteBalance(wanted, offered, start, lock);
  notes += "; " + StartFocus(wanted, offered, start);
  if (lock.any()) notes += "; lock after " + std::to_string(wanted.settle_ms) + " ms";
  return notes;
}

LibcameraHeld ReadChosen(const lc::ControlList& metadata, const LibcameraLockPlan& lock) {
  LibcameraHeld held;
  if (lock.exposure) {
    held.exposure_us = metadata.get(ctl::ExposureTime);
    held.gain = metadata.get(ctl::AnalogueGain);
  }
  if (lock.white_balance) {
    const auto gains = metadata.get(ctl::ColourGains);
    if (gains) held.colour_gains = std::array<float, 2>{(*gains)[0], (*gains)[1]};
  }
  return held;
}

void SetHeld(const LibcameraHeld& held, const LibcameraLockPlan& lock,
             const lc::ControlInfoMap& offered, lc::ControlList& into) {
  std::string unused;
  if (lock.exposure) {
    SetExposureAutomatic(false, offered, into, unused);
    if (held.exposure_us && Offers(offered, ctl::ExposureTime)) {
      into.set(ctl::ExposureTime, *held.exposure_us);
    }
    if (held.gain && Offers(offered, ctl::AnalogueGain)) into.set(ctl::AnalogueGain, *held.gain);
  }
  if (lock.white_balance) {
    if (Offers(offered, ctl::AwbEnable)) into.set(ctl::AwbEnable, false);
    if (held.colour_gains && Offers(offered, ctl::ColourGains)) {
      into.set(ctl::ColourGains, lc::Span<const float, 2>(*held.colour_gains));
    }
  }
}

std::string DescribeHeld(const LibcameraHeld& held) {
  std::string said;
  if (held.exposure_us) Say(said, "ExposureTime=" + std::to_string(*held.exposure_us));
  if (held.gain) Say(said, "AnalogueGain=" + Number(*held.gain));
  if (held.colour_gains) {
    Say(said, "ColourGains=" + Number((*held.colour_gains)[0]) + "," +
                  Number((*held.colour_gains)[1]));
  }
  return "locked: " + (said.empty() ? std::string("automatics off (no values in the metadata)")
                                    : said);
}

std::string OfferedControls(const lc::ControlInfoMap& offered) {
  std::string can;
  const auto add = [&can](const char* what) { can += (can.empty() ? "" : " ") + std::string(what); };
  if (OffersExposureAutomatic(offered) || Offers(offered, ctl::ExposureTime)) add("exposure");
  if (Offers(offered, ctl::AnalogueGain)) add("gain");
  if (Offers(offered, ctl::AwbEnable) || Offers(offered, ctl::ColourGains)) add("white_balance");
  if (Offers(offered, ctl::AfMode) || Offers(offered, ctl::LensPosition)) add("focus");
  if (Offers(offered, ctl::FrameDurationLimits)) add("frame_rate");
  return can.empty() ? "none" : can;
}

}  // namespace fs::drivers
