#include "fs/firmware/config.h"

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#define TOML_EXCEPTIONS 0   // errors as values, like the rest of the runtime
#define TOML_HEADER_ONLY 1  // the shared library is built with exceptions (other ABI)
#include <toml++/toml.h>

namespace fs::firmware {
namespace {

// A key binds a name to a field through a setter that checks the range, and a getter that
// writes the field as the setter reads it (so every value round-trips through --set).
struct Binding {
  KeyInfo info;
  std::function<Status(Config&, std::string_view)> set;
  std::function<std::string(const Config&)> get;
};

// The accessors take a Config& (they also set); a getter only reads through them.
template <class Access>
auto& Read(const Access& access, const Config& c) {
  return access(const_cast<Config&>(c));
}

std::string NumberText(double v) {
  char text[64];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, v);  // shortest round trip
  return ec == std::errc() ? std::string(text, end) : std::to_string(v);
}

bool ParseInt(std::string_view text, long long& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

bool ParseNumber(std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

// Integer keys (int and uint8_t fields) with an inclusive range; `odd` for kernel sizes (with
// lo = 0, 0 is "off" and allowed too).
template <class Access>
Binding IntKey(std::string_view key, long long lo, long long hi, std::string_view help,
               Access access, bool odd = false) {
  return {{key, "int", help}, [=](Config& c, std::string_view text) -> Status {
            long long v = 0;
            if (!ParseInt(text, v)) {
              return Status::InvalidArgument(std::string(key) + ": '" + std::string(text) +
                                             "' is not an integer (give a whole number, " +
                                             std::to_string(lo) + ".." + std::to_string(hi) + ")");
            }
            if (v < lo || v > hi || (odd && v % 2 == 0 && !(lo == 0 && v == 0))) {
              return Status::OutOfRange(std::string(key) + ": " + std::string(text) +
                                        " is out of range (" + (odd ? "odd, " : "") +
                                        std::to_string(lo) + ".." + std::to_string(hi) + ")");
            }
            auto& field = access(c);
            field = static_cast<std::remove_reference_t<decltype(field)>>(v);
            return {};
          },
          [=](const Config& c) {
            return std::to_string(static_cast<long long>(Read(access, c)));
          }};
}

template <class Access>
Binding NumberKey(std::string_view key, double lo, double hi, std::string_view help,
                  Access access) {
  return {{key, "number", help}, [=](Config& c, std::string_view text) -> Status {
            double v = 0;
            if (!ParseNumber(text, v)) {
              return Status::InvalidArgument(std::string(key) + ": '" + std::string(text) +
                                             "' is not a number (give one like 1.5)");
            }
            if (v < lo || v > hi) {
              char range[64];
              std::snprintf(range, sizeof range, "%g..%g", lo, hi);
              return Status::OutOfRange(std::string(key) + ": " + std::string(text) +
                                        " is out of range (" + range + ")");
            }
            access(c) = v;
            return {};
          },
          [=](const Config& c) { return NumberText(Read(access, c)); }};
}

// A key with named values, e.g. "right|left".
template <class T, class Access>
Binding ChoiceKey(std::string_view key, std::string_view type, std::string_view help, Access access,
                  std::initializer_list<std::pair<const char*, T>> choices) {
  std::vector<std::pair<std::string_view, T>> options(choices.begin(), choices.end());
  return {{key, type, help}, [=](Config& c, std::string_view text) -> Status {
            for (const auto& [name, value] : options) {
              if (name == text) {
                access(c) = value;
                return {};
              }
            }
            return Status::InvalidArgument(std::string(key) + ": '" + std::string(text) +
                                           "' is not one of " + std::string(type));
          },
          [=](const Config& c) {
            for (const auto& [name, value] : options) {
              if (value == Read(access, c)) return std::string(name);
            }
            return std::string("?");
          }};
}

// A key that is true or false.
template <class Access>
Binding BoolKey(std::string_view key, std::string_view help, Access access) {
  return ChoiceKey<bool>(key, "true|false", help, access, {{"true", true}, {"false", false}});
}

Binding StringKey(std::string_view key, std::string_view help,
                  std::function<std::string&(Config&)> access) {
  return {{key, "string", help}, [=](Config& c, std::string_view text) -> Status {
            if (text.find('\n') != std::string_view::npos) {
              return Status::InvalidArgument(std::string(key) + ": must be one line");
            }
            access(c) = std::string(text);
            return {};
          },
          [=](const Config& c) { return Read(access, c); }};
}

// Four comma-separated values in ring order (up, right, down, left).
template <class T, class Parse>
Binding FourKey(std::string_view key, std::string_view type, std::string_view help,
                std::function<std::array<T, 4>&(Config&)> access, Parse parse) {
  return {{key, type, help}, [=](Config& c, std::string_view text) -> Status {
            std::array<T, 4> values{};
            size_t at = 0;
            for (int i = 0; i < 4; ++i) {
              const size_t comma = text.find(',', at);
              const bool last = i == 3;
              if (last != (comma == std::string_view::npos)) {
                return Status::InvalidArgument(
                    std::string(key) + ": expected 4 values (up, right, down, left), got '" +
                    std::string(text) + "'");
              }
              std::string_view item = text.substr(at, last ? std::string_view::npos : comma - at);
              while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
              while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
              if (Status e = parse(item, values[static_cast<size_t>(i)]); !e.ok()) {
                return e.WithPrefix(std::string(key) + ": ");
              }
              at = comma + 1;
            }
            access(c) = values;
            return {};
          },
          [=](const Config& c) {
            std::string text;
            for (const T& v : Read(access, c)) {
              if (!text.empty()) text += ",";
              if constexpr (std::is_same_v<T, bool>) {
                text += v ? "true" : "false";
              } else {
                text += std::to_string(v);
              }
            }
            return text;
          }};
}

Status ParsePin(std::string_view item, int& out) {
  long long v = 0;
  if (!ParseInt(item, v)) {
    return Status::InvalidArgument("'" + std::string(item) + "' is not a line offset");
  }
  if (v < 0 || v > 511) return Status::OutOfRange(std::string(item) + " is out of range (0..511)");
  out = static_cast<int>(v);
  return {};
}

Status ParseBool(std::string_view item, bool& out) {
  if (item == "true") {
    out = true;
  } else if (item == "false") {
    out = false;
  } else {
    return Status::InvalidArgument("'" + std::string(item) + "' is not true or false");
  }
  return {};
}

#define FS_FIELD(expr) \
  [](Config & c) -> auto& { return c.expr; }

const std::vector<Binding>& Bindings() {
  static const std::vector<Binding> bindings = {
      IntKey("tool.n", 1, vision::MeanWindow::kMaxN, "frames in the mean window",
             FS_FIELD(vision.tool.n)),
      IntKey("tool.h", 0, 255, "stationary threshold |I - M| <= h", FS_FIELD(vision.tool.h)),
      IntKey("tool.k", 1, vision::Morphology::kMaxK, "opening square size", FS_FIELD(vision.tool.k),
             /*odd=*/true),
      ChoiceKey<Hand>("tool.hand", "right|left",
                      "hand holding the tool (tip = farthest from its corner)",
                      FS_FIELD(vision.tool.hand), {{"right", Hand::kRight}, {"left", Hand::kLeft}}),
      ChoiceKey<Entry>("tool.entry", "corner|bottom",
                       "where the tool enters the view: the hand's bottom corner or bottom centre",
                       FS_FIELD(vision.tool.entry),
                       {{"corner", Entry::kCorner}, {"bottom", Entry::kBottom}}),
      IntKey("tool.block", vision::ToolParams::kMinBlock, vision::ToolParams::kMaxBlock,
             "motion-test tile size (px at 640x480, rounded to 8)", FS_FIELD(vision.tool.block)),
      NumberKey("tool.min_moving_blocks", 0.0, 1.0, "fraction of tiles that must move",
                FS_FIELD(vision.tool.min_moving_blocks)),
      NumberKey("tool.max_blob_fraction", 0.01, 1.0, "largest believable blob, share of frame",
                FS_FIELD(vision.tool.max_blob_fraction)),
      IntKey("tool.min_blob_area", 0, 1 << 20, "smallest believable blob (px at 640x480)",
             FS_FIELD(vision.tool.min_blob_area)),
      IntKey("tool.jump_px", 1, 2000, "tip jump rejected beyond this distance from the median",
             FS_FIELD(vision.tool.jump_px)),
      IntKey("tool.history", 1, vision::ToolParams::kMaxHistory, "raw tips in the jump median",
             FS_FIELD(vision.tool.history)),
      IntKey("tool.hold_ms", 0, 60000, "how long an unreliable frame keeps the last tip",
             FS_FIELD(vision.tool.hold_ms)),
      NumberKey("tool.min_tip_persist", 0.0, 1.0,
                "share of the tip's outline that must stay put over tool.edge_frames (0: off)",
                FS_FIELD(vision.tool.min_tip_persist)),
      IntKey("tool.confirm_frames", 1, vision::ToolParams::kMaxHistory,
             "believable frames in one place before a tip is reported (1: at once)",
             FS_FIELD(vision.tool.confirm_frames)),
      BoolKey("tool.hold_still", "a still background does not age the held tip",
              FS_FIELD(vision.tool.hold_still)),
      BoolKey("tool.keep_surer",
              "a held tip is not replaced by a far one that is less sure of itself",
              FS_FIELD(vision.tool.keep_surer)),
      BoolKey("tool.anchored",
              "tool blob must touch the hand side of the frame (false: largest blob)",
              FS_FIELD(vision.tool.anchored)),
      IntKey("tool.merge_gap_px", 0, vision::ToolParams::kMaxMergeGapPx,
             "join blobs beyond the tip across this gap (0: off)",
             FS_FIELD(vision.tool.merge_gap_px)),
      IntKey("tool.merge_min_area", 0, 1 << 20, "smallest blob worth joining (px at 640x480)",
             FS_FIELD(vision.tool.merge_min_area)),
      IntKey("tool.thin_k", 0, vision::Morphology::kMaxK,
             "opening for thin parts (tines) of persistently still pixels, odd (0: off)",
             FS_FIELD(vision.tool.thin_k), /*odd=*/true),
      BoolKey("tool.support", "blob only where the tool has been for ~2 s of moving frames",
              FS_FIELD(vision.tool.support)),
      NumberKey("tool.min_edge_support", 0, 1,
                "share of the blob's outline that must be an edge of the frame (0: off)",
                FS_FIELD(vision.tool.min_edge_support)),
      NumberKey("tool.min_tip_support", 0, 1,
                "or this share of the outline near the tip must be an edge (0: off)",
                FS_FIELD(vision.tool.min_tip_support)),
      IntKey("tool.tip_radius_px", 1, vision::ToolParams::kMaxTipRadiusPx, "how near the tip min_tip_support looks (px at 640x480)",
             FS_FIELD(vision.tool.tip_radius_px)),
      IntKey("tool.edge_step", 1, 255, "luma step that counts as an edge",
             FS_FIELD(vision.tool.edge_step)),
      NumberKey("tool.min_confidence", 0, 1,
                "a tip below this confidence is no tip (held tips fade over hold_ms)",
                FS_FIELD(vision.tool.min_confidence)),
      BoolKey("tool.exposure", "divide out the camera's exposure changes before the mean window",
              FS_FIELD(vision.tool.exposure)),
      BoolKey("tool.edge_persist",
              "edges that stay put over edge_frames frames are the tool's outline",
              FS_FIELD(vision.tool.edge_persist)),
      NumberKey("tool.edge_max_fraction", 0, 1,
                "persistent edges over more of the frame than this are not the tool's",
                FS_FIELD(vision.tool.edge_max_fraction)),
      IntKey("tool.edge_frames", 1, vision::ToolParams::kMaxPersist,
             "frames an edge must stay put to count as the tool's outline",
             FS_FIELD(vision.tool.edge_frames)),
      IntKey("tool.persist_frames", 1, vision::ToolParams::kMaxPersist,
             "frames a pixel must stay still to count as a thin part",
             FS_FIELD(vision.tool.persist_frames)),
      IntKey("tool.tine_px", 0, vision::ToolParams::kMaxTinePx,
             "walk this far past the tip along tines the mask lost (px at 640x480, 0: off)",
             FS_FIELD(vision.tool.tine_px)),
      IntKey("tool.tine_h", 0, 255, "how near the mean a tine's pixels stay (the walk's h)",
             FS_FIELD(vision.tool.tine_h)),
      IntKey("target.y_min", 0, 255, "target colour: lowest luma", FS_FIELD(vision.target.y_min)),
      IntKey("target.y_max", 0, 255, "target colour: highest luma", FS_FIELD(vision.target.y_max)),
      IntKey("target.u_min", 0, 255, "target colour: lowest U (Cb)", FS_FIELD(vision.target.u_min)),
      IntKey("target.u_max", 0, 255, "target colour: highest U (Cb)",
             FS_FIELD(vision.target.u_max)),
      IntKey("target.v_min", 0, 255, "target colour: lowest V (Cr)", FS_FIELD(vision.target.v_min)),
      IntKey("target.v_max", 0, 255, "target colour: highest V (Cr)",
             FS_FIELD(vision.target.v_max)),
      IntKey("target.min_area", 0, 1 << 20, "smallest target (px at 640x480)",
             FS_FIELD(vision.target.min_area)),
      IntKey("target.acquire_area", 0, 1 << 20,
             "smallest red group taken as a new target (px at 640x480); smaller ones only followed",
             FS_FIELD(vision.target.acquire_area)),
      IntKey("target.group_px", 0, vision::TargetParams::kMaxGroupPx,
             "red pieces this close are one target (px at 640x480)",
             FS_FIELD(vision.target.group_px)),
      IntKey("target.max_area", 0, 1 << 20,
             "largest target: bigger red is a napkin or plate (0: off)",
             FS_FIELD(vision.target.max_area)),
      IntKey("target.acquire_max_area", 0, 1 << 20,
             "largest red group taken as a new target (px at 640x480); bigger ones only followed "
             "(0: max_area)",
             FS_FIELD(vision.target.acquire_max_area)),
      IntKey("target.acquire_margin_px", 0, 320,
             "a red group this close to the frame's edge is not taken as a new target, only "
             "followed (px at 640x480; 0: off)",
             FS_FIELD(vision.target.acquire_margin_px)),
      IntKey("target.lost_wait_frames", 0, vision::TargetParams::kTrackFrames,
             "no new target is taken for this many frames after the followed one was last seen "
             "(0: off)",
             FS_FIELD(vision.target.lost_wait_frames)),
      IntKey("target.held_frames", 0, vision::TargetParams::kMaxHeldFrames,
             "held red kept its outline this many frames (0: the opened mask alone)",
             FS_FIELD(vision.target.held_frames)),
      NumberKey("target.min_held_outline", 0, 1,
                "share of held red's outline where it was held_frames ago",
                FS_FIELD(vision.target.min_held_outline)),
      BoolKey("target.big_competes",
              "a new target must dominate red over max_area too (it may hold the target)",
              FS_FIELD(vision.target.big_competes)),
      IntKey("target.gate_px", 1, 2000, "a followed target moves at most this far per sighting",
             FS_FIELD(vision.target.gate_px)),
      NumberKey("target.dominance", 0, 1000,
                "largest red thing must be this many times the next, else none (0: all red)",
                FS_FIELD(vision.target.dominance)),
      NumberKey("target.min_fill", 0, 1,
                "a target covers at least this share of its bounding box (0: any shape)",
                FS_FIELD(vision.target.min_fill)),
      NumberKey("target.follow_dominance", 0, 1000,
                "a followed target must be this many times any other red, else none (0: off)",
                FS_FIELD(vision.target.follow_dominance)),
      BoolKey("target.exclude_held",
              "tool mode: red that stays put while the background moves is held",
              FS_FIELD(vision.target.exclude_held)),
      ChoiceKey<Mode>("guidance.mode", "tool|reach",
                      "guide the tool tip, or the finger's aim point", FS_FIELD(guidance.mode),
                      {{"tool", Mode::kTool}, {"reach", Mode::kReach}}),
      IntKey("guidance.on_target_px", 0, 640, "no direction cue inside this radius (px at 640x480)",
             FS_FIELD(guidance.on_target_px)),
      NumberKey("guidance.hysteresis", 1.0, 10.0,
                "the other axis must be this much larger to switch", FS_FIELD(guidance.hysteresis)),
      IntKey("guidance.repeat_ms", 50, 10000,
             "guidance repeats this often while the error persists", FS_FIELD(guidance.repeat_ms)),
      IntKey("guidance.pulse_ms", 20, 250, "pulse duration (the wearer's, from the study)",
             FS_FIELD(guidance.pulse_ms)),
      IntKey("guidance.gap_ms", 10, 1000, "gap between the pulses of one sequence",
             FS_FIELD(guidance.gap_ms)),
      ChoiceKey<int>("guidance.rotation", "0|90|180|270", "camera mounting on the ring, clockwise",
                     FS_FIELD(guidance.rotation),
                     {{"0", 0}, {"90", 90}, {"180", 180}, {"270", 270}}),
      BoolKey("guidance.mirror", "camera image mirrored on the ring", FS_FIELD(guidance.mirror)),
      IntKey("guidance.aim_dx", -640, 640, "reach mode: aim offset x from the image centre",
             FS_FIELD(guidance.aim_dx)),
      IntKey("guidance.aim_dy", -480, 480, "reach mode: aim offset y from the image centre",
             FS_FIELD(guidance.aim_dy)),
      IntKey("guidance.lost_ms", 0, 60000, "out-of-view alert after the target is lost this long",
             FS_FIELD(guidance.lost_ms)),
      IntKey("guidance.alert_repeat_ms", 200, 60000, "out-of-view alert repeat period",
             FS_FIELD(guidance.alert_repeat_ms)),
      BoolKey("guidance.proximity", "pulse-train rate by target size band",
              FS_FIELD(guidance.proximity)),
      IntKey("guidance.near_area", 1, 1 << 20, "near band from this target area (px at 640x480)",
             FS_FIELD(guidance.near_area)),
      IntKey("guidance.mid_area", 1, 1 << 20, "mid band from this target area (px at 640x480)",
             FS_FIELD(guidance.mid_area)),
      IntKey("guidance.confirm_frames", 1, 30,
             "a new direction and a new tip must hold this many frames (1: cue at once)",
             FS_FIELD(guidance.confirm_frames)),
      IntKey("contact.area", 1, 1 << 20, "target area that means contact is near (px at 640x480)",
             FS_FIELD(contact.area)),
      IntKey("contact.radius_px", 1, 800, "target centre this close to the tip (px at 640x480)",
             FS_FIELD(contact.radius_px)),
      IntKey("contact.window_frames", 1, ContactParams::kMaxWindow - 1,
             "frame pairs the motion is summed over", FS_FIELD(contact.window_frames)),
      IntKey("contact.move_px", 1, 640, "target displacement over the window that is an event",
             FS_FIELD(contact.move_px)),
      NumberKey("contact.bump_shrink", 0.01, 0.99, "area drop over the window that favours bump",
                FS_FIELD(contact.bump_shrink)),
      IntKey("contact.refractory_ms", 0, 60000, "no new verdict for this long after one",
             FS_FIELD(contact.refractory_ms)),
      NumberKey("contact.hand_moving", 0.01, 1.0,
                "share of moving background tiles at contact that means the hand moved (miss)",
                FS_FIELD(contact.hand_moving)),
      NumberKey("contact.unsure_score", 0, 2, "best class score below which the verdict is unsure",
                FS_FIELD(contact.unsure_score)),
      NumberKey("contact.unsure_margin", 0, 2, "best minus second score below which it is unsure",
                FS_FIELD(contact.unsure_margin)),
      NumberKey("contact.unsure_along", 0, 1,
                "hand moving: |cos| to the tool below which it is unsure",
                FS_FIELD(contact.unsure_along)),
      IntKey("contact.world_px", 0, 640,
             "hand moving: the target's own motion that is an event; 0 off (px at 640x480)",
             FS_FIELD(contact.world_px)),
      IntKey("tactors.max_on_ms", 20, 1000, "hard limit on any line's on-time",
             FS_FIELD(tactors.max_on_ms)),
      IntKey("tactors.rt_priority", 0, 99,
             "SCHED_FIFO priority of the tactor thread when allowed (0: normal scheduling)",
             FS_FIELD(tactors.rt_priority)),
      ChoiceKey<TactorBackend>(
          "tactors.backend", "gpiod|recording",
          "real GPIO lines, or the recording backend (bench, tests)", FS_FIELD(tactors.backend),
          {{"gpiod", TactorBackend::kGpiod}, {"recording", TactorBackend::kRecording}}),
      StringKey("tactors.chip", "GPIO chip: name, path, label, number or auto (see gpiodetect)",
                FS_FIELD(tactors.chip)),
      FourKey<int>("tactors.pins", "int,int,int,int",
                   "line offsets for up, right, down, left (BCM numbers on a Pi)",
                   FS_FIELD(tactors.offsets), ParsePin),
      FourKey<bool>("tactors.active_low", "bool,bool,bool,bool",
                    "per line: the motor is on when the pin is low", FS_FIELD(tactors.active_low),
                    ParseBool),
      ChoiceKey<CameraSource>("camera.source", "libcamera|v4l2|file",
                              "Pi camera, USB camera, or a video file standing in for one",
                              FS_FIELD(camera.source),
                              {{"libcamera", CameraSource::kLibcamera},
                               {"v4l2", CameraSource::kV4l2},
                               {"file", CameraSource::kFile}}),
      StringKey("camera.device",
                "libcamera: index or id; v4l2: /dev/videoN; file: the video's path",
                FS_FIELD(camera.device)),
      IntKey("camera.width", 64, 1280, "frame width asked of the camera (even)",
             FS_FIELD(camera.width)),
      IntKey("camera.height", 48, 720, "frame height asked of the camera (even)",
             FS_FIELD(camera.height)),
      IntKey("camera.fit_width", 0, 1280,
             "source = file: scale a larger video down on input to fit this width, aspect kept "
             "(with fit_height; 0: off)",
             FS_FIELD(camera.fit_width)),
      IntKey("camera.fit_height", 0, 720,
             "source = file: scale a larger video down on input to fit this height (with "
             "fit_width; 0: off)",
             FS_FIELD(camera.fit_height)),
      NumberKey("camera.fps", 1.0, 120.0, "frame rate asked of the camera", FS_FIELD(camera.fps)),
      IntKey("camera.buffers", 2, 16, "frame buffers mapped at start", FS_FIELD(camera.buffers)),
      IntKey("camera.stall_ms", 0, 10000, "no frame this long: tactors off (0: two frame periods)",
             FS_FIELD(camera.stall_ms)),
      IntKey("camera.restart_ms", 100, 60000, "no frame this long: restart the camera",
             FS_FIELD(camera.restart_ms)),
      ChoiceKey<drivers::AutoMode>(
          "camera.exposure", "auto|lock|fixed",
          "auto-exposure and gain: always on, on for camera.settle_ms then held, or fixed",
          FS_FIELD(camera.controls.exposure), {{"auto", drivers::AutoMode::kAuto},
                                    {"lock", drivers::AutoMode::kLock},
                                    {"fixed", drivers::AutoMode::kFixed}}),
      IntKey("camera.exposure_us", 0, 1000000, "exposure = fixed: the exposure time, us",
             FS_FIELD(camera.controls.exposure_us)),
      NumberKey("camera.gain", 0.0, 10000.0,
                "exposure = fixed: libcamera analogue gain (1 = none), V4L2 the driver's units",
                FS_FIELD(camera.controls.gain)),
      ChoiceKey<drivers::AutoMode>("camera.white_balance", "auto|lock|fixed",
                                   "auto white balance: always on, held after settling, or fixed",
                                   FS_FIELD(camera.controls.white_balance), {{"auto", drivers::AutoMode::kAuto},
                                    {"lock", drivers::AutoMode::kLock},
                                    {"fixed", drivers::AutoMode::kFixed}}),
      NumberKey("camera.red_gain", 0.0, 32.0, "white_balance = fixed, libcamera: red colour gain",
                FS_FIELD(camera.controls.red_gain)),
      NumberKey("camera.blue_gain", 0.0, 32.0, "white_balance = fixed, libcamera: blue colour gain",
                FS_FIELD(camera.controls.blue_gain)),
      IntKey("camera.wb_kelvin", 0, 15000, "white_balance = fixed, V4L2: colour temperature, K",
             FS_FIELD(camera.controls.wb_kelvin)),
      ChoiceKey<drivers::FocusMode>(
          "camera.focus", "fixed|auto",
          "fixed at the tool's distance, or continuous autofocus (cameras that can focus)",
          FS_FIELD(camera.controls.focus),
          {{"fixed", drivers::FocusMode::kFixed}, {"auto", drivers::FocusMode::kAuto}}),
      NumberKey("camera.focus_dioptres", 0.0, 32.0,
                "focus = fixed, libcamera LensPosition: 1/distance in m (12: 8.3 cm)",
                FS_FIELD(camera.controls.focus_dioptres)),
      IntKey("camera.v4l2_focus", -1, 100000,
             "focus = fixed, V4L2 focus_absolute in the driver's units (-1: leave it)",
             FS_FIELD(camera.controls.v4l2_focus)),
      IntKey("camera.settle_ms", 0, 10000,
             "exposure/white_balance = lock: how long the automatics run before they are held",
             FS_FIELD(camera.controls.settle_ms)),
      IntKey("state.pulse_ms", 0, 250,
             "each pulse of the ring's state patterns (0: twice guidance.pulse_ms, >= 200)",
             FS_FIELD(state.pulse_ms)),
      IntKey("state.gap_ms", 10, 1000, "gap between the pulses of a state pattern",
             FS_FIELD(state.gap_ms)),
      BoolKey("state.tool_events", "tool mode: play tool_found / tool_lost",
              FS_FIELD(state.tool_events)),
      IntKey("state.lost_after_ms", 0, 60000,
             "camera_lost once no frame came this long (shorter: the lines are only silenced)",
             FS_FIELD(state.lost_after_ms)),
      IntKey("state.lost_repeat_ms", 1000, 600000,
             "camera_lost again this often while the camera stays away",
             FS_FIELD(state.lost_repeat_ms)),
      IntKey("state.found_frames", 1, 300, "tool_found after the tool is seen this many frames",
             FS_FIELD(state.found_frames)),
      StringKey("button.chip", "the button's GPIO chip: name, path, label, number or auto",
                FS_FIELD(button.chip)),
      IntKey("button.line", -1, 1023,
             "the button's line offset (BCM number on a Pi; -1: no button)", FS_FIELD(button.line)),
      ChoiceKey<drivers::ButtonConfig::Bias>(
          "button.bias", "pull-up|pull-down|disabled|as-is",
          "the line's bias (a switch to GND wants pull-up)", FS_FIELD(button.bias),
          {{"pull-up", drivers::ButtonConfig::kPullUp},
           {"pull-down", drivers::ButtonConfig::kPullDown},
           {"disabled", drivers::ButtonConfig::kDisabled},
           {"as-is", drivers::ButtonConfig::kAsIs}}),
      BoolKey("button.active_low", "pressed = pin low (a switch to GND)",
              FS_FIELD(button.active_low)),
      IntKey("button.debounce_ms", 0, drivers::kMaxButtonDebounceMs,
             "edges closer than this to the last are bounce", FS_FIELD(button.debounce_ms)),
      IntKey("button.long_ms", 1, drivers::kMaxButtonLongMs,
             "held this long: a long press (switch tool/reach mode)", FS_FIELD(button.long_ms)),
      IntKey("button.double_ms", 0, drivers::kMaxButtonDoubleMs,
             "a second press within this of a release: a double press (repeat the last cue)",
             FS_FIELD(button.double_ms)),
      // voice.*: the optional spoken channel (drivers/voice.h), off by default.
      BoolKey("voice.enabled", "speak state changes and, on a double press, the scene",
              FS_FIELD(voice.enabled)),
      StringKey("voice.device", "ALSA PCM name (aplay -L), or a path ending in .wav to render to",
                FS_FIELD(voice.device)),
      StringKey("voice.voice", "espeak-ng voice (en, en-us, de, ...)", FS_FIELD(voice.voice)),
      IntKey("voice.rate_wpm", 80, 450, "speaking rate, words per minute",
             FS_FIELD(voice.rate_wpm)),
      IntKey("voice.volume", 0, 200, "loudness (espeak-ng amplitude; 100: its default)",
             FS_FIELD(voice.volume)),
      // web.*: the setup page (web.h), off by default.
      BoolKey("web.enabled", "serve the setup page (live view, state, tactor tests)",
              FS_FIELD(web.enabled)),
      StringKey("web.address", "the page's listening address (127.0.0.1: this machine only)",
                FS_FIELD(web.address)),
      IntKey("web.port", 0, 65535, "the page's TCP port (0: any free one, printed at start)",
             FS_FIELD(web.port)),
      StringKey("web.token_file",
                "where the action token is written, mode 0600 (empty: $STATE_DIRECTORY/web-token, "
                "else beside wearer.profile, else $XDG_RUNTIME_DIR)",
                FS_FIELD(web.token_file)),
      BoolKey("web.view_token", "the view needs the token too, not only the actions",
              FS_FIELD(web.view_token)),
      IntKey("web.publish_every", 1, 100, "the loop hands every Nth frame to the page",
             FS_FIELD(web.publish_every)),
      IntKey("web.stream_fps", 1, 30, "live view frames a second at most", FS_FIELD(web.stream_fps)),
      IntKey("loop.watchdog_ms", 0, 10000,
             "tactors off if the loop shows no sign of life this long (0: off)",
             FS_FIELD(loop.watchdog_ms)),
      StringKey("wearer.profile", "the wearer's TOML profile (from study/calibrate), loaded after",
                FS_FIELD(wearer.profile)),
  };
  return bindings;
}

#undef FS_FIELD

const Binding* FindBinding(std::string_view key) {
  for (const Binding& b : Bindings()) {
    if (b.info.key == key) return &b;
  }
  return nullptr;
}

Status UnknownKey(std::string_view key) {
  std::string known;
  for (const Binding& b : Bindings()) {
    if (b.info.key.substr(0, b.info.key.find('.')) == key.substr(0, key.find('.'))) {
      known += known.empty() ? "" : ", ";
      known += b.info.key;
    }
  }
  return Status::NotFound(
      "unknown key '" + std::string(key) + "'" +
      (known.empty() ? std::string(" (see fingersight keys)") : " (known: " + known + ")"));
}

// Flattens a TOML table into dotted keys and applies each scalar.
Status ApplyTable(Config& config, const toml::table& table, const std::string& prefix,
                  const std::string& path) {
  for (const auto& [name, node] : table) {
    const std::string key =
        prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    const std::string where = path + ":" + std::to_string(node.source().begin.line) + ": ";
    if (const toml::table* sub = node.as_table()) {
      FS_TRY(ApplyTable(config, *sub, key, path));
      continue;
    }
    const Binding* binding = FindBinding(key);
    if (binding == nullptr) return UnknownKey(key).WithPrefix(where);
    std::string text;
    if (binding->info.type == "string" && !node.is_string()) {
      return Status::InvalidArgument(where + key + ": expected a string (put it in quotes)");
    }
    if (const auto* i = node.as_integer()) {
      text = std::to_string(i->get());
    } else if (const auto* f = node.as_floating_point()) {
      if (binding->info.type == "int")
        return Status::InvalidArgument(where + key + ": expected an integer, got a number");
      char buf[64];
      auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, f->get());
      text.assign(buf, ptr);
    } else if (const auto* b = node.as_boolean()) {
      text = b->get() ? "true" : "false";
    } else if (const toml::array* a = node.as_array()) {
      if (binding->info.type.find(',') == std::string_view::npos) {
        return Status::InvalidArgument(where + key + ": expected " +
                                       std::string(binding->info.type) + ", got an array");
      }
      for (const toml::node& item : *a) {
        if (!text.empty()) text += ",";
        if (const auto* int_item = item.as_integer()) {
          text += std::to_string(int_item->get());
        } else if (const auto* bool_item = item.as_boolean()) {
          text += bool_item->get() ? "true" : "false";
        } else {
          return Status::InvalidArgument(where + key + ": expected " +
                                         std::string(binding->info.type) +
                                         " (an array of integers or booleans)");
        }
      }
    } else if (const auto* s = node.as_string()) {
      if (binding->info.type == "int" || binding->info.type == "number") {
        return Status::InvalidArgument(where + key + ": expected " +
                                       (binding->info.type == "int" ? "an integer" : "a number") +
                                       ", got a string (remove the quotes)");
      }
      text = s->get();
    } else {
      return Status::InvalidArgument(where + key + ": expected " + std::string(binding->info.type));
    }
    FS_TRY(binding->set(config, text).WithPrefix(where));
  }
  return {};
}

// toml++ 3.3 (Debian 12) reaches __builtin_unreachable() when it asks whether some non-ASCII
// characters are whitespace: in a key, a table header, after a value, after a line-ending
// backslash (U+00A1..U+0499, U+2C5E..U+2FFF, U+3001..U+3057, U+FB26..U+FEFE; toml++ issues 190
// and 295, found by tests/fuzz). No key or value of ours needs them, so text outside comments
// must be ASCII. Returns the error for the first such line.
Status NonAsciiOutsideComments(std::string_view text, const std::string& path) {
  const auto triple = [](char quote) -> std::string_view {
    return quote == '"' ? "\"\"\"" : "'''";
  };
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
  int line = 1;
  char quote = 0;      // the open string's quote character, or 0
  bool multi = false;  // it is a """ or ''' string
  bool comment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      if (!multi) quote = 0;
    } else if (comment) {
      continue;
    } else if (static_cast<unsigned char>(c) >= 0x80) {
      return Status::InvalidArgument(
          path + ":" + std::to_string(line) +
          ": non-ASCII character outside a comment (keys and values are ASCII; remove it)");
    } else if (quote == 0) {
      if (c == '#') {
        comment = true;
      } else if (c == '"' || c == '\'') {
        quote = c;
        multi = text.substr(i, 3) == triple(c);
        if (multi) i += 2;
      }
    } else if (c == '\\' && quote == '"') {
      if (i + 1 < text.size() && text[i + 1] == '\n') ++line;
      ++i;  // an escaped character does not end the string
    } else if (c == quote && (!multi || text.substr(i, 3) == triple(c))) {
      if (multi) i += 2;
      quote = 0;
      multi = false;
    }
  }
  return {};
}

