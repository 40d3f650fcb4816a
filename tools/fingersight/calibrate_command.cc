// fingersight calibrate: the wearer points at a target straight ahead; the aim offset goes into
// the wearer profile.
#include <atomic>
#include <cstdio>
#include <memory>
#include <vector>

#include "commands.h"
#include "fs/calibrate/calibrate.h"
#include "fs/firmware/run.h"
#include "fs/firmware/safety.h"

namespace fs::fingersight {
namespace {

struct CalibrateArgs {
  calibrate::CalibrateOptions options;
  ConfigFlags config;
  bool colour = false;
  std::vector<int> at;  // --at X,Y
  int frame = -1;
  vision::ColourLearnParams learn;
};

// --colour: the target's colour instead of the aim offset (calibrate.h, RunColourCalibrate).
int RunColour(CalibrateArgs& args, const firmware::Config& config, const std::atomic<bool>& stop) {
  calibrate::ColourOptions o;
  o.video = args.options.video;
  o.frames = args.options.frames;
  o.frame = args.frame;
  o.learn = args.learn;
  if (args.at.size() == 2) {
    o.at_x = args.at[0];
    o.at_y = args.at[1];
  }
  o.profile_out = args.options.profile_out;
  o.config = config;
  calibrate::ColourResult result;
  if (!o.video.empty()) {
    if (Status s = calibrate::RunColourCalibrate(o, stdout, result); !s.ok()) return Fail(s);
    return 0;
  }
  if (o.frames <= 0) o.frames = 30;  // a second at 30 fps: the food held still at the centre
  Result<std::unique_ptr<drivers::FrameSource>> source = firmware::OpenCameraSource(config);
  if (!source.ok()) return Fail(source.status());
  if (Status s = calibrate::RunColourCalibrate(o, **source, stdout, result, &stop); !s.ok()) {
    return Fail(s);
  }
  return 0;
}

int RunCalibrate(CalibrateArgs& args) {
  const std::atomic<bool>& stop = firmware::InstallStopSignals();
  Result<firmware::Config> config = LoadConfig(args.config);
  if (!config.ok()) return Fail(config.status());
  args.options.config = *config;
  if (args.colour) return RunColour(args, *config, stop);
  if (!args.at.empty() || args.frame >= 0) {
    return Fail(Status::InvalidArgument("--at and --frame are for --colour (add --colour)"));
  }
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
      "calibrate",
      "aim calibration: the wearer points at a target straight ahead (--colour: the target's "
      "colour)");
  cmd->add_option("--video", args->options.video,
                  "a clip of the pointing (default: the configured camera)");
  AddConfigFlags(*cmd, args->config, "board profile / TOML config",
                 "override one key, e.g. target.v_min");
  cmd->add_option("--deadband-px", args->options.deadband_px,
                  "offsets shorter than this become 0 (px at 640x480)")
      ->check(CLI::Range(0, 640));
  cmd->add_option("--max-px", args->options.max_px, "longest offset kept")
      ->check(CLI::Range(1, 800));
  cmd->add_option("--max-spread-px", args->options.max_spread_px,
                  "refuse a target that moved: the offsets' interquartile range above this (px "
                  "at 640x480)")
      ->check(CLI::Range(1, 480));
  cmd->add_option("--min-frames", args->options.min_frames, "frames with the target needed")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--frames", args->options.frames,
                  "frames to read (a clip: 0 = all; a camera: default 90)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--profile", args->options.profile_out,
                  "wearer profile to write or update (guidance.aim_dx, aim_dy; with --colour "
                  "target.y_min .. v_max)");
  cmd->add_flag("--colour", args->colour,
                "learn the target's colour (the food held where the ring looks) instead of "
                "the aim");
  cmd->add_option("--at", args->at,
                  "--colour: where the food is, X,Y in frame pixels "
                  "(default: the image centre)")
      ->expected(2)
      ->delimiter(',')
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--chroma-tol", args->learn.chroma_tol,
                  "--colour: U, V distance from the food's colour that is still the food")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--margin", args->learn.uv_margin,
                  "--colour: added to each side of the learnt U and V ranges")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--frame", args->frame, "--colour on a clip: learn on this frame only")
      ->check(CLI::Range(0, 100000));
  return {cmd, [args] { return RunCalibrate(*args); }};
}

}  // namespace fs::fingersight
