// fingersight calibrate: the wearer points at a target straight ahead; the aim offset goes into
// the wearer profile.
#include <atomic>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "fs/calibrate/calibrate.h"
#include "fs/firmware/run.h"
#include "fs/firmware/safety.h"

namespace fs::fingersight {
namespace {

struct CalibrateArgs {
  calibrate::CalibrateOptions options;
  ConfigFlags config;
};

int RunCalibrate(CalibrateArgs& args) {
  const std::atomic<bool>& stop = firmware::InstallStopSignals();
  Result<firmware::Config> config = LoadConfig(args.config);
  if (!config.ok()) return Fail(config.status());
  args.options.config = *config;
  calibrate::CalibrateResult result;
  if (!args.options.video.empty()) {
    if (Status s = calibrate::RunCalibrate(args.options, stdout, result); !s.ok()) return Fail(s);
    return 0;
  }
  // No clip: the configured camera, for `frames` frames (the wearer points straight ahead).
  if (args.options.frames <= 0) args.options.frames = 90;
  Result<std::unique_ptr<drivers::FrameSource>> source = firmware::OpenCameraSource(*config);
  if (!source.ok()) return Fail(source.status());
  if (Status s = calibrate::RunCalibrate(args.options, **source, stdout, result, &stop); !s.ok()) {
    return Fail(s);
  }
  return 0;
}

}  // namespace

Command AddCalibrate(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "aim calibration: the wearer points at a target straight ahead");
  cmd->add_option("--video", args->options.video,
                  "a clip of the pointing (default: the configured camera)");
  AddConfigFlags(*cmd, args->config, "board profile / TOML config",
                 "override one key, e.g. target.v_min");
  cmd->add_option("--deadband-px", args->options.deadband_px,
                  "offsets shorter than this become 0 (px at 640x480)")
      ->check(CLI::Range(0, 640));
  cmd->add_option("--max-px", args->options.max_px, "longest offset kept")
      ->check(CLI::Range(1, 800));
  cmd->add_option("--min-frames", args->options.min_frames, "frames with the target needed")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--frames", args->options.frames,
                  "frames to read (a clip: 0 = all; a camera: default 90)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--profile", args->options.profile_out,
                  "wearer profile to write or update (guidance.aim_dx, aim_dy)");
  return {cmd, [args] { return RunCalibrate(*args); }};
}

}  // namespace fs::fingersight
