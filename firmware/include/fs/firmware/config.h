// The runtime's configuration: one model, filled from a TOML file and from `--set key=value`
// with the same dotted keys. Parsing happens at start-up only; the loop reads plain structs.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/button.h"
#include "fs/drivers/frame_source.h"
#include "fs/drivers/gpio_lines.h"
#include "fs/drivers/voice.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/ring_state.h"
#include "fs/vision/analyzer.h"

namespace fs::firmware {

enum class CameraSource : uint8_t { kLibcamera, kV4l2, kFile };
enum class TactorBackend : uint8_t { kGpiod, kRecording };

// The struct mirrors the keys: `camera.fps` is config.camera.fps, `tactors.max_on_ms` is
// config.tactors.max_on_ms, `loop.watchdog_ms` is config.loop.watchdog_ms. (The tool.* and
// target.* keys are vision's parameters, config.vision.tool and config.vision.target;
// tactors.pins are the GPIO line offsets.) What differs per board and per wearer comes from
// board/rpi4.toml and the wearer profile.

// camera.*: the device options the drivers take, plus how the loop treats a silent camera.
struct CameraConfig : drivers::CameraOptions {  // camera.device is the path for source = file
  // Declared, so this is no aggregate: as one, GCC 12 -O3 took `Config{}` for a possibly
  // uninitialised camera.device (-Wmaybe-uninitialized) in tools/bench/tests/truth_test.cc.
  CameraConfig() = default;
  CameraSource source = CameraSource::kLibcamera;
  int stall_ms = 0;       // no frame this long: tactors off (0: two frame periods)
  int restart_ms = 2000;  // no frame this long: restart the camera
  // source = file: a video larger than fit_width x fit_height is scaled down on input to fit
  // inside it, aspect kept (0 x 0: frames as the file holds them).
  int fit_width = 0;
  int fit_height = 0;
};

// tactors.*: the GPIO lines the drivers take, plus the backend and the scheduler's limits.
struct TactorsConfig : drivers::GpioLinesConfig {
  // BCM GPIO 17, 27, 22, 23: pulled down at reset on the Pi 4, so the motors stay off at boot.
  TactorsConfig() : drivers::GpioLinesConfig{"gpiochip0", {17, 27, 22, 23}, {}} {}
  TactorBackend backend = TactorBackend::kGpiod;
  int max_on_ms = 250;   // no tactor line stays on longer, whatever a pattern says
  int rt_priority = 50;  // SCHED_FIFO priority of the tactor thread when allowed (0: off)
};

struct LoopConfig {
  int watchdog_ms = 500;  // the tactor thread turns every line off if the loop stalls
};

// web.*: the setup page (web.h), off unless asked for.
struct WebConfig {
  bool enabled = false;
  std::string address = "127.0.0.1";  // the page is on this machine only unless widened
  int port = 8080;
  // The action token's file (mode 0600). Empty: $STATE_DIRECTORY/web-token (the unit's
  // drop-in sets StateDirectory=), else web-token beside wearer.profile.
  std::string token_file;
  bool view_token = false;  // the view (/, /frame.jpg, /stream, /state.json) needs the token too
  int publish_every = 1;    // the loop publishes every Nth processed frame to the page
  int stream_fps = 5;       // MJPEG frames a second at most, per viewer
};

struct WearerConfig {
  std::string profile;  // TOML with the wearer's keys (pulse, aim offset), loaded after
};

struct Config {
  vision::AnalyzerParams vision;
  GuidanceParams guidance;
  ContactParams contact;
  CameraConfig camera;
  TactorsConfig tactors;
  LoopConfig loop;
  StateParams state;
  drivers::ButtonConfig button;  // button.*: the wearer's button (line -1: none)
  drivers::VoiceConfig voice;    // voice.*: the optional spoken channel (off by default)
  WebConfig web;                 // web.*: the setup page (off by default)
  WearerConfig wearer;
};

// Every key the runtime knows, with its type and range, for --help and error messages.
struct KeyInfo {
  std::string_view key;
  std::string_view type;  // "int", "number", "string", "right|left", "int,int,int,int"
  std::string_view help;
};
const std::vector<KeyInfo>& Keys();
// Every key with its value in `config`, in Keys() order, written as --set reads it: `key=value`
// applied to another Config gives it the same field. For `keys` (the defaults) and for recording
// the effective configuration of a run.
std::vector<std::pair<std::string_view, std::string>> KeyValues(const Config& config);

// Every function below returns an ok Status or one whose one-line message names the key (or
// FILE:LINE) and the fix: kInvalidArgument for text that does not parse or a rule between keys,
// kOutOfRange for a value outside its key's range, kNotFound for an unknown key or a missing
// file. Start-up only; any thread.

// Sets one key from text ("13", "0.3", "left"), e.g. "tool.k: 12 is out of range (odd, 1..63)".
Status ApplySetting(Config& config, std::string_view key, std::string_view value);

// "key=value".
Status ApplyAssignment(Config& config, std::string_view assignment);

// Reads a TOML file ([tool] h = 13 ...). Unknown keys, wrong types and out-of-range values are
// errors of the form "FILE:LINE: ..."; cross-field errors (Validate) name the keys instead.
Status LoadConfigFile(Config& config, const std::string& path);

// The same for TOML text already in memory; `origin` stands for the file name in errors.
Status LoadConfigText(Config& config, std::string_view text, const std::string& origin);

// Cross-field checks after everything is applied.
Status Validate(const Config& config);

// Where a configuration comes from. LoadConfig layers them the same way for every program:
// the defaults, then `file`, then the wearer profile that the file or a setting names, then every
// setting in order (so settings win over both files), then Validate. A relative wearer.profile
// the file names is found beside the file (the service runs in `/`); one a setting names, from
// the working directory. The config's wearer.profile is the path resolved.
struct ConfigSources {
  std::string file;                   // a TOML config file; empty: the defaults
  std::vector<std::string> settings;  // "key=value", in order
  // How errors name a setting, e.g. "--set" gives "--set tool.h=300: tool.h: ..." (a program's
  // flag name is the program's business, so it is passed in).
  std::string settings_origin = "setting";
};
Result<Config> LoadConfig(const ConfigSources& sources);

}  // namespace fs::firmware
