// fingersight: the ring's runtime. Subcommands wire drivers, vision and firmware together.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "fs/annotate/annotate.h"
#include "fs/calibrate/calibrate.h"
#include "fs/bench/bench.h"
#include "fs/firmware/config.h"
#include "fs/firmware/output_files.h"
#include "fs/firmware/run.h"
#include "fs/firmware/safety.h"
#include "fs/bench/truth.h"
#include "fs/study/study.h"
#include "fs/sweep/sweep.h"

namespace {

using fs::firmware::Config;

int Fail(const std::string& message) {
  std::fprintf(stderr, "fingersight: %s\n", message.c_str());
  return 1;
}

std::string ApplySets(const std::vector<std::string>& sets, Config& config) {
  for (const std::string& s : sets) {
    if (std::string e = fs::firmware::ApplyAssignment(config, s); !e.empty()) {
      return "--set " + s + ": " + e;
    }
  }
  return {};
}

// --config first, then the wearer profile it (or a --set) names, then every --set in order (so
// the command line wins), then the cross-field checks.
std::string BuildConfig(const std::string& config_path, const std::vector<std::string>& sets,
                        Config& config) {
  if (!config_path.empty()) {
    if (std::string e = fs::firmware::LoadConfigFile(config, config_path); !e.empty()) return e;
  }
  if (std::string e = ApplySets(sets, config); !e.empty()) return e;
  if (!config.board.wearer_profile.empty()) {
    const std::string profile = config.board.wearer_profile;
    if (std::string e = fs::firmware::LoadConfigFile(config, profile); !e.empty()) {
      return "wearer profile " + e;
    }
    config.board.wearer_profile = profile;
    if (std::string e = ApplySets(sets, config); !e.empty()) return e;
  }
  return fs::firmware::Validate(config);
}

struct BenchArgs {
  fs::bench::BenchOptions options;
  std::string config;
  std::vector<std::string> sets;
  std::string csv;
  std::string summary;
  std::string truth;
  std::string edges;
  std::string annotate;
  std::string annotate_png;
  int annotate_frame = -1;
  bool realtime = false;
  bool quiet = false;
};

int RunBench(const BenchArgs& args) {
  const std::atomic<bool>& stop = fs::firmware::InstallStopSignals();
  Config config;
  if (std::string e = BuildConfig(args.config, args.sets, config); !e.empty()) return Fail(e);
  std::vector<fs::bench::TruthRow> truth;
  if (!args.truth.empty()) {
    if (auto s = fs::bench::ReadTruth(args.truth, truth); !s.ok()) return Fail(s.message());
  }
  std::unique_ptr<fs::bench::Bench> bench;
  if (auto s = fs::bench::Bench::Open(args.options, config, bench); !s.ok()) {
    return Fail(s.message());
  }
  fs::bench::ProgressBar progress(stderr, args.quiet);
  if (progress.enabled()) bench->set_progress(&progress);
  if (args.realtime) {
    if (auto s = bench->Preload(); !s.ok()) return Fail(s.message());
    if (!args.quiet) {
      std::fprintf(stderr, "bench: playing %s in real time (Ctrl-C stops; lines end off)\n",
                   bench->source().name.c_str());
    }
    bench->RunRealtime(&stop);
  } else if (args.options.preload) {
    if (auto s = bench->Preload(); !s.ok()) return Fail(s.message());
    bench->RunPreloaded(args.options.repeat);
  } else {
    if (auto s = bench->RunStreaming(&stop); !s.ok()) return Fail(s.message());
  }
  progress.Finish();
  std::optional<fs::bench::TruthComparison> compared;
  if (!args.truth.empty()) {
    compared = fs::bench::CompareWithTruth(bench->records(), truth, config.vision.tool.n - 1);
  }
  if (!args.csv.empty()) {
    const std::span<const double> err_px =
        compared ? std::span<const double>(compared->err_px) : std::span<const double>();
    if (auto s = bench->WriteCsv(args.csv, err_px); !s.ok()) return Fail(s.message());
  }
  if (!args.edges.empty()) {
    if (auto s = bench->WriteEdges(args.edges); !s.ok()) return Fail(s.message());
  }
  const fs::bench::TruthComparison* against = compared ? &*compared : nullptr;
  if (!args.summary.empty()) {
    if (auto s = bench->WriteSummary(args.summary, against); !s.ok()) return Fail(s.message());
  }
  if (!args.annotate.empty() || !args.annotate_png.empty()) {
    // A second pass over the clip after the run, off the hot path.
    fs::annotate::AnnotateOptions a;
    a.video = args.options.video;
    a.out = args.annotate;
    a.png = args.annotate_png;
    a.png_frame = args.annotate_frame;
    a.progress = progress.enabled() ? &progress : nullptr;
    a.stop = &stop;
    fs::annotate::AnnotateResult done;
    const auto s = fs::annotate::Annotate(a, config, {bench->records(), bench->edges()}, &done);
    progress.Finish();
    if (!s.ok()) return Fail(s.message());
    if (!done.note.empty()) std::fprintf(stderr, "fingersight: %s\n", done.note.c_str());
    if (!args.quiet) {
      if (!done.video.empty()) {
        std::printf("annotated: %s (%d frames, %s)\n", done.video.c_str(), done.frames,
                    done.codec.c_str());
      }
      if (done.mismatched_frames > 0) {
        std::printf(
            "annotated: the masks come from a second pass whose tip differs from the "
            "run's on %d frames (a real-time run holds tips on the real clock)\n",
            done.mismatched_frames);
      }
      if (!args.annotate_png.empty()) {
        std::printf("annotated: %s (frame %d)\n", args.annotate_png.c_str(), done.png_frame);
      }
    }
  }
  if (!args.quiet) bench->PrintReport(stdout, against);
  return 0;
}

struct RunArgs {
  fs::firmware::RunOptions options;
  std::string config;
  std::vector<std::string> sets;
  std::string video;
  bool quiet = false;
};

int RunRing(RunArgs& args) {
  // Signals first: a SIGTERM while the camera starts must still end with the lines off.
  const std::atomic<bool>& stop = fs::firmware::InstallStopSignals();
  if (!args.video.empty()) {
    args.sets.insert(args.sets.begin(), "camera.device=" + args.video);
    args.sets.insert(args.sets.begin(), "camera.source=file");
  }
  Config config;
  if (std::string e = BuildConfig(args.config, args.sets, config); !e.empty()) return Fail(e);
  if (args.quiet) args.options.log = nullptr;
  if (auto s = fs::firmware::RunRing(config, args.options, stop); !s.ok()) return Fail(s.message());
  return 0;
}

int SafeOff(const std::string& config_path, const std::vector<std::string>& sets) {
  Config config;
  if (std::string e = BuildConfig(config_path, sets, config); !e.empty()) return Fail(e);
  if (auto s = fs::firmware::SafeOff(config); !s.ok()) return Fail(s.message());
  return 0;
}

struct StudyArgs {
  fs::study::StudyOptions options;
  std::string config;
  std::vector<std::string> sets;
  std::string edges;
  bool no_training = false;
};

int RunStudy(StudyArgs& args) {
  Config config;
  if (std::string e = BuildConfig(args.config, args.sets, config); !e.empty()) return Fail(e);
  fs::firmware::Tactors tactors;
  if (auto s = fs::firmware::OpenTactors(config, 4096, tactors); !s.ok()) return Fail(s.message());
  // The study's terminal takes SIGINT/SIGTERM while it runs; a crash still finds the lines armed.
  fs::firmware::EmergencyOffScope armed(*tactors.output);
  args.options.max_on_ms = config.max_on_ms;
  args.options.training = !args.no_training;
  const auto status = fs::study::RunStudyCommand(args.options, *tactors.output, stdout);
  tactors.output->AllOff(0);
  if (!args.edges.empty()) {
    if (tactors.recorder == nullptr) {
      return Fail("--edges needs tactors.backend = recording (GPIO edges are not logged)");
    }
    if (auto s = fs::firmware::WriteEdgeLog(args.edges, tactors.recorder->edges()); !s.ok()) {
      return Fail(s.message());
    }
  }
  if (!status.ok()) return Fail(status.message());
  return 0;
}

struct SweepArgs {
  fs::sweep::SweepOptions options;
  std::string config;
};

int RunSweep(SweepArgs& args) {
  if (std::string e = BuildConfig(args.config, {}, args.options.base); !e.empty()) return Fail(e);
  fs::sweep::SweepResult result;
  if (auto s = fs::sweep::RunSweep(args.options, stdout, result); !s.ok()) return Fail(s.message());
  if (!args.options.out_dir.empty()) {
    std::printf("sweep: wrote %s/sweep.csv, sweep.md and sweep.png\n",
                args.options.out_dir.c_str());
  }
  return 0;
}

struct CalibrateArgs {
  fs::calibrate::CalibrateOptions options;
  std::string config;
};

int RunCalibrate(CalibrateArgs& args) {
  const std::atomic<bool>& stop = fs::firmware::InstallStopSignals();
  if (std::string e = BuildConfig(args.config, {}, args.options.base); !e.empty()) return Fail(e);
  fs::calibrate::CalibrateResult result;
  if (!args.options.video.empty()) {
    if (auto s = fs::calibrate::RunCalibrate(args.options, stdout, result); !s.ok()) {
      return Fail(s.message());
    }
    return 0;
  }
  // No clip: the configured camera, for `frames` frames (the wearer points straight ahead).
  if (args.options.frames <= 0) args.options.frames = 90;
  Config config = args.options.base;
  if (std::string e = ApplySets(args.options.sets, config); !e.empty()) return Fail(e);
  auto source = fs::firmware::OpenCameraSource(config);
  if (!source.ok()) return Fail(source.status().message());
  if (auto s = fs::calibrate::RunCalibrate(args.options, *source.value(), stdout, result, &stop); !s.ok()) {
    return Fail(s.message());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fingersight - finger-worn camera ring that guides a hand-held tool by vibration"};
  app.require_subcommand(1);

  BenchArgs bench;
  CLI::App* bench_cmd = app.add_subcommand(
      "bench", "replay a video file in place of the camera and report what the ring would do");
  bench_cmd->add_option("--video", bench.options.video, "video file to replay")->required();
  bench_cmd->add_option("--config", bench.config, "TOML config file (same keys as --set)");
  bench_cmd->add_option("--set", bench.sets, "override one key, e.g. --set tool.h=13");
  bench_cmd->add_option("--csv", bench.csv, "write one row per frame");
  bench_cmd->add_option("--summary", bench.summary, "write a JSON summary");
  bench_cmd->add_flag("--preload", bench.options.preload,
                      "decode the whole clip into memory first, then run the hot loop");
  bench_cmd
      ->add_option("--repeat", bench.options.repeat,
                   "with --preload: run the hot loop over the clip N times")
      ->check(CLI::Range(1, 1000000));
  bench_cmd->add_option("--edges", bench.edges, "write every tactor edge: t_us,tactor,state");
  bench_cmd->add_option("--truth", bench.truth,
                        "ground-truth CSV (clip generator format): adds tip and target error and "
                        "the contact verdicts' confusion matrix to the summary, err_px to the CSV");
  bench_cmd->add_option("--annotate", bench.annotate,
                        "write the clip with what the ring saw and did drawn on it (.mp4 or .avi)");
  bench_cmd->add_option("--annotate-png", bench.annotate_png,
                        "write one annotated frame as a PNG (see --annotate-frame)");
  bench_cmd
      ->add_option("--annotate-frame", bench.annotate_frame,
                   "the frame --annotate-png shows (default: the first contact verdict, else the "
                   "first frame with a tip, a target and a cue)")
      ->check(CLI::NonNegativeNumber);
  bench_cmd->add_flag("--realtime", bench.realtime,
                      "pace frames at the clip's fps and run the tactor scheduler on the real "
                      "clock (edges in real time from the start)");
  bench_cmd->add_flag("--quiet", bench.quiet, "print nothing but errors");

  RunArgs run;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "guide the wearer: camera in, tactors out, until stopped (the service runs this)");
  run_cmd->add_option("--config", run.config, "board profile, e.g. board/rpi4.toml");
  run_cmd->add_option("--set", run.sets, "override one key, e.g. --set camera.fps=30");
  run_cmd->add_option(
      "--video", run.video,
      "a video file in place of the camera (camera.source=file), played at its fps");
  run_cmd->add_option("--edges", run.options.edges,
                      "with tactors.backend=recording: write every edge (t_us,tactor,state)");
  run_cmd->add_option("--csv", run.options.csv, "write one row per frame");
  run_cmd->add_option("--summary", run.options.summary, "write counters and stage timings (JSON)");
  run_cmd->add_option("--for", run.options.run_for_s, "stop after this many seconds")
      ->check(CLI::Range(0.0, 1e7));
  run_cmd->add_flag("--loop", run.options.loop_video,
                    "with --video: play the clip again each time it ends (soaks; stop with --for)");
  run_cmd->add_flag("--quiet", run.quiet, "print nothing but errors");

  std::string safe_config;
  std::vector<std::string> safe_sets;
  CLI::App* safe_cmd = app.add_subcommand(
      "safe-off", "drive every configured tactor line off (systemd ExecStopPost, after a crash)");
  safe_cmd->add_option("--config", safe_config, "board profile, e.g. board/rpi4.toml");
  safe_cmd->add_option("--set", safe_sets, "override one key, e.g. --set tactors.chip=gpiochip0");

  StudyArgs study;
  CLI::App* study_cmd = app.add_subcommand(
      "study", "tactor identification study: which pulse length this wearer reads best");
  study_cmd->add_option("--config", study.config, "board profile (which tactors to drive)");
  study_cmd->add_option("--set", study.sets,
                        "override one key, e.g. --set tactors.backend=recording");
  study_cmd->add_option("--durations", study.options.durations_ms, "pulse lengths to test, ms")
      ->delimiter(',');
  study_cmd->add_option("--per-direction", study.options.per_direction, "signals per direction")
      ->check(CLI::Range(1, 1000));
  study_cmd->add_option("--seed", study.options.seed,
                        "order of the signals (same seed, same order)");
  study_cmd->add_option("--gap-ms", study.options.gap_ms, "pause before each signal")
      ->check(CLI::Range(0, 60000));
  study_cmd->add_flag("--no-training", study.no_training, "skip the training sequence");
  study_cmd->add_option("--profile", study.options.profile_out,
                        "write the wearer profile (TOML: guidance.pulse_ms)");
  study_cmd->add_option("--results", study.options.results_out,
                        "write the results (JSON: matrices, order, answers)");
  study_cmd->add_option("--edges", study.edges,
                        "with tactors.backend=recording: write every edge (t_us,tactor,state)");

  SweepArgs sweep;
  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "the paper's h x k sweep over clips with ground truth: tables and a plot");
  sweep_cmd->add_option("--clips", sweep.options.clips, "videos (truth: the same path with .csv)")
      ->required();
  sweep_cmd->add_option("--truth", sweep.options.truths, "truth CSVs, one per clip, in order");
  sweep_cmd->add_option("--h", sweep.options.h, "tool.h values")->delimiter(',');
  sweep_cmd->add_option("--k", sweep.options.k, "tool.k values")->delimiter(',');
  sweep_cmd->add_option("--config", sweep.config, "TOML config every run starts from");
  sweep_cmd->add_option("--set", sweep.options.sets, "override one key for every run");
  sweep_cmd->add_option("--threads", sweep.options.threads, "parallel runs (0: one per core)")
      ->check(CLI::Range(0, 64));
  sweep_cmd->add_option("--out", sweep.options.out_dir,
                        "write sweep.csv, sweep.md, sweep.png here");