// A parse of a file or a text, named `path` in errors, applied to `config`.
Status ApplyParsed(Config& config, const toml::parse_result& parsed, const std::string& path) {
  if (!parsed) {
    const toml::parse_error& err = parsed.error();
    if (!err.source().begin) {
      return Status::InvalidArgument(path + ": " + std::string(err.description()) +
                                     " (check the path)");
    }
    return Status::InvalidArgument(path + ":" + std::to_string(err.source().begin.line) + ": " +
                                   std::string(err.description()) + " (fix the TOML syntax)");
  }
  FS_TRY(ApplyTable(config, parsed.table(), "", path));
  return Validate(config);
}

}  // namespace

const std::vector<KeyInfo>& Keys() {
  static const std::vector<KeyInfo> keys = [] {
    std::vector<KeyInfo> out;
    for (const Binding& b : Bindings()) out.push_back(b.info);
    return out;
  }();
  return keys;
}

std::vector<std::pair<std::string_view, std::string>> KeyValues(const Config& config) {
  std::vector<std::pair<std::string_view, std::string>> values;
  for (const Binding& b : Bindings()) values.emplace_back(b.info.key, b.get(config));
  return values;
}

Status ApplySetting(Config& config, std::string_view key, std::string_view value) {
  const Binding* binding = FindBinding(key);
  if (binding == nullptr) return UnknownKey(key);
  return binding->set(config, value);
}

