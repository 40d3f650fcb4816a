// fingersight sweep: the paper's h x k sweep over clips with ground truth.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "fs/sweep/sweep.h"

namespace fs::fingersight {
namespace {

struct SweepArgs {
  sweep::SweepOptions options;
  ConfigFlags config;
};

int RunSweep(SweepArgs& args) {
  Result<firmware::Config> config = LoadConfig(args.config);
  if (!config.ok()) return Fail(config.status());
  // --out is a folder the sweep makes: made now, and a file tried in it, so a typo or a folder
  // nobody may write costs no sweep.
  const std::string& out = args.options.out_dir;
  if (!out.empty()) {
    namespace fsys = std::filesystem;
    std::error_code ec;
    if (fsys::exists(out, ec) && !fsys::is_directory(out, ec)) {
      return Fail("--out " + out + " is a file (give a folder for the tables)");
    }
    if (!fsys::create_directories(out, ec) && ec) {
      return Fail("--out " + out + ": cannot make it in " +
                  fsys::absolute(out, ec).parent_path().string() + ": " + ec.message() +
                  " (create the folder, or pick one you can write to)");
    }
    if (Status s = CheckWritable((fsys::path(out) / "sweep.csv").string(), "--out"); !s.ok()) {
      return Fail(s);
    }
  } else {
    // Warned, not refused: a sweep costs machine time, not the wearer's, and without --out its
    // tables go to stdout, so a quick look at one setting stays one command.
    std::fprintf(stderr,
                 "fingersight: sweep without --out saves nothing: the tables go to stdout only "
                 "(give --out DIR to keep them and the plot)\n");
  }
  args.options.config = *config;
  args.options.sets = args.config.sets;  // for the report
  sweep::SweepResult result;
  if (Status s = sweep::RunSweep(args.options, stdout, result); !s.ok()) return Fail(s);
  if (out.empty()) {
    std::fputs(sweep::SweepMarkdown(result).c_str(), stdout);
  } else {
    std::printf("sweep: wrote %s/sweep.csv, sweep.md, sweep.json, sweep.png and sweep.svg\n",
                out.c_str());
  }
  return 0;
}

}  // namespace

Command AddSweep(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "the paper's h x k sweep over clips with ground truth: tables and a plot");
  // Help is --help alone here: CLI11 2.4 (Debian 13) refuses --h beside the default -h.
  cmd->set_help_flag("--help", "Print this help message and exit");
  cmd->add_option("--clips", args->options.clips, "videos (truth: the same path with .csv)")
      ->required();
  cmd->add_option("--truth", args->options.truths, "truth CSVs, one per clip, in order");
  cmd->add_option("--h", args->options.h, "tool.h values")->delimiter(',');
  cmd->add_option("--k", args->options.k, "tool.k values")->delimiter(',');
  AddConfigFlags(*cmd, args->config, "TOML config every run starts from",
                 "override one key for every run");
  cmd->add_option("--threads", args->options.threads, "parallel runs (0: one per core)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--out", args->options.out_dir,
                  "write sweep.csv, sweep.md, sweep.json, sweep.png and sweep.svg in this folder "
                  "(made if missing; without it the tables go to stdout)");
  return {cmd, [args] { return RunSweep(*args); }};
}

}  // namespace fs::fingersight
