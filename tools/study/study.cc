#include "fs/study/study.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdarg>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>

#include "fs/firmware/clock.h"
#include "fs/firmware/config.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/scheduler.h"

namespace fs::study {
namespace {

using firmware::CuePriority;
using firmware::Pattern;
using firmware::Scheduler;

constexpr int kDirections = kTactorCount;
constexpr int kMaxPerDirection = 100;
constexpr int kMaxPerPattern = 100;
constexpr int kMaxGapMs = 60'000;
constexpr int kPreferredMs = 90;  // the paper's minimum-error duration (design §3)

// SplitMix64's output function (Steele, Lea, Flood 2014): a fixed, portable 64-bit mix.
uint64_t Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
  return z ^ (z >> 31);
}

// Uniform in [0, n) without the implementation-defined std::uniform_int_distribution: reject
// the 2^64 mod n lowest values so every residue is equally likely.
uint64_t Uniform(std::mt19937_64& rng, uint64_t n) {
  const uint64_t threshold = (0 - n) % n;
  for (;;) {
    const uint64_t x = rng();
    if (x >= threshold) return x % n;
  }
}

// Every line off when the study leaves, whichever way (return or exception).
class AllOffOnExit {
 public:
  AllOffOnExit(Scheduler& scheduler, StudyClock& clock) : scheduler_(scheduler), clock_(clock) {}
  ~AllOffOnExit() { scheduler_.Stop(clock_.NowUs()); }
  AllOffOnExit(const AllOffOnExit&) = delete;
  AllOffOnExit& operator=(const AllOffOnExit&) = delete;

 private:
  Scheduler& scheduler_;
  StudyClock& clock_;
};

// `gap_us` of quiet, then `pattern`, driven to completion on the clock: sleep to each deadline
// the scheduler names, apply the due edges, until it is idle. Both studies play through here.
Status Play(Scheduler& scheduler, StudyClock& clock, const Pattern& pattern, int64_t gap_us) {
  if (!scheduler.Submit(pattern, clock.NowUs() + gap_us)) {
    return Status::Internal(
        "tactor scheduler queue full (a bug: the study sends one pattern at a time)");
  }
  // stamp_due_time = false: edges carry the clock's time, so a late wake-up shows in the log.
  for (int64_t due = scheduler.Advance(clock.NowUs(), false); due != Scheduler::kIdle;
       due = scheduler.Advance(clock.NowUs(), false)) {
    clock.SleepUntilUs(due);
  }
  if (scheduler.counters().write_failures > 0) {
    return Status::Unavailable(
        "a tactor line refused an edge (check the wiring and the GPIO driver)");
  }
  return {};
}

// One guidance pulse on `line`, after `gap_us` of quiet.
Status Pulse(Scheduler& scheduler, StudyClock& clock, int line, int duration_ms, int64_t gap_us) {
  return Play(scheduler, clock,
              Pattern::Sequence({line}, static_cast<uint32_t>(duration_ms) * 1000, 0,
                                CuePriority::kGuidance, 0),
              gap_us);
}

[[gnu::format(printf, 2, 3)]] void Print(std::FILE* out, const char* format, ...) {
  if (out == nullptr) return;
  va_list args;
  va_start(args, format);
  std::vfprintf(out, format, args);
  va_end(args);
  std::fflush(out);  // the wearer's screen must show the prompt before the signal
}

}  // namespace

std::vector<int> MakeTrialOrder(int per_direction, uint64_t seed) {
  return MakeTrialOrder(per_direction, kDirections, seed);
}

std::vector<int> MakeTrialOrder(int per_item, int items, uint64_t seed) {
  std::vector<int> order;
  if (per_item <= 0 || items <= 0) return order;
  order.reserve(static_cast<size_t>(per_item) * static_cast<size_t>(items));
  for (int i = 0; i < per_item * items; ++i) order.push_back(i % items);
  std::mt19937_64 rng(seed);
  for (size_t i = order.size() - 1; i > 0; --i) {
    std::swap(order[i], order[Uniform(rng, i + 1)]);
  }
  return order;
}

uint64_t BlockSeed(uint64_t study_seed, int block) {
  // Output number block + 1 of a SplitMix64 generator seeded with the study seed.
  constexpr uint64_t kGamma = 0x9E3779B97F4A7C15u;
  return Mix(study_seed + (static_cast<uint64_t>(block) + 1) * kGamma);
}