Status ApplyAssignment(Config& config, std::string_view assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return Status::InvalidArgument("'" + std::string(assignment) +
                                   "': expected key=value, e.g. tool.h=13");
  }
  return ApplySetting(config, assignment.substr(0, eq), assignment.substr(eq + 1));
}

Status LoadConfigFile(Config& config, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::FromErrno(errno, "cannot open config file " + path + " (check the path)");
  }
  std::string text;
  char chunk[4096];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) {
    return Status::InvalidArgument("cannot read config file " + path +
                                   " (a directory? give the path of a .toml file)");
  }
  return LoadConfigText(config, text, path);
}

Status LoadConfigText(Config& config, std::string_view text, const std::string& origin) {
  FS_TRY(NonAsciiOutsideComments(text, origin));
  return ApplyParsed(config, toml::parse(text, origin), origin);
}

Status Validate(const Config& config) {
  // The key table's ranges lie inside what vision can run with, so this only catches a range
  // that drifted apart from vision's limits: a bug, named by the field.
  if (const vision::ToolField f = vision::CheckToolParams(config.vision.tool);
      f != vision::ToolField::kNone) {
    return Status::Internal(std::string("tool.") + vision::FieldName(f) +
                            ": the key table let through a value vision cannot run with (a bug)");
  }
  const vision::TargetParams& t = config.vision.target;
  if (t.y_min > t.y_max)
    return Status::InvalidArgument("target.y_min must not exceed target.y_max");
  if (t.u_min > t.u_max)
    return Status::InvalidArgument("target.u_min must not exceed target.u_max");
  if (t.v_min > t.v_max)
    return Status::InvalidArgument("target.v_min must not exceed target.v_max");
  if (config.guidance.mid_area > config.guidance.near_area) {
    return Status::InvalidArgument("guidance.mid_area must not exceed guidance.near_area");
  }
  if (config.guidance.pulse_ms > config.tactors.max_on_ms) {
    return Status::InvalidArgument("guidance.pulse_ms must not exceed tactors.max_on_ms");
  }
  if (config.state.pulse_ms > config.tactors.max_on_ms) {
    return Status::InvalidArgument("state.pulse_ms must not exceed tactors.max_on_ms");
  }
  // A state pattern must never be taken for a cue to move: its pulses are the long ones.
  const int state_pulse_ms =
      Resolved(config.state, config.guidance.pulse_ms, config.tactors.max_on_ms).pulse_ms;
  if (2 * state_pulse_ms < 3 * config.guidance.pulse_ms) {
    return Status::InvalidArgument(
        "state.pulse_ms (" + std::to_string(state_pulse_ms) +
        " ms) must be at least 1.5 times guidance.pulse_ms (" +
        std::to_string(config.guidance.pulse_ms) +
        " ms), so the ring's own patterns feel unlike a cue to move: shorten guidance.pulse_ms "
        "or raise state.pulse_ms and tactors.max_on_ms");
  }
  const CameraConfig& camera = config.camera;
  if (camera.width % 2 != 0 || camera.height % 2 != 0) {
    return Status::InvalidArgument("camera.width and camera.height must be even (4:2:0 frames)");
  }
  if ((camera.fit_width > 0) != (camera.fit_height > 0)) {
    return Status::InvalidArgument(
        "camera.fit_width and camera.fit_height go together (give both, e.g. 640 and 480, or "
        "neither)");
  }
  const drivers::CameraControls& controls = camera.controls;
  if (controls.exposure == drivers::AutoMode::kFixed && controls.exposure_us <= 0) {
    return Status::InvalidArgument(
        "camera.exposure = \"fixed\" needs camera.exposure_us (e.g. 10000), or use \"lock\"");
  }
  if (controls.white_balance == drivers::AutoMode::kFixed &&
      !(controls.red_gain > 0 && controls.blue_gain > 0) && controls.wb_kelvin <= 0) {
    return Status::InvalidArgument(
        "camera.white_balance = \"fixed\" needs camera.red_gain and camera.blue_gain "
        "(libcamera) or camera.wb_kelvin (V4L2), or use \"lock\"");
  }
  if (camera.source == CameraSource::kFile && camera.device.empty()) {
    return Status::InvalidArgument(
        "camera.source = \"file\" needs camera.device = the video's path");
  }
  if (config.tactors.backend == TactorBackend::kGpiod)
    FS_TRY(drivers::CheckGpioLines(config.tactors));
  if (config.button.line >= 0) FS_TRY(drivers::CheckButton(config.button));
  return {};
}

