// fingersight sweep: the paper's h x k sweep over clips with ground truth.
#include <unistd.h>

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
  // --out is a folder the sweep creates: it, or the folder it goes in, must be writable now.
  if (!args.options.out_dir.empty()) {
    namespace fsys = std::filesystem;
    std::error_code ec;
    if (fsys::exists(args.options.out_dir, ec)) {
      if (!fsys::is_directory(args.options.out_dir, ec)) {
        return Fail("--out " + args.options.out_dir + " is a file (give a folder for the tables)");
      }
      const std::string table = (fsys::path(args.options.out_dir) / "sweep.csv").string();
      if (Status s = CheckWritable(table, "--out"); !s.ok()) return Fail(s);
    } else {
      const fsys::path parent = fsys::absolute(args.options.out_dir, ec).parent_path();
      if (!fsys::is_directory(parent, ec) || ::access(parent.c_str(), W_OK) != 0) {
        return Fail("--out " + args.options.out_dir + ": cannot make it in " + parent.string() +
                    " (create the folder, or pick one you can write to)");
      }
    }
  } else {
    std::fprintf(stderr, "fingersight: sweep without --out: the tables go to stdout only\n");
  }
  args.options.config = *config;
  args.options.sets = args.config.sets;  // for the report
  sweep::SweepResult result;
  if (Status s = sweep::RunSweep(args.options, stdout, result); !s.ok()) return Fail(s);
  if (!args.options.out_dir.empty()) {
    std::printf("sweep: wrote %s/sweep.csv, sweep.md and sweep.png\n",
                args.options.out_dir.c_str());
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
  cmd->add_option("--out", args->options.out_dir, "write sweep.csv, sweep.md, sweep.png here");
  return {cmd, [args] { return RunSweep(*args); }};
}

}  // namespace fs::fingersight
