// fingersight bench: replay a video in place of the camera and report what the ring would do.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "commands.h"
#include "fs/annotate/annotate.h"
#include "fs/bench/bench.h"
#include "fs/bench/truth.h"
#include "fs/firmware/safety.h"

namespace fs::fingersight {
namespace {

struct BenchArgs {
  bench::BenchOptions options;
  ConfigFlags config;
  std::string csv;
  std::string summary;
  std::string truth;
  std::string edges;
  std::string annotate;
  std::string annotate_png;
  std::string press;
  std::string fit;  // --fit WxH
  int annotate_frame = -1;
  bool realtime = false;
  bool quiet = false;
};

// Flags that only make sense together, checked before any work.
Status CheckFlags(const BenchArgs& a) {
  if (a.realtime && a.options.repeat > 1) {
    return Status::InvalidArgument(
        "--repeat does not go with --realtime (a real-time run plays the clip once)");
  }
  if (a.annotate_frame >= 0 && a.annotate_png.empty()) {
    return Status::InvalidArgument(
        "--annotate-frame needs --annotate-png (the still it picks the frame for)");
  }
  if (a.options.repeat > 1 && !a.options.preload) {
    return Status::InvalidArgument(
        "--repeat needs --preload (the hot loop repeats over frames in memory)");
  }
  return CheckOutputs({{a.csv, "--csv", true},
                       {a.summary, "--summary", true},
                       {a.edges, "--edges", true},
                       {a.annotate, "--annotate"},
                       {a.annotate_png, "--annotate-png"}});
}

// A second pass over the clip after the run, off the hot path.
int Annotate(const BenchArgs& args, const firmware::Config& config, const bench::Bench& b,
             bench::ProgressBar& progress, const std::atomic<bool>& stop, std::FILE* report) {
  annotate::AnnotateOptions a;
  a.video = args.options.video;
  a.out = args.annotate;
  a.png = args.annotate_png;
  a.png_frame = args.annotate_frame;
  a.progress = progress.enabled() ? &progress : nullptr;
  a.stop = &stop;
  annotate::AnnotateResult done;
  const Status s = annotate::Annotate(a, config, {b.records(), b.edges()}, &done);
  progress.Finish();
  if (!s.ok()) return Fail(s);
  if (!done.note.empty()) std::fprintf(stderr, "fingersight: %s\n", done.note.c_str());
  if (args.quiet) return 0;
  if (!done.video.empty()) {
    std::fprintf(report, "annotated: %s (%d frames, %s)\n", done.video.c_str(), done.frames,
                 done.codec.c_str());
  }
  if (done.mismatched_frames > 0) {
    std::fprintf(
        report,
        "annotated: the masks come from a second pass whose tip differs from the "
        "run's on %d frames (a real-time run holds tips on the real clock)\n",
        done.mismatched_frames);
  }
  if (!args.annotate_png.empty()) {
    std::fprintf(report, "annotated: %s (frame %d)\n", args.annotate_png.c_str(),
                 done.png_frame);
  }
  return 0;
}

int RunBench(const BenchArgs& args) {
  if (Status s = CheckFlags(args); !s.ok()) return Fail(s);
  // With an output on stdout (`--csv -`), the report goes to stderr: stdout holds the data only.
  std::FILE* report = AnyStdout({&args.csv, &args.summary, &args.edges}) ? stderr : stdout;
  const std::atomic<bool>& stop = firmware::InstallStopSignals();
  ConfigFlags config_flags = args.config;
  if (Status s = AddFitSettings(args.fit, config_flags); !s.ok()) return Fail(s);
  Result<firmware::Config> loaded = LoadConfig(config_flags);
  if (!loaded.ok()) return Fail(loaded.status());
  const firmware::Config& config = *loaded;
  std::vector<bench::TruthRow> truth;
  if (!args.truth.empty()) {
    if (Status s = bench::ReadTruth(args.truth, truth); !s.ok()) return Fail(s);
  }
  bench::BenchOptions options = args.options;
  if (!args.press.empty()) {
    Result<std::vector<bench::Press>> presses = bench::ParsePresses(args.press);
    if (!presses.ok()) return Fail(presses.status());
    options.presses = std::move(presses).value();
  }
  Result<std::unique_ptr<bench::Bench>> opened = bench::Bench::Open(options, config);
  if (!opened.ok()) return Fail(NameFitFlag(opened.status()));
  std::unique_ptr<bench::Bench> b = std::move(opened).value();
  if (Status s = bench::CheckTruthCoversClip(args.truth, truth, b->source().frame_count);
      !s.ok()) {
    return Fail(s);
  }
  // Labelled on the file's frames: scaled as the frames are (--fit).
  bench::ScaleTruth(truth, b->source().file_width, b->source().file_height, b->source().width,
                    b->source().height);
  bench::ProgressBar progress(stderr, args.quiet);
  if (progress.enabled()) b->set_progress(&progress);
  if (args.realtime) {
    if (Status s = b->Preload(); !s.ok()) return Fail(s);
    if (!args.quiet) {
      std::fprintf(stderr, "bench: playing %s in real time (Ctrl-C stops; lines end off)\n",
                   b->source().name.c_str());
    }
    b->RunRealtime(&stop);
  } else if (args.options.preload) {
    if (Status s = b->Preload(); !s.ok()) return Fail(s);
    b->RunPreloaded(args.options.repeat);
  } else {
    if (Status s = b->RunStreaming(&stop); !s.ok()) return Fail(s);
  }
  progress.Finish();
  std::optional<bench::TruthComparison> compared;
  if (!args.truth.empty()) {
    compared = bench::CompareWithTruth(
        b->records(), truth, config.vision.tool.n - 1,
        bench::CueJudgeFor(config.guidance, b->source().width, b->source().height));
  }
  if (!args.csv.empty()) {
    const std::span<const double> err_px =
        compared ? std::span<const double>(compared->err_px) : std::span<const double>();
    if (Status s = b->WriteCsv(args.csv, err_px); !s.ok()) return Fail(s);
  }
  if (!args.edges.empty()) {
    if (Status s = b->WriteEdges(args.edges); !s.ok()) return Fail(s);
  }
  const bench::TruthComparison* against = compared ? &*compared : nullptr;
  if (!args.summary.empty()) {
    if (Status s = b->WriteSummary(args.summary, against); !s.ok()) return Fail(s);
  }
  if (!args.annotate.empty() || !args.annotate_png.empty()) {
    if (const int code = Annotate(args, config, *b, progress, stop, report); code != 0) {
      return code;
    }
  }
  if (!args.quiet) b->PrintReport(report, against);
  return 0;
}

}  // namespace

Command AddBench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "replay a video file in place of the camera and report what the ring would do");
  cmd->add_option("--video", args->options.video, "video file to replay")->required();
  AddConfigFlags(*cmd, args->config, "TOML config file (same keys as --set)",
                 "override one key, e.g. --set tool.h=13");
  cmd->add_option("--fit", args->fit,
                  "scale a larger video down on input to fit WxH, aspect kept, e.g. 640x480 "
                  "(--truth is scaled alike; camera.fit_width, camera.fit_height)");
  cmd->add_option("--csv", args->csv, "write one row per frame (- for stdout)");
  cmd->add_option("--summary", args->summary, "write a JSON summary (- for stdout)");
  cmd->add_flag("--preload", args->options.preload,
                "decode the whole clip into memory first, then run the hot loop");
  cmd->add_option("--repeat", args->options.repeat,
                  "with --preload: run the hot loop over the clip N times")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--edges", args->edges,
                  "write every tactor edge: t_us,tactor,state,pattern (which pattern drove it; - for "
                  "stdout)");
  cmd->add_option("--press", args->press,
                  "script the wearer's button at clip times, e.g. 2.5:short,6:long,9:double "
                  "(short: pause/resume, long: switch tool/reach mode, double: repeat the last cue)");
  cmd->add_option("--truth", args->truth,
                  "ground-truth CSV (clip generator format): adds tip and target error and "
                  "the contact verdicts' confusion matrix to the summary, err_px to the CSV");
  cmd->add_option("--annotate", args->annotate,
                  "write the clip with what the ring saw and did drawn on it (.mp4 or .avi)");
  cmd->add_option("--annotate-png", args->annotate_png,
                  "write one annotated frame as a PNG (see --annotate-frame)");
  cmd->add_option("--annotate-frame", args->annotate_frame,
                  "the frame --annotate-png shows (default: the first contact verdict, else the "
                  "first frame with a tip, a target and a cue)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--realtime", args->realtime,
                "pace frames at the clip's fps and run the tactor scheduler on the real "
                "clock (edges in real time from the start)");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
  return {cmd, [args] { return RunBench(*args); }};
}

}  // namespace fs::fingersight