int BestDuration(const std::vector<DurationResult>& durations) {
  const DurationResult* best = nullptr;
  for (const DurationResult& d : durations) {
    if (d.trials == 0) continue;
    if (best == nullptr) {
      best = &d;
      continue;
    }
    // Compare errors / trials exactly (cross-multiplied), not as doubles.
    const int64_t lhs = int64_t{d.errors} * best->trials;
    const int64_t rhs = int64_t{best->errors} * d.trials;
    if (lhs != rhs) {
      if (lhs < rhs) best = &d;
      continue;
    }
    // A tie: closest to 90 ms, then shorter.
    const int d_dist = std::abs(d.duration_ms - kPreferredMs);
    const int best_dist = std::abs(best->duration_ms - kPreferredMs);
    if (d_dist < best_dist || (d_dist == best_dist && d.duration_ms < best->duration_ms)) {
      best = &d;
    }
  }
  return best == nullptr ? 0 : best->duration_ms;
}

Status CheckOptions(const StudyOptions& options) {
  if (options.durations_ms.empty()) {
    return Status::InvalidArgument(
        "study durations: none given (give at least one, e.g. 60,90,120)");
  }
  // The profile must load as a config file: check each duration with the runtime's own rules.
  for (int ms : options.durations_ms) {
    firmware::Config config;
    config.tactors.max_on_ms = options.max_on_ms;
    Status s = firmware::ApplySetting(config, "guidance.pulse_ms", std::to_string(ms));
    if (s.ok()) s = firmware::Validate(config);
    if (!s.ok()) {
      return Status::OutOfRange("study duration " + std::to_string(ms) + " ms: " + s.message() +
                                " (tactors.max_on_ms is " + std::to_string(options.max_on_ms) +
                                ")");
    }
  }
  if (options.per_direction < 1 || options.per_direction > kMaxPerDirection) {
    return Status::OutOfRange(
        "study signals per direction: " + std::to_string(options.per_direction) +
        " is out of range (1.." + std::to_string(kMaxPerDirection) + ")");
  }
  if (options.gap_ms < 0 || options.gap_ms > kMaxGapMs) {
    return Status::OutOfRange("study gap: " + std::to_string(options.gap_ms) +
                              " ms is out of range (0.." + std::to_string(kMaxGapMs) + ")");
  }
  return {};
}

int64_t RealStudyClock::NowUs() { return firmware::MonotonicUs(); }
void RealStudyClock::SleepUntilUs(int64_t t_us) { firmware::SleepUntilUs(t_us); }

Status RunStudy(const StudyOptions& options, drivers::TactorOutput& tactors, AnswerSource& answers,
                StudyClock& clock, std::FILE* prompt_out, StudyResult& out) {
  out = StudyResult{};
  out.seed = options.seed;
  out.per_direction = options.per_direction;
  if (Status s = CheckOptions(options); !s.ok()) return s;

  Scheduler scheduler(tactors, int64_t{options.max_on_ms} * 1000);
  scheduler.Stop(clock.NowUs());  // lines off at start-up
  const AllOffOnExit all_off(scheduler, clock);
  const int64_t gap_us = int64_t{options.gap_ms} * 1000;

  if (options.training) {
    int longest = 0;
    for (int ms : options.durations_ms) longest = std::max(longest, ms);
    Print(prompt_out, "training: each direction once, at %d ms\n", longest);
    for (int line = 0; line < kDirections; ++line) {
      Print(prompt_out, "training: %s\n", TactorName(line));
      if (Status s = Pulse(scheduler, clock, line, longest, gap_us); !s.ok()) return s;
    }
  }

  const int blocks = static_cast<int>(options.durations_ms.size());
  const int per_block = options.per_direction * kDirections;
  const int total = blocks * per_block;
  int answered = 0;
  for (int b = 0; b < blocks; ++b) {
    DurationResult& r = out.durations.emplace_back();
    r.duration_ms = options.durations_ms[static_cast<size_t>(b)];
    r.seed = BlockSeed(options.seed, b);
    r.order = MakeTrialOrder(options.per_direction, r.seed);
    Print(prompt_out,
          "block %d of %d: %d signals of %d ms; answer each with an arrow key (q quits)\n", b + 1,
          blocks, per_block, r.duration_ms);
    for (int i = 0; i < per_block; ++i) {
      const int truth = r.order[static_cast<size_t>(i)];
      Print(prompt_out, "  %2d/%d ", i + 1, per_block);
      if (Status s = Pulse(scheduler, clock, truth, r.duration_ms, gap_us); !s.ok()) return s;
      answers.DiscardTypedAhead();
      const std::optional<int> answer = answers.Next();
      if (!answer || *answer < 0 || *answer >= kDirections) {
        Print(prompt_out, "\n");
        const std::string reason = answer
                                       ? "answer " + std::to_string(*answer) + " is not a direction"
                                       : answers.StopReason();
        return Status::Cancelled("study stopped after " + std::to_string(answered) + " of " +
                                 std::to_string(total) + " answers (" +
                                 std::to_string(total - answered) + " missing): " + reason +
                                 "; all tactors are off");
      }
      ++answered;
      r.answers.push_back(*answer);
      ++r.confusion[static_cast<size_t>(truth)][static_cast<size_t>(*answer)];
      ++r.trials;
      r.errors += *answer != truth;
      r.error_rate = static_cast<double>(r.errors) / r.trials;
      Print(prompt_out, "%s\n", TactorName(*answer));
    }
  }
  out.best_duration_ms = BestDuration(out.durations);
  return {};
}