namespace {

Status ApplySettings(const ConfigSources& sources, Config& config) {
  for (const std::string& s : sources.settings) {
    FS_TRY(ApplyAssignment(config, s).WithPrefix(sources.settings_origin + " " + s + ": "));
  }
  return {};
}

}  // namespace

Result<Config> LoadConfig(const ConfigSources& sources) {
  Config config;
  if (!sources.file.empty()) FS_TRY(LoadConfigFile(config, sources.file));
  const std::string profile_in_file = config.wearer.profile;
  FS_TRY(ApplySettings(sources, config));
  if (!config.wearer.profile.empty()) {
    // A relative profile named by the config file lives beside that file: the service runs in
    // `/`, and the file is what the deployer wrote the path against. One from a setting is
    // relative to where the command runs, as any path on a command line.
    const bool from_file = !sources.file.empty() && config.wearer.profile == profile_in_file;
    std::filesystem::path path(config.wearer.profile);
    if (from_file && path.is_relative()) {
      path = (std::filesystem::path(sources.file).parent_path() / path).lexically_normal();
    }
    const std::string profile = path.string();
    const std::string named_by =
        from_file ? "wearer.profile in " + sources.file +
                        (std::filesystem::path(config.wearer.profile).is_relative()
                             ? ", relative to its folder"
                             : "")
                  : sources.settings_origin + " wearer.profile";
    if (std::ifstream probe(profile); !probe) {
      return Status::FromErrno(errno, "cannot open wearer profile " + profile + " (" + named_by +
                                          "; check the path, or write the profile with "
                                          "calibrate or study --profile)");
    }
    FS_TRY(LoadConfigFile(config, profile).WithPrefix("wearer profile "));
    // The profile may not move itself: its path stays the one that named it, resolved.
    config.wearer.profile = profile;
    FS_TRY(ApplySettings(sources, config));
    config.wearer.profile = profile;
  }
  FS_TRY(Validate(config));
  return config;
}

}  // namespace fs::firmware
