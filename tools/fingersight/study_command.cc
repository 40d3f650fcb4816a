// fingersight study: the tactor identification study (which pulse length this wearer reads best);
// with --states, the study of the ring's state patterns (no profile: it chooses no duration).
#include <cstdio>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "commands.h"
#include "fs/firmware/output_files.h"
#include "fs/firmware/ring_state.h"
#include "fs/firmware/run.h"
#include "fs/firmware/safety.h"
#include "fs/study/study.h"

namespace fs::fingersight {
namespace {

struct StudyArgs {
  study::StudyOptions options;
  ConfigFlags config;
  std::string edges;
  bool no_training = false;
  bool states = false;
  int per_pattern = 3;
};

// The options of the direction study that say how long and how often a pattern plays; the state
// study takes the wearer's state.* instead, from the same config the runtime loads.
study::StateStudyOptions StateOptions(const StudyArgs& args, const firmware::Config& config) {
  study::StateStudyOptions o;
  o.per_pattern = args.per_pattern;
  o.seed = args.options.seed;
  o.gap_ms = args.options.gap_ms;
  o.training = !args.no_training;
  o.max_on_ms = config.tactors.max_on_ms;
  o.state = firmware::Resolved(config.state, config.guidance.pulse_ms, config.tactors.max_on_ms);
  o.results_out = args.options.results_out;
  return o;
}

int RunStudy(StudyArgs& args) {
  Result<firmware::Config> config = LoadConfig(args.config);
  if (!config.ok()) return Fail(config.status());
  if (Status s = CheckEdgesFlag(args.edges, *config); !s.ok()) return Fail(s);
  if (args.states && !args.options.profile_out.empty()) {
    return Fail(
        "--profile does not go with --states: a state study chooses no pulse duration (drop "
        "--profile and give --results study.json)");
  }
  // The answers are minutes of the wearer's time: where they go is settled before the first one.
  if (args.states && args.options.results_out.empty()) {
    return Fail("the state study would save nothing: give --results study.json");
  }
  if (args.options.profile_out.empty() && args.options.results_out.empty()) {
    return Fail(
        "the study would save nothing: give --profile wearer.toml and/or --results study.json");
  }
  for (const auto& [path, flag] :
       {std::pair{&args.options.profile_out, "--profile"},
        std::pair{&args.options.results_out, "--results"}, std::pair{&args.edges, "--edges"}}) {
    if (Status s = CheckWritable(*path, flag); !s.ok()) return Fail(s);
  }
  firmware::Tactors tactors;
  if (Status s = firmware::OpenTactors(*config, 4096, tactors); !s.ok()) {
    return Fail(NameRecordingBackend(s, *config));
  }
  // The study's terminal takes SIGINT/SIGTERM while it runs; a crash still finds the lines armed.
  firmware::EmergencyOffScope armed(*tactors.output);
  args.options.max_on_ms = config->tactors.max_on_ms;
  args.options.config = &*config;
  args.options.training = !args.no_training;
  // With --states the edge log names each pattern (the direction study's pulses have no name).
  std::vector<firmware::PatternStart> starts(args.edges.empty() ? 0 : 4096);
  size_t starts_logged = 0;
  study::StateStudyOptions state_options = StateOptions(args, *config);
  state_options.starts = starts;
  state_options.config = &*config;
  const Status status =
      args.states
          ? study::RunStateStudyCommand(state_options, *tactors.output, stdout, &starts_logged)
          : study::RunStudyCommand(args.options, *tactors.output, stdout);
  tactors.output->AllOff(0);
  if (!args.edges.empty()) {
    if (Status s = firmware::WriteEdgeLog(args.edges, tactors.recorder->edges(),
                                          std::span(starts).first(starts_logged));
        !s.ok()) {
      return Fail(s);
    }
  }
  if (!status.ok()) return Fail(status);
  return 0;
}

}  // namespace

Command AddStudy(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "study",
      "tactor identification study: which pulse length this wearer reads best; with --states, "
      "the ring's state patterns (ready .. fault)");
  AddConfigFlags(*cmd, args->config, "board profile (which tactors to drive)",
                 "override one key, e.g. --set tactors.backend=recording");
  cmd->add_option("--durations", args->options.durations_ms, "pulse lengths to test, ms")
      ->delimiter(',');
  cmd->add_option("--per-direction", args->options.per_direction, "signals per direction")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", args->options.seed, "order of the signals (same seed, same order)");
  cmd->add_option("--gap-ms", args->options.gap_ms, "pause before each signal")
      ->check(CLI::Range(0, 60000));
  cmd->add_flag("--no-training", args->no_training, "skip the training sequence");
  CLI::Option* states =
      cmd->add_flag("--states", args->states,
                    "train and test the ring's state patterns (state.pulse_ms, state.gap_ms of the "
                    "config) instead of the directions; writes no wearer profile (--results only)");
  cmd->add_option("--per-pattern", args->per_pattern, "with --states: trials per state pattern")
      ->check(CLI::Range(1, 100))
      ->needs(states);
  cmd->add_option("--profile", args->options.profile_out,
                  "write the wearer profile (TOML: guidance.pulse_ms); not with --states");
  cmd->add_option("--results", args->options.results_out,
                  "write the results (JSON: matrices, order, answers)");
  cmd->add_option("--edges", args->edges,
                  "with tactors.backend=recording: write every edge (t_us,tactor,state,pattern)");
  return {cmd, [args] { return RunStudy(*args); }};
}

}  // namespace fs::fingersight