Status RunStudyCommand(const StudyOptions& options, drivers::TactorOutput& tactors,
                       std::FILE* out) {
  if (Status s = CheckOptions(options); !s.ok()) return s;
  std::unique_ptr<TerminalAnswers> terminal;
  std::optional<ScriptedAnswers> script;
  AnswerSource* answers = nullptr;
  if (isatty(STDIN_FILENO)) {
    FS_TRY_ASSIGN(terminal, TerminalAnswers::Open(STDIN_FILENO));
    answers = terminal.get();
  } else {
    answers = &script.emplace(std::cin);
  }
  RealStudyClock clock;
  StudyResult result;
  const Status run = RunStudy(options, tactors, *answers, clock, out, result);
  terminal.reset();  // the terminal back to normal before the report
  if (!run.ok()) return run;
  PrintConfusion(out, result);
  if (!options.profile_out.empty()) {
    if (Status s = WriteProfile(options.profile_out, result); !s.ok()) return s;
    Print(out, "wrote the wearer profile to %s\n", options.profile_out.c_str());
  }
  if (!options.results_out.empty()) {
    if (Status s = WriteResults(options.results_out, result, options.config); !s.ok()) return s;
    Print(out, "wrote the results to %s\n", options.results_out.c_str());
  }
  return {};
}

// ---- The state study ----

namespace {

using firmware::kStateCues;

const char* StateName(int index) {
  return firmware::CueName(kStateCues[static_cast<size_t>(index)]);
}

// "1 ready (up, up)": the table the wearer answers from.
std::string StateRow(int index) {
  std::string row = std::to_string(index + 1) + " " + StateName(index) + " (";
  const std::span<const int8_t> lines =
      firmware::StateLines(kStateCues[static_cast<size_t>(index)]);
  for (size_t i = 0; i < lines.size(); ++i)
    row += (i ? ", " : "") + std::string(TactorName(lines[i]));
  return row + ")";
}

void PrintStateTable(std::FILE* out) {
  Print(out, "the state patterns (answer with the name or the number):\n");
  for (int i = 0; i < kStatePatternCount; ++i) Print(out, "  %s\n", StateRow(i).c_str());
}

}  // namespace

std::optional<int> ParseStateAnswer(const std::string& word) {
  std::string w = word;
  for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (int i = 0; i < kStatePatternCount; ++i) {
    if (w == StateName(i) || w == std::to_string(i + 1)) return i;
  }
  return std::nullopt;
}

Status CheckStateOptions(const StateStudyOptions& options) {
  if (options.per_pattern < 1 || options.per_pattern > kMaxPerPattern) {
    return Status::OutOfRange("study signals per pattern: " + std::to_string(options.per_pattern) +
                              " is out of range (1.." + std::to_string(kMaxPerPattern) + ")");
  }
  if (options.gap_ms < 0 || options.gap_ms > kMaxGapMs) {
    return Status::OutOfRange("study gap: " + std::to_string(options.gap_ms) +
                              " ms is out of range (0.." + std::to_string(kMaxGapMs) + ")");
  }
  if (options.state.pulse_ms < 1 || options.state.pulse_ms > options.max_on_ms ||
      options.state.gap_ms < 0) {
    return Status::OutOfRange(
        "study state patterns: state.pulse_ms " + std::to_string(options.state.pulse_ms) +
        ", state.gap_ms " + std::to_string(options.state.gap_ms) +
        " (give state.pulse_ms 1..tactors.max_on_ms = " + std::to_string(options.max_on_ms) +
        " and state.gap_ms >= 0, or pass the config through firmware::Resolved)");
  }
  return {};
}