  CalibrateArgs calibrate;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate", "aim calibration: the wearer points at a target straight ahead");
  calibrate_cmd->add_option("--video", calibrate.options.video,
                            "a clip of the pointing (default: the configured camera)");
  calibrate_cmd->add_option("--config", calibrate.config, "board profile / TOML config");
  calibrate_cmd->add_option("--set", calibrate.options.sets, "override one key, e.g. target.v_min");
  calibrate_cmd
      ->add_option("--deadband-px", calibrate.options.deadband_px,
                   "offsets shorter than this become 0 (px at 640x480)")
      ->check(CLI::Range(0, 640));
  calibrate_cmd->add_option("--max-px", calibrate.options.max_px, "longest offset kept")
      ->check(CLI::Range(1, 800));
  calibrate_cmd
      ->add_option("--min-frames", calibrate.options.min_frames, "frames with the target needed")
      ->check(CLI::Range(1, 100000));
  calibrate_cmd
      ->add_option("--frames", calibrate.options.frames,
                   "frames to read (a clip: 0 = all; a camera: default 90)")
      ->check(CLI::Range(0, 100000));
  calibrate_cmd->add_option("--profile", calibrate.options.profile_out,
                            "wearer profile to write or update (guidance.aim_dx, aim_dy)");

  CLI::App* list_cmd =
      app.add_subcommand("list-cameras", "list the cameras libcamera and V4L2 can see");
  CLI::App* keys_cmd = app.add_subcommand("keys", "list every config key with its type");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line: what was wrong and where to look.
    std::string sub;
    for (const CLI::App* c : app.get_subcommands()) sub = c->get_name();
    std::fprintf(stderr, "fingersight: %s (see fingersight %s%s--help)\n", e.what(), sub.c_str(),
                 sub.empty() ? "" : " ");
    return 2;
  }
  if (bench_cmd->parsed()) {
    if (bench.realtime && bench.options.repeat > 1) {
      return Fail("--repeat does not go with --realtime (a real-time run plays the clip once)");
    }
    if (bench.annotate_frame >= 0 && bench.annotate_png.empty()) {
      return Fail("--annotate-frame needs --annotate-png (the still it picks the frame for)");
    }
    if (bench.options.repeat > 1 && !bench.options.preload) {
      return Fail("--repeat needs --preload (the hot loop repeats over frames in memory)");
    }
    return RunBench(bench);
  }
  if (run_cmd->parsed()) return RunRing(run);
  if (study_cmd->parsed()) return RunStudy(study);
  if (sweep_cmd->parsed()) return RunSweep(sweep);
  if (calibrate_cmd->parsed()) return RunCalibrate(calibrate);
  if (safe_cmd->parsed()) return SafeOff(safe_config, safe_sets);
  if (list_cmd->parsed()) return fs::firmware::ListCameras(stdout) ? 0 : 1;
  if (keys_cmd->parsed()) {
    for (const auto& k : fs::firmware::Keys()) {
      std::printf("%-26s %-11s %s\n", std::string(k.key).c_str(), std::string(k.type).c_str(),
                  std::string(k.help).c_str());
    }
  }
  return 0;
}
