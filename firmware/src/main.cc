// fingersight: the ring's runtime. Subcommands wire drivers, vision and firmware together.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "fs/firmware/bench.h"
#include "fs/firmware/config.h"
#include "fs/firmware/truth.h"

namespace {

using fs::firmware::Config;

int Fail(const std::string& message) {
  std::fprintf(stderr, "fingersight: %s\n", message.c_str());
  return 1;
}

// --config first, then every --set in order, then the cross-field checks.
std::string BuildConfig(const std::string& config_path, const std::vector<std::string>& sets,
                        Config& config) {
  if (!config_path.empty()) {
    if (std::string e = fs::firmware::LoadConfigFile(config, config_path); !e.empty()) return e;
  }
  for (const std::string& s : sets) {
    if (std::string e = fs::firmware::ApplyAssignment(config, s); !e.empty()) {
      return "--set " + s + ": " + e;
    }
  }
  return fs::firmware::Validate(config);
}

struct BenchArgs {
  fs::firmware::BenchOptions options;
  std::string config;
  std::vector<std::string> sets;
  std::string csv;
  std::string summary;
  std::string truth;
  std::string edges;
  bool realtime = false;
  bool quiet = false;
};

int RunBench(const BenchArgs& args) {
  Config config;
  if (std::string e = BuildConfig(args.config, args.sets, config); !e.empty()) return Fail(e);
  std::vector<fs::firmware::TruthRow> truth;
  if (!args.truth.empty()) {
    if (auto s = fs::firmware::ReadTruth(args.truth, truth); !s.ok()) return Fail(s.message());
  }
  std::unique_ptr<fs::firmware::Bench> bench;
  if (auto s = fs::firmware::Bench::Open(args.options, config, bench); !s.ok()) {
    return Fail(s.message());
  }
  if (args.realtime) {
    if (auto s = bench->Preload(); !s.ok()) return Fail(s.message());
    bench->RunRealtime();
  } else if (args.options.preload) {
    if (auto s = bench->Preload(); !s.ok()) return Fail(s.message());
    bench->RunPreloaded(args.options.repeat);
  } else {
    if (auto s = bench->RunStreaming(); !s.ok()) return Fail(s.message());
  }
  if (!args.csv.empty()) {
    if (auto s = bench->WriteCsv(args.csv); !s.ok()) return Fail(s.message());
  }
  if (!args.edges.empty()) {
    if (auto s = bench->WriteEdges(args.edges); !s.ok()) return Fail(s.message());
  }
  std::optional<fs::firmware::TipAccuracy> accuracy;
  if (!args.truth.empty()) {
    accuracy = fs::firmware::CompareTips(bench->records(), truth, config.vision.tool.n - 1);
  }
  if (!args.summary.empty()) {
    if (auto s = bench->WriteSummary(args.summary, accuracy); !s.ok()) return Fail(s.message());
  }
  if (!args.quiet) bench->PrintReport(stdout, accuracy);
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
                        "ground-truth CSV (clip generator format): adds tip error to the summary");
  bench_cmd->add_flag("--realtime", bench.realtime,
                      "pace frames at the clip's fps and run the tactor scheduler on the real "
                      "clock (edges in real time from the start)");
  bench_cmd->add_flag("--quiet", bench.quiet, "print nothing but errors");

  CLI::App* keys_cmd = app.add_subcommand("keys", "list every config key with its type");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line: what was wrong and where to look.
    std::fprintf(stderr, "fingersight: %s (see fingersight %s --help)\n", e.what(),
                 bench_cmd->parsed() ? "bench" : "");
    return 2;
  }
  if (bench_cmd->parsed()) {
    if (bench.realtime && bench.options.repeat > 1) {
      return Fail("--repeat does not go with --realtime (a real-time run plays the clip once)");
    }
    if (bench.options.repeat > 1 && !bench.options.preload) {
      return Fail("--repeat needs --preload (the hot loop repeats over frames in memory)");
    }
    return RunBench(bench);
  }
  if (keys_cmd->parsed()) {
    for (const auto& k : fs::firmware::Keys()) {
      std::printf("%-26s %-11s %s\n", std::string(k.key).c_str(), std::string(k.type).c_str(),
                  std::string(k.help).c_str());
    }
  }
  return 0;
}
