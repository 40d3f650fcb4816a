// fingersight run: the ring itself (what the service runs).
#include <atomic>
#include <memory>

#include "commands.h"
#include "fs/firmware/run.h"
#include "fs/firmware/safety.h"
#include "fs/firmware/web.h"

namespace fs::fingersight {
namespace {

struct RunArgs {
  firmware::RunOptions options;
  ConfigFlags config;
  std::string video;
  std::string web;  // --web [ADDR:]PORT
  std::string fit;  // --fit WxH
  bool quiet = false;
};

int RunRing(RunArgs& args) {
  // Signals first: a SIGTERM while the camera starts must still end with the lines off.
  const std::atomic<bool>& stop = firmware::InstallStopSignals();
  if (!args.video.empty()) {
    // --video is a camera.source = file camera; a --set after it still wins.
    args.config.sets.insert(args.config.sets.begin(), "camera.device=" + args.video);
    args.config.sets.insert(args.config.sets.begin(), "camera.source=file");
  }
  if (Status s = AddFitSettings(args.fit, args.config); !s.ok()) return Fail(s);
  Result<firmware::Config> config = LoadConfig(args.config);
  if (!config.ok()) return Fail(config.status());
  if (!args.web.empty()) {
    // --web turns the page on at the address given (the configured web.address for a bare port).
    if (Status s = firmware::ParseWebAddress(args.web, config->web.address, config->web.port);
        !s.ok()) {
      return Fail(s);
    }
    config->web.enabled = true;
  }
  // The flags' own preconditions, before the camera and the lines are opened.
  if (args.options.loop_video && config->camera.source != firmware::CameraSource::kFile) {
    return Fail("--loop plays a video file again: give --video (or camera.source = file)");
  }
  if (Status s = CheckEdgesFlag(args.options.edges, *config); !s.ok()) return Fail(s);
  if (Status s = CheckOutputs({{args.options.csv, "--csv", true},
                               {args.options.summary, "--summary", true},
                               {args.options.edges, "--edges", true}});
      !s.ok()) {
    return Fail(s);
  }
  if (args.quiet) args.options.log = nullptr;
  if (Status s = firmware::RunRing(*config, args.options, stop); !s.ok()) {
    return Fail(NameFitFlag(NameRecordingBackend(s, *config)));
  }
  return 0;
}

}  // namespace

Command AddRun(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run", "guide the wearer: camera in, tactors out, until stopped (the service runs this)");
  AddConfigFlags(*cmd, args->config, "board profile, e.g. board/rpi4.toml",
                 "override one key, e.g. --set camera.fps=30");
  cmd->add_option("--video", args->video,
                  "a video file in place of the camera (camera.source=file), played at its fps");
  cmd->add_option("--fit", args->fit,
                  "with --video: scale a larger video down on input to fit WxH, aspect kept, e.g. "
                  "640x480 (camera.fit_width, camera.fit_height)");
  cmd->add_option("--edges", args->options.edges,
                  "with tactors.backend=recording: write every edge (t_us,tactor,state,pattern; - for "
                  "stdout)");
  cmd->add_option("--csv", args->options.csv, "write one row per frame (- for stdout)");
  cmd->add_option("--summary", args->options.summary,
                  "write counters and stage timings (JSON; - for stdout)");
  cmd->add_option("--for", args->options.run_for_s, "stop after this many seconds (0: when stopped, or at the end of --video)")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_flag("--loop", args->options.loop_video,
                "with --video: play the clip again each time it ends (soaks; stop with --for)");
  cmd->add_option("--hold-lines", args->options.hold_lines_s,
                  "after a run that ended by itself, keep the tactor lines requested (off) this "
                  "many seconds before exiting (tests read them while held)")
      ->check(CLI::Range(0.0, 600.0));
  cmd->add_option("--web", args->web,
                  "serve the setup page (live view, state, tactor tests) on [ADDR:]PORT; "
                  "127.0.0.1 unless ADDR is given (web.* keys)");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
  return {cmd, [args] { return RunRing(*args); }};
}

}  // namespace fs::fingersight