Status RunStateStudy(const StateStudyOptions& options, drivers::TactorOutput& tactors,
                     AnswerSource& answers, StudyClock& clock, std::FILE* prompt_out,
                     StateStudyResult& out) {
  out = StateStudyResult{};
  out.seed = options.seed;
  out.order_seed = BlockSeed(options.seed, 0);
  out.per_pattern = options.per_pattern;
  out.pulse_ms = options.state.pulse_ms;
  out.gap_ms = options.state.gap_ms;
  if (Status s = CheckStateOptions(options); !s.ok()) return s;

  Scheduler scheduler(tactors, int64_t{options.max_on_ms} * 1000);
  scheduler.set_start_log(options.starts);
  scheduler.Stop(clock.NowUs());  // lines off at start-up
  const AllOffOnExit all_off(scheduler, clock);
  // Kept current on every path out, so an edge log of a study stopped early names its patterns.
  struct CountStarts {
    const Scheduler& scheduler;
    StateStudyResult& out;
    ~CountStarts() { out.starts_logged = scheduler.starts().size(); }
  } const count_starts{scheduler, out};
  const int64_t gap_us = int64_t{options.gap_ms} * 1000;
  const auto pattern = [&](int index) {
    return firmware::StatePattern(kStateCues[static_cast<size_t>(index)], options.state);
  };

  PrintStateTable(prompt_out);
  if (options.training) {
    Print(prompt_out, "training: each state pattern once (%d ms pulses, %d ms gaps)\n",
          options.state.pulse_ms, options.state.gap_ms);
    for (int i = 0; i < kStatePatternCount; ++i) {
      Print(prompt_out, "training: %s\n", StateName(i));
      if (Status s = Play(scheduler, clock, pattern(i), gap_us); !s.ok()) return s;
    }
  }

  out.order = MakeTrialOrder(options.per_pattern, kStatePatternCount, out.order_seed);
  const int total = static_cast<int>(out.order.size());
  Print(prompt_out, "test: %d patterns; answer each with its name or number (q quits)\n", total);
  for (int i = 0; i < total; ++i) {
    const int truth = out.order[static_cast<size_t>(i)];
    Print(prompt_out, "  %2d/%d ", i + 1, total);
    if (Status s = Play(scheduler, clock, pattern(truth), gap_us); !s.ok()) return s;
    answers.DiscardTypedAhead();
    std::optional<int> answer;
    while (!answer) {
      const std::optional<std::string> word = answers.NextWord();
      if (!word) {
        Print(prompt_out, "\n");
        return Status::Cancelled("study stopped after " + std::to_string(out.trials) + " of " +
                                 std::to_string(total) + " answers (" +
                                 std::to_string(total - out.trials) +
                                 " missing): " + answers.StopReason() + "; all tactors are off");
      }
      answer = ParseStateAnswer(*word);
      if (!answer) {
        out.unknown_answers.push_back(*word);
        Print(prompt_out, "unknown answer '%s': give one of\n", word->c_str());
        PrintStateTable(prompt_out);
        Print(prompt_out, "  %2d/%d again: ", i + 1, total);
      }
    }
    out.answers.push_back(*answer);
    ++out.confusion[static_cast<size_t>(truth)][static_cast<size_t>(*answer)];
    ++out.trials;
    out.errors += *answer != truth;
    out.error_rate = static_cast<double>(out.errors) / out.trials;
    Print(prompt_out, "%s\n", StateName(*answer));
  }
  out.complete = true;
  return {};
}

Status RunStateStudyCommand(const StateStudyOptions& options, drivers::TactorOutput& tactors,
                            std::FILE* out, size_t* starts_logged) {
  if (Status s = CheckStateOptions(options); !s.ok()) return s;
  std::unique_ptr<TerminalAnswers> terminal;
  std::optional<ScriptedAnswers> script;
  AnswerSource* answers = nullptr;
  if (isatty(STDIN_FILENO)) {
    FS_TRY_ASSIGN(terminal, TerminalAnswers::OpenLines(STDIN_FILENO));
    answers = terminal.get();
  } else {
    answers = &script.emplace(std::cin);
  }
  RealStudyClock clock;
  StateStudyResult result;
  const Status run = RunStateStudy(options, tactors, *answers, clock, out, result);
  if (starts_logged != nullptr) *starts_logged = result.starts_logged;
  terminal.reset();  // the terminal back to normal before the report
  if (!run.ok()) return run;
  PrintStateConfusion(out, result);
  if (!options.results_out.empty()) {
    if (Status s = WriteStateResults(options.results_out, result, options.config); !s.ok()) {
      return s;
    }
    Print(out, "wrote the results to %s\n", options.results_out.c_str());
  }
  return {};
}

}  // namespace fs::study
